//! The depth camera: pinhole intrinsics and a pose in the table frame, read from TOML (or a ROS
//! `camera_info` YAML for the intrinsics).

use nalgebra::{
    Isometry3, Matrix3, Point3, Quaternion, Rotation3, Translation3, UnitQuaternion, Vector3,
};
use serde::Deserialize;
use std::path::Path;

/// The bundled default camera (`domains/kinect-pr2.camera.toml`).
pub const BUNDLED_CAMERA: &str = include_str!("../../domains/kinect-pr2.camera.toml");

/// Pinhole intrinsics: image size in pixels and the projection `u = fx·x/z + cx`,
/// `v = fy·y/z + cy` of a point `(x, y, z)` of the optical frame (pixel centres at integers).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Intrinsics {
    /// Columns.
    pub width: u32,
    /// Rows.
    pub height: u32,
    /// Horizontal focal length in pixels.
    pub fx: f64,
    /// Vertical focal length in pixels.
    pub fy: f64,
    /// Principal point, column.
    pub cx: f64,
    /// Principal point, row.
    pub cy: f64,
}

/// A depth camera: intrinsics and the pose of its optical frame (x right, y down, z along the
/// view) in the table frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    /// The projection.
    pub intrinsics: Intrinsics,
    /// Optical frame → table frame.
    pub pose: Isometry3<f64>,
}

/// Why a camera description was refused.
#[derive(Debug, thiserror::Error)]
pub enum CameraError {
    /// The file could not be read.
    #[error("cannot read camera file {path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The operating system's reason.
        #[source]
        source: std::io::Error,
    },
    /// Malformed TOML or YAML, or missing or unknown keys.
    #[error("camera file {path}: {message}")]
    Syntax {
        /// The file.
        path: String,
        /// The parser's message.
        message: String,
    },
    /// Values that make no camera.
    #[error("camera file {path}: {reason}")]
    Invalid {
        /// The file.
        path: String,
        /// What is wrong.
        reason: String,
    },
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct CameraToml {
    width: u32,
    height: u32,
    fx: f64,
    fy: f64,
    cx: f64,
    cy: f64,
    position: [f64; 3],
    look_at: Option<[f64; 3]>,
    orientation: Option<[f64; 4]>,
}

/// The intrinsics part of a ROS `camera_info`: either the calibration file format
/// (`image_width`, `camera_matrix: {data: [...]}`) or the message format (`width`, `K`/`k`).
#[derive(Deserialize)]
struct RosCameraInfo {
    image_width: Option<u32>,
    image_height: Option<u32>,
    width: Option<u32>,
    height: Option<u32>,
    camera_matrix: Option<RosMatrix>,
    #[serde(alias = "k")]
    #[serde(rename = "K")]
    k: Option<Vec<f64>>,
}

#[derive(Deserialize)]
struct RosMatrix {
    data: Vec<f64>,
}

/// The largest image side accepted, in pixels.
pub const MAX_SIDE: u32 = 16_384;

impl Camera {
    /// The bundled Kinect v1 on a PR2's head.
    pub fn kinect_pr2() -> Camera {
        // A unit test holds the bundled file to parsing.
        Camera::from_toml(BUNDLED_CAMERA, "kinect-pr2.camera.toml")
            .unwrap_or_else(|error| panic!("the bundled camera is broken: {error}"))
    }

