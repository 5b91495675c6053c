//! The table found in a depth image: the support plane fitted to the back-projected points
//! ([`fit_plane`]), the table frame it defines, and its extent (the inliers' region), so a frame
//! from a camera whose pose is unknown or approximate is estimated against the table it shows.
//!
//! With a camera pose, the frame is the pose's own, corrected by the smallest rotation and the
//! vertical shift that put the fitted plane at z = 0 (the pose's x and y stay). Without one, the
//! plane makes the frame: z along its normal towards the camera, the origin where the optical
//! axis meets it (else under the inliers' centroid), x along the image's rows.

use super::plane::{fit_plane, Plane, PlaneOptions};
use super::{Camera, DepthImage};
use crate::geometry::{Geometry, Rect2};
use nalgebra::{
    Isometry3, Matrix3, Point2, Point3, Rotation3, Translation3, UnitQuaternion, Vector2, Vector3,
};
use serde::{Deserialize, Serialize};

/// A table top seen by a camera.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Table {
    /// The plane in the frame the points were given in: the camera pose's frame, or the optical
    /// frame when no pose was given.
    pub plane: Plane,
    /// Whether `plane` is in a pose's frame (else in the optical frame).
    pub posed: bool,
    /// The table top in the table frame: `[x_min, y_min, x_max, y_max]`, metres.
    pub extent: [f64; 4],
}

/// A [`Table`] with how well it fits the image.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TableFit {
    /// The table.
    pub table: Table,
    /// Pixels within the threshold of the plane.
    pub inliers: usize,
    /// Valid pixels.
    pub points: usize,
    /// Root-mean-square distance of the inliers from the plane, metres.
    pub rms: f64,
}

/// Why no table was found.
#[derive(Debug, thiserror::Error)]
pub enum TableError {
    /// Too few points on any acceptable plane.
    #[error("no table plane found: {0}")]
    NotFound(String),
    /// A table file could not be used.
    #[error("table file {path}: {message}")]
    File {
        /// The file.
        path: String,
        /// What is wrong.
        message: String,
    },
}

/// A table holds at least this share of the valid pixels.
const MIN_INLIER_SHARE: f64 = 0.1;
/// The extent ignores this share of inliers at each end (stray pixels of other surfaces at
/// the plane's height).
const EXTENT_TRIM: f64 = 0.01;

/// The name of a fitted table's geometry.
pub const FITTED_TABLE: &str = "table-fitted";

impl Table {
    /// Fits the table to `image` seen by `camera` (its pose used only when `posed`: then the
    /// plane must be within 30° of horizontal in the pose's frame).
    pub fn fit(image: &DepthImage, camera: &Camera, posed: bool) -> Result<TableFit, TableError> {
        let frame = if posed {
            camera.pose
        } else {
            Isometry3::identity()
        };
        let seen = Camera {
            intrinsics: camera.intrinsics,
            pose: frame,
        };
        let points = image.back_project(&seen);
        let options = PlaneOptions {
            up: posed.then(Vector3::z),
            ..PlaneOptions::default()
        };
        let fit = fit_plane(&points, &options).ok_or_else(|| {
            TableError::NotFound(format!(
                "{} valid pixels{}",
                points.len(),
                if posed {
                    ", none on a plane within 30° of horizontal in the camera pose's frame"
                } else {
                    ""
                }
            ))
        })?;
        let share = fit.inliers.len() as f64 / points.len().max(1) as f64;
        if share < MIN_INLIER_SHARE {
            return Err(TableError::NotFound(format!(
                "the best plane holds {:.1}% of the valid pixels (at least {:.0}% needed)",
                share * 100.0,
                MIN_INLIER_SHARE * 100.0
            )));
        }
        let plane = fit.plane.facing(&seen.centre());
        let mut table = Table {
            plane,
            posed,
            extent: [0.0; 4],
        };
        let to_table = table.frame();
        let (mut xs, mut ys): (Vec<f64>, Vec<f64>) = fit
            .inliers
            .iter()
            .map(|i| {
                let p = to_table * points[*i];
                (p.x, p.y)
            })
            .unzip();
        xs.sort_by(f64::total_cmp);
        ys.sort_by(f64::total_cmp);
        let at = |v: &[f64], q: f64| v[((v.len() - 1) as f64 * q).round() as usize];
        table.extent = [
            at(&xs, EXTENT_TRIM),
            at(&ys, EXTENT_TRIM),
            at(&xs, 1.0 - EXTENT_TRIM),
            at(&ys, 1.0 - EXTENT_TRIM),
        ];
        Ok(TableFit {
            table,
            inliers: fit.inliers.len(),
            points: points.len(),
            rms: fit.rms,
        })
    }

    /// The transform from the plane's frame (the pose's, or the optical frame) to the table
    /// frame.
    pub fn frame(&self) -> Isometry3<f64> {
        let n = self.plane.normal;
        if self.posed {
            let up = if n.z >= 0.0 { n } else { -n };
            let rotation = UnitQuaternion::rotation_between(&up, &Vector3::z())
                .unwrap_or_else(UnitQuaternion::identity);
            let offset = if n.z >= 0.0 {
                self.plane.offset
            } else {
                -self.plane.offset
            };
            Isometry3::from_parts(Translation3::new(0.0, 0.0, -offset), rotation)
        } else {
            // The optical axis meets the plane at t·(0, 0, 1), n·t·ẑ = offset.
            let origin = if n.z.abs() > 1e-6 && self.plane.offset / n.z > 0.0 {
                Point3::new(0.0, 0.0, self.plane.offset / n.z)
            } else {
                Point3::from(n * self.plane.offset)
            };
            let x = Vector3::x() - n * n.x;
            let x = if x.norm() > 1e-6 {
                x.normalize()
            } else {
                (Vector3::y() - n * n.y).normalize()
            };
            let y = n.cross(&x);
            let rotation = Rotation3::from_matrix_unchecked(Matrix3::from_columns(&[x, y, n]));
            let table_to_optical = Isometry3::from_parts(
                Translation3::from(origin.coords),
                UnitQuaternion::from_rotation_matrix(&rotation),
            );
            table_to_optical.inverse()
        }
    }

