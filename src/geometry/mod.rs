//! Known object geometries: what each object of a scene looks like and how it can be stacked.
//!
//! A [`Geometry`] is built from one entry of the geometry database ([`GeometryDb`], a TOML file
//! beside the domain): a box, an open-top container (bowl, tray) or an OBJ mesh. From the entry
//! come the triangles the renderer draws ([`TriangleMesh`]), the convex parts collision checks
//! use ([`collision`], parry3d), and the support surfaces children rest on ([`SupportSurface`]).
//! Every geometry's frame has its origin at the centre of its base, z up.

pub mod collision;
mod database;
mod mesh;
mod outline;
mod support;

pub use collision::ConvexPart;
pub use database::{GeometryDb, GeometryError, BUNDLED_GEOMETRY};
pub use mesh::{MeshError, TriangleMesh};
pub use outline::Outline;
pub use support::{Rect2, SupportSurface};

use nalgebra::{Point2, Point3, Vector2, Vector3};
use serde::Serialize;

/// What kind of shape a geometry entry describes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum ShapeKind {
    /// A solid box.
    Box,
    /// An open-top box with walls: things go in it, not on it.
    Container,
    /// A solid from an OBJ mesh.
    Mesh,
}

/// One known geometry with everything derived from it.
#[derive(Clone, Debug)]
pub struct Geometry {
    /// The database name, as `(geometry ?x name)` uses it.
    pub name: String,
    /// What the entry says the object is, for people.
    pub description: Option<String>,
    /// The kind of entry.
    pub kind: ShapeKind,
    /// The size of its axis-aligned bounding box.
    pub size: Vector3<f64>,
    /// The surface to render.
    pub mesh: TriangleMesh,
    /// Convex parts for collision checks.
    pub parts: Vec<ConvexPart>,
    /// The top surface things can be placed on, if any.
    pub top: Option<SupportSurface>,
    /// A container's inner floor, where things placed in it rest.
    pub cavity: Option<SupportSurface>,
    /// The rectangle it covers when resting (its bounding box seen from above).
    pub footprint: Rect2,
    /// Its real shape seen from above: the footprint, or a disc for a round mesh.
    pub outline: Outline,
}

impl Geometry {
    /// A solid box of full `size`, resting on its base.
    pub fn cuboid(name: &str, size: Vector3<f64>) -> Geometry {
        let centre = Point3::new(0.0, 0.0, size.z / 2.0);
        Geometry {
            name: name.to_string(),
            description: None,
            kind: ShapeKind::Box,
            size,
            mesh: TriangleMesh::cuboid(centre, size),
            parts: vec![ConvexPart::cuboid(centre, size)],
            top: Some(SupportSurface::rect(
                Rect2::new(Point2::origin(), size.xy() / 2.0),
                size.z,
            )),
            cavity: None,
            footprint: Rect2::new(Point2::origin(), size.xy() / 2.0),
            outline: Rect2::new(Point2::origin(), size.xy() / 2.0).into(),
        }
    }

    /// A table top: a slab `thickness` thick covering `area` (table frame, x and y), resting on
    /// its base like every geometry, so a renderer's table at `z = −thickness` has its top at
    /// `z = 0`. Unlike [`Geometry::cuboid`], `area` need not be centred at the origin.
    pub fn table_top(name: &str, area: Rect2, thickness: f64) -> Geometry {
        let size = Vector3::new(2.0 * area.half.x, 2.0 * area.half.y, thickness);
        let centre = Point3::new(area.centre.x, area.centre.y, thickness / 2.0);
        Geometry {
            mesh: TriangleMesh::cuboid(centre, size),
            parts: vec![ConvexPart::cuboid(centre, size)],
            top: Some(SupportSurface::rect(area, thickness)),
            footprint: area,
            ..Geometry::cuboid(name, size)
        }
    }

    /// An open-top box of outer `size` with walls `wall` thick and a floor `floor` thick.
    pub fn container(name: &str, size: Vector3<f64>, wall: f64, floor: f64) -> Geometry {
        let (hx, hy) = (size.x / 2.0, size.y / 2.0);
        let wall_height = size.z - floor;
        let wall_z = floor + wall_height / 2.0;
        let pieces = [
            (
                Point3::new(0.0, 0.0, floor / 2.0),
                Vector3::new(size.x, size.y, floor),
            ),
            (
                Point3::new(0.0, hy - wall / 2.0, wall_z),
                Vector3::new(size.x, wall, wall_height),
            ),
            (
                Point3::new(0.0, wall / 2.0 - hy, wall_z),
                Vector3::new(size.x, wall, wall_height),
            ),
            (
                Point3::new(hx - wall / 2.0, 0.0, wall_z),
                Vector3::new(wall, size.y - 2.0 * wall, wall_height),
            ),
            (
                Point3::new(wall / 2.0 - hx, 0.0, wall_z),
                Vector3::new(wall, size.y - 2.0 * wall, wall_height),
            ),
        ];
        let mut mesh = TriangleMesh::default();
        for (centre, piece) in pieces {
            mesh.append(&TriangleMesh::cuboid(centre, piece));
        }
        Geometry {
            name: name.to_string(),
            description: None,
            kind: ShapeKind::Container,
            size,
            mesh,
            parts: pieces
                .iter()
                .map(|(centre, piece)| ConvexPart::cuboid(*centre, *piece))
                .collect(),
            top: None,
            cavity: Some(SupportSurface::rect(
                Rect2::new(Point2::origin(), Vector2::new(hx - wall, hy - wall)),
                floor,
            )),
            footprint: Rect2::new(Point2::origin(), Vector2::new(hx, hy)),
            outline: Rect2::new(Point2::origin(), Vector2::new(hx, hy)).into(),
        }
    }