    /// Reads a camera file: TOML as in ARCHITECTURE.md, or a ROS `camera_info` YAML (`.yaml`,
    /// `.yml`) whose intrinsics are used with the default camera's pose.
    pub fn load(path: &Path) -> Result<Camera, CameraError> {
        let shown = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|source| CameraError::Io {
            path: shown.clone(),
            source,
        })?;
        let yaml = path
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("yaml") || e.eq_ignore_ascii_case("yml"));
        if yaml {
            let intrinsics = Camera::intrinsics_from_ros_yaml(&text, &shown)?;
            Ok(Camera {
                intrinsics,
                pose: Camera::kinect_pr2().pose,
            })
        } else {
            Camera::from_toml(&text, &shown)
        }
    }

    /// Parses the TOML format; `shown` names the source in errors.
    pub fn from_toml(text: &str, shown: &str) -> Result<Camera, CameraError> {
        let parsed: CameraToml = toml::from_str(text).map_err(|error| CameraError::Syntax {
            path: shown.to_string(),
            message: error.to_string().trim_end().to_string(),
        })?;
        let invalid = |reason: String| CameraError::Invalid {
            path: shown.to_string(),
            reason,
        };
        let intrinsics = Intrinsics {
            width: parsed.width,
            height: parsed.height,
            fx: parsed.fx,
            fy: parsed.fy,
            cx: parsed.cx,
            cy: parsed.cy,
        };
        intrinsics.check().map_err(invalid)?;
        let position = Point3::from(parsed.position);
        if !position.iter().all(|c| c.is_finite()) {
            return Err(invalid(format!(
                "`position = {:?}` must be finite",
                parsed.position
            )));
        }
        let rotation = match (parsed.look_at, parsed.orientation) {
            (Some(target), None) => {
                look_at_rotation(&position, &Point3::from(target)).map_err(invalid)?
            }
            (None, Some([x, y, z, w])) => {
                let q = Quaternion::new(w, x, y, z);
                let norm = q.norm();
                if !(norm.is_finite() && (norm - 1.0).abs() < 1e-3) {
                    return Err(invalid(format!(
                        "`orientation = [{x}, {y}, {z}, {w}]` must be a finite unit quaternion [x, y, z, w]"
                    )));
                }
                UnitQuaternion::from_quaternion(q)
            }
            _ => {
                return Err(invalid(
                    "give exactly one of `look_at = [x, y, z]` and `orientation = [x, y, z, w]`"
                        .into(),
                ))
            }
        };
        Ok(Camera {
            intrinsics,
            pose: Isometry3::from_parts(Translation3::from(position.coords), rotation),
        })
    }

    /// The intrinsics of a ROS `camera_info` YAML.
    pub fn intrinsics_from_ros_yaml(text: &str, shown: &str) -> Result<Intrinsics, CameraError> {
        let depth = yaml_flow_depth(text);
        if depth > MAX_YAML_DEPTH {
            return Err(CameraError::Syntax {
                path: shown.to_string(),
                message: format!(
                    "`[` and `{{` nested {depth} deep: a camera_info has no collection deeper than \
                     {MAX_YAML_DEPTH}"
                ),
            });
        }
        let info: RosCameraInfo =
            serde_norway::from_str(text).map_err(|error| CameraError::Syntax {
                path: shown.to_string(),
                message: error.to_string(),
            })?;
        let invalid = |reason: String| CameraError::Invalid {
            path: shown.to_string(),
            reason,
        };
        let width = info
            .image_width
            .or(info.width)
            .ok_or_else(|| invalid("no `image_width` (or `width`)".into()))?;
        let height = info
            .image_height
            .or(info.height)
            .ok_or_else(|| invalid("no `image_height` (or `height`)".into()))?;
        let k = info
            .camera_matrix
            .map(|m| m.data)
            .or(info.k)
            .ok_or_else(|| invalid("no `camera_matrix` (or `K`)".into()))?;
        let [fx, _, cx, _, fy, cy, _, _, _] = k[..] else {
            return Err(invalid(format!(
                "the camera matrix has {} entries, not 9",
                k.len()
            )));
        };
        let intrinsics = Intrinsics {
            width,
            height,
            fx,
            fy,
            cx,
            cy,
        };
        intrinsics.check().map_err(invalid)?;
        Ok(intrinsics)
    }

    /// A camera of explicit intrinsics at `position` looking at `target` (z up).
    pub fn looking_at(
        intrinsics: Intrinsics,
        position: Point3<f64>,
        target: Point3<f64>,
    ) -> Result<Camera, String> {
        intrinsics.check()?;
        Ok(Camera {
            intrinsics,
            pose: Isometry3::from_parts(
                Translation3::from(position.coords),
                look_at_rotation(&position, &target)?,
            ),
        })
    }

    /// The same camera at a `factor` times coarser resolution (the image size divided, rounding
    /// down): what a depth image downsampled by `factor` was seen with.
    pub fn downsampled(&self, factor: u32) -> Camera {
        let factor = factor.max(1);
        let f = factor as f64;
        let i = self.intrinsics;
        Camera {
            intrinsics: Intrinsics {
                width: (i.width / factor).max(1),
                height: (i.height / factor).max(1),
                fx: i.fx / f,
                fy: i.fy / f,
                // Pixel centres at integers: block k of the coarse image covers fine pixels
                // k·f .. k·f + f − 1, centred at k·f + (f − 1)/2.
                cx: (i.cx - (f - 1.0) / 2.0) / f,
                cy: (i.cy - (f - 1.0) / 2.0) / f,
            },
            pose: self.pose,
        }
    }

    /// A world point in the optical frame.
    pub fn to_camera(&self, world: &Point3<f64>) -> Point3<f64> {
        self.pose.inverse_transform_point(world)
    }

    /// Projects a world point: `(u, v, depth)`, depth along the optical axis; `None` behind the
    /// camera.
    pub fn project(&self, world: &Point3<f64>) -> Option<(f64, f64, f64)> {
        let p = self.to_camera(world);
        (p.z > 0.0).then(|| {
            let i = &self.intrinsics;
            (i.fx * p.x / p.z + i.cx, i.fy * p.y / p.z + i.cy, p.z)
        })
    }

    /// The world point seen at pixel `(u, v)` with depth `depth` (along the optical axis).
    pub fn back_project(&self, u: f64, v: f64, depth: f64) -> Point3<f64> {
        let i = &self.intrinsics;
        let p = Point3::new((u - i.cx) / i.fx * depth, (v - i.cy) / i.fy * depth, depth);
        self.pose * p
    }

    /// The optical centre in the world.
    pub fn centre(&self) -> Point3<f64> {
        Point3::from(self.pose.translation.vector)
    }
}