    /// The camera with its pose in the table frame: the given pose corrected, or the one the
    /// plane implies.
    pub fn camera(&self, camera: &Camera) -> Camera {
        let frame = if self.posed {
            camera.pose
        } else {
            Isometry3::identity()
        };
        Camera {
            intrinsics: camera.intrinsics,
            pose: self.frame() * frame,
        }
    }

    /// The tilt of the plane from the pose's horizontal, degrees (`None` without a pose).
    pub fn tilt_degrees(&self) -> Option<f64> {
        self.posed
            .then(|| self.plane.normal.z.abs().min(1.0).acos().to_degrees())
    }

    /// The table top's size, metres.
    pub fn size(&self) -> [f64; 2] {
        [
            self.extent[2] - self.extent[0],
            self.extent[3] - self.extent[1],
        ]
    }

    /// The table top as a geometry named `name`: a 4 cm slab over the extent, its top at z = 0
    /// once a renderer draws the table (its underside is never seen).
    pub fn geometry(&self, name: &str) -> Geometry {
        let [x0, y0, x1, y1] = self.extent;
        let area = Rect2::new(
            Point2::new((x0 + x1) / 2.0, (y0 + y1) / 2.0),
            Vector2::new((x1 - x0) / 2.0, (y1 - y0) / 2.0),
        );
        Geometry::table_top(name, area, 0.04)
    }

    /// Reads a table written by an earlier estimate (`table.toml` in its report).
    pub fn load(path: &std::path::Path) -> Result<Table, TableError> {
        let shown = path.display().to_string();
        let file = |message: String| TableError::File {
            path: shown.clone(),
            message,
        };
        let text = std::fs::read_to_string(path).map_err(|e| file(format!("cannot read: {e}")))?;
        Table::from_toml(&text, &shown)
    }

    /// Parses what [`Table::to_toml`] writes; `shown` names it in errors.
    pub fn from_toml(text: &str, shown: &str) -> Result<Table, TableError> {
        let file = |message: String| TableError::File {
            path: shown.to_string(),
            message,
        };
        let table: Table = toml::from_str(text).map_err(|e| file(e.to_string()))?;
        let normal = table.plane.normal;
        if !((normal.norm() - 1.0).abs() < 1e-3 && table.plane.offset.is_finite()) {
            return Err(file("`plane.normal` must be a unit vector".into()));
        }
        let [x0, y0, x1, y1] = table.extent;
        if !(x0 < x1 && y0 < y1 && table.extent.iter().all(|v| v.is_finite())) {
            return Err(file(
                "`extent = [x_min, y_min, x_max, y_max]` must be a non-empty rectangle".into(),
            ));
        }
        Ok(table)
    }

    /// The TOML [`Table::load`] reads.
    pub fn to_toml(&self) -> String {
        let header = "# The table apf estimate fitted: the plane (normal · p = offset) in the camera pose's frame\n# (posed = true) or the optical frame, and the table top in the table frame, metres.\n";
        format!(
            "{header}{}",
            toml::to_string(self).unwrap_or_else(|e| format!("# {e}\n"))
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_bundled_table_is_found_where_it_is() {
        let camera = Camera::kinect_pr2().downsampled(4);
        // A flat table of 1.2 × 0.8 m at z = 0, as the camera sees it.
        let mut image = DepthImage::invalid(camera.intrinsics.width, camera.intrinsics.height);
        let centre = camera.centre();
        for v in 0..camera.intrinsics.height {
            for u in 0..camera.intrinsics.width {
                let ray = camera.back_project(u as f64, v as f64, 1.0) - centre;
                let t = -centre.z / ray.z;
                let hit = centre + ray * t;
                if t > 0.0 && hit.x.abs() <= 0.6 && hit.y.abs() <= 0.4 {
                    let depth = camera.to_camera(&hit).z;
                    image.data_mut()[(v * camera.intrinsics.width + u) as usize] = depth as f32;
                }
            }
        }
        let posed = Table::fit(&image, &camera, true).expect("a table");
        assert!(posed.table.tilt_degrees().expect("posed") < 0.1);
        assert!(posed.table.plane.offset.abs() < 1e-3);
        let [x0, _, x1, y1] = posed.table.extent;
        assert!(
            x0 > -0.62 && x1 < 0.62 && y1 > 0.35 && y1 < 0.41,
            "{:?}",
            posed.table.extent
        );
        let corrected = posed.table.camera(&camera);
        assert!((corrected.centre() - camera.centre()).norm() < 2e-3);
        // Without the pose, the plane still comes out at the camera's height above it.
        let free = Table::fit(&image, &camera, false).expect("a table");
        let height = free.table.camera(&camera).centre().z;
        assert!((height - camera.centre().z).abs() < 2e-3, "{height}");
        let round = Table::from_toml(&free.table.to_toml(), "table.toml");
        assert_eq!(round.expect("round trip"), free.table);
    }
}