    /// A solid from a triangle mesh, moved so the centre of its base is the origin. Its top
    /// support surface is the bounding rectangle of its up-facing faces at its highest level
    /// (within 2 mm), when those cover at least 1 cm²; collision uses its convex hull.
    pub fn mesh(name: &str, mut mesh: TriangleMesh) -> Option<Geometry> {
        let (low, high) = mesh.bounds();
        let base = Vector3::new((low.x + high.x) / 2.0, (low.y + high.y) / 2.0, low.z);
        mesh.translate(-base);
        let size = high - low;
        let top = flat_top(&mesh, size.z);
        let hull = ConvexPart::hull(&mesh.vertices)?;
        let footprint = Rect2::new(Point2::origin(), size.xy() / 2.0);
        let outline =
            Outline::disc_through(mesh.vertices.iter().map(|v| v.xy())).unwrap_or(footprint.into());
        Some(Geometry {
            name: name.to_string(),
            description: None,
            kind: ShapeKind::Mesh,
            size,
            mesh,
            parts: vec![hull],
            top,
            cavity: None,
            footprint,
            outline,
        })
    }

    /// Where a child resting on this geometry by `relation` sits: the top for `on`, the inner
    /// floor for `in`.
    pub fn support(&self, inside: bool) -> Option<&SupportSurface> {
        if inside {
            self.cavity.as_ref()
        } else {
            self.top.as_ref()
        }
    }

    /// The yaw turn that leaves it looking the same: a quarter turn for a square box or
    /// container, a half turn for any other box, none for a round mesh (yaw means nothing
    /// there), a whole turn for any other mesh.
    ///
    /// ```
    /// use apf::geometry::GeometryDb;
    /// let database = GeometryDb::bundled();
    /// let period = |name| database.get(name).expect("bundled").yaw_period();
    /// assert_eq!(period("block-6cm"), Some(std::f64::consts::FRAC_PI_2));
    /// assert_eq!(period("colgate-box"), Some(std::f64::consts::PI));
    /// assert_eq!(period("can-330ml"), None);
    /// ```
    pub fn yaw_period(&self) -> Option<f64> {
        use std::f64::consts::{FRAC_PI_2, PI, TAU};
        match (self.kind, self.outline) {
            (_, Outline::Disc { .. }) => None,
            (ShapeKind::Mesh, _) => Some(TAU),
            _ if (self.size.x - self.size.y).abs() < 1e-6 => Some(FRAC_PI_2),
            _ => Some(PI),
        }
    }

    /// Whether things go in it rather than on it.
    pub fn is_container(&self) -> bool {
        self.kind == ShapeKind::Container
    }
}

fn flat_top(mesh: &TriangleMesh, height: f64) -> Option<SupportSurface> {
    const LEVEL_TOLERANCE: f64 = 0.002;
    const MIN_AREA: f64 = 1e-4;
    let mut low = Point2::new(f64::INFINITY, f64::INFINITY);
    let mut high = Point2::new(f64::NEG_INFINITY, f64::NEG_INFINITY);
    let mut area = 0.0;
    let mut corners = Vec::new();
    for index in 0..mesh.triangles.len() {
        let [a, b, c] = mesh.triangle(index, &nalgebra::Isometry3::identity());
        let normal = (b - a).cross(&(c - a));
        let facing_up = normal.z > 0.0 && normal.z >= 0.996 * normal.norm();
        let at_top = [a, b, c].iter().all(|p| p.z >= height - LEVEL_TOLERANCE);
        if facing_up && at_top {
            area += normal.norm() / 2.0;
            for p in [a, b, c] {
                low = low.inf(&p.xy());
                high = high.sup(&p.xy());
                corners.push(p.xy());
            }
        }
    }
    let bounds = Rect2::new(nalgebra::center(&low, &high), (high - low) / 2.0);
    // The outline lives in the support frame, centred where the bounds are.
    let outline = Outline::disc_through(corners.into_iter().map(|p| p - bounds.centre.coords))
        .unwrap_or(Rect2::new(Point2::origin(), bounds.half).into());
    (area >= MIN_AREA).then_some(SupportSurface {
        area: bounds,
        outline,
        z: height,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn container_floor_sits_inside_its_walls() {
        let bowl = Geometry::container("bowl", Vector3::new(0.16, 0.16, 0.07), 0.008, 0.008);
        let floor = bowl.cavity.expect("a container has a floor");
        assert!((floor.area.half.x - 0.072).abs() < 1e-12);
        assert!((floor.z - 0.008).abs() < 1e-12);
        assert!(bowl.top.is_none());
        let (low, high) = bowl.mesh.bounds();
        assert!((high - low - bowl.size).norm() < 1e-12);
    }
}