impl Intrinsics {
    /// Checks sizes and focal lengths; the reason when they make no camera.
    pub fn check(&self) -> Result<(), String> {
        if self.width == 0 || self.height == 0 || self.width > MAX_SIDE || self.height > MAX_SIDE {
            return Err(format!(
                "the image size {} x {} must be between 1 and {MAX_SIDE} pixels a side",
                self.width, self.height
            ));
        }
        for (name, value) in [("fx", self.fx), ("fy", self.fy)] {
            if !(value.is_finite() && value > 0.0) {
                return Err(format!(
                    "`{name} = {value}`: a focal length must be a positive number of pixels"
                ));
            }
        }
        for (name, value) in [("cx", self.cx), ("cy", self.cy)] {
            if !value.is_finite() {
                return Err(format!("`{name} = {value}` must be finite"));
            }
        }
        Ok(())
    }

    /// The number of pixels.
    pub fn pixels(&self) -> usize {
        self.width as usize * self.height as usize
    }
}

/// How deep `[...]` and `{...}` may nest in a camera YAML: a `camera_info` needs two levels.
/// serde_norway's time grows with the square of the nesting (50,000 levels took 11 s), so a
/// deeper file is refused before it is parsed.
const MAX_YAML_DEPTH: usize = 64;

/// The deepest nesting of `[` and `{` in `text`, quoted or commented out or not; one linear scan.
///
/// Counting brackets in quotes and comments too may refuse a file whose strings hold more than 64
/// unclosed brackets, which no camera file does; telling quotes apart here would let a stray quote
/// hide the nesting from the check (the fuzz campaign found `image_"height` hiding 60,000 `[`).
fn yaml_flow_depth(text: &str) -> usize {
    let (mut depth, mut deepest) = (0usize, 0usize);
    for byte in text.bytes() {
        match byte {
            b'[' | b'{' => {
                depth += 1;
                deepest = deepest.max(depth);
            }
            b']' | b'}' => depth = depth.saturating_sub(1),
            _ => {}
        }
    }
    deepest
}

fn look_at_rotation(
    position: &Point3<f64>,
    target: &Point3<f64>,
) -> Result<UnitQuaternion<f64>, String> {
    if !target.iter().all(|c| c.is_finite()) {
        return Err("`look_at` must be finite".into());
    }
    let forward = target - position;
    if forward.norm() < 1e-9 {
        return Err("`look_at` must differ from `position`".into());
    }
    let forward = forward.normalize();
    let right = forward.cross(&Vector3::z());
    if right.norm() < 1e-6 {
        return Err(
            "the camera looks straight up or down: give `orientation` instead of `look_at`".into(),
        );
    }
    let right = right.normalize();
    let down = forward.cross(&right);
    let matrix = Matrix3::from_columns(&[right, down, forward]);
    Ok(UnitQuaternion::from_rotation_matrix(
        &Rotation3::from_matrix_unchecked(matrix),
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_default_camera_sees_the_table_centre_at_the_principal_point() {
        let camera = Camera::kinect_pr2();
        let (u, v, depth) = camera.project(&Point3::origin()).expect("in front");
        assert!((u - 319.5).abs() < 1e-9 && (v - 239.5).abs() < 1e-9);
        assert!((depth - (1.0f64 + 1.44).sqrt()).abs() < 1e-9);
        let back = camera.back_project(u, v, depth);
        assert!(back.coords.norm() < 1e-9);
        // A point nearer the robot appears lower in the image.
        let (_, v_near, _) = camera
            .project(&Point3::new(0.0, -0.1, 0.0))
            .expect("in front");
        assert!(v_near > v);
    }

    #[test]
    fn bad_cameras_say_what_is_wrong() {
        let base = "width = 640\nheight = 480\nfx = 525.0\nfy = 525.0\ncx = 319.5\ncy = 239.5\n";
        let cases = [
            (
                format!("{base}position = [0, 0, 1]\nlook_at = [0, 1, 0]\n")
                    .replace("fx = 525.0", "fx = -525.0"),
                "focal length",
            ),
            (
                format!("{base}position = [0, 0, nan]\nlook_at = [0, 1, 0]\n"),
                "must be finite",
            ),
            (
                format!("{base}position = [0, 0, 1]\nlook_at = [0, 0, 1]\n"),
                "must differ",
            ),
            (format!("{base}position = [0, 0, 1]\n"), "exactly one of"),
            (
                format!("{base}position = [0, 0, 1]\norientation = [0, 0, 0, 2]\n"),
                "unit quaternion",
            ),
            (
                format!("{base}position = [0, 0, 1]\nlook_at = [0, 1, 0]\nfov = 3\n"),
                "unknown field `fov`",
            ),
            (
                format!("{base}position = [0, 0, 1]\nlook_at = [0, 1, 0]\n")
                    .replace("width = 640", "width = 0"),
                "image size",
            ),
        ];
        for (text, expected) in cases {
            let error = Camera::from_toml(&text, "camera.toml")
                .expect_err(&text)
                .to_string();
            assert!(error.contains(expected), "{text}: {error}");
        }
    }

    #[test]
    fn deeply_nested_yaml_is_refused_at_once() {
        // Regression: 50,000 nested flow mappings kept serde_norway busy for 11 s.
        let text = "{a: ".repeat(50_000) + "1" + &"}".repeat(50_000);
        let start = std::time::Instant::now();
        let error = Camera::intrinsics_from_ros_yaml(&text, "deep.yaml").unwrap_err();
        assert!(error.to_string().contains("nested 50000 deep"), "{error}");
        assert!(start.elapsed().as_secs_f64() < 1.0);
        assert_eq!(yaml_flow_depth("a: '[x]'\nb: {c: [[1]]} # [y]\n"), 3);
        let hidden = format!("image_\"height: 480\ndata: [1, {}", "[".repeat(70_000));
        assert_eq!(yaml_flow_depth(&hidden), 70_001);
    }

    #[test]
    fn ros_camera_info_in_both_layouts() {
        let calibration = "image_width: 640\nimage_height: 480\ncamera_name: head_camera\ncamera_matrix:\n  rows: 3\n  cols: 3\n  data: [525.0, 0.0, 319.5, 0.0, 525.0, 239.5, 0.0, 0.0, 1.0]\n";
        let message = "header: {frame_id: head}\nheight: 480\nwidth: 640\ndistortion_model: plumb_bob\nD: [0, 0, 0, 0, 0]\nK: [570.3, 0.0, 314.5, 0.0, 570.3, 235.5, 0.0, 0.0, 1.0]\n";
        let a =
            Camera::intrinsics_from_ros_yaml(calibration, "a.yaml").expect("calibration format");
        assert_eq!((a.width, a.fx, a.cy), (640, 525.0, 239.5));
        let b = Camera::intrinsics_from_ros_yaml(message, "b.yaml").expect("message format");
        assert_eq!((b.height, b.fy, b.cx), (480, 570.3, 314.5));
        let bad =
            Camera::intrinsics_from_ros_yaml("width: 640\nheight: 480\nK: [1, 2]\n", "c.yaml")
                .expect_err("short K");
        assert!(bad.to_string().contains("not 9"), "{bad}");
    }

    #[test]
    fn downsampling_keeps_the_geometry() {
        let camera = Camera::kinect_pr2();
        let coarse = camera.downsampled(4);
        assert_eq!(
            (coarse.intrinsics.width, coarse.intrinsics.height),
            (160, 120)
        );
        let point = Point3::new(0.05, 0.1, 0.03);
        let (u, v, _) = camera.project(&point).expect("visible");
        let (cu, cv, _) = coarse.project(&point).expect("visible");
        assert!((cu - (u - 1.5) / 4.0).abs() < 1e-9 && (cv - (v - 1.5) / 4.0).abs() < 1e-9);
    }
}
