//! Collision: each geometry as convex parts (parry3d shapes) and the penetration depth between two
//! placed geometries.

use super::Geometry;
use nalgebra::{Isometry3, Point3, Vector3};
use parry3d::bounding_volume::Aabb;
use parry3d::query;
use parry3d::shape::SharedShape;

/// One convex piece of a geometry's collision shape, placed in the geometry's frame.
#[derive(Clone)]
pub struct ConvexPart {
    /// Where the piece sits in the geometry's frame.
    pub offset: Isometry3<f32>,
    /// The piece (a cuboid or a convex polyhedron).
    pub shape: SharedShape,
    /// The piece's bounding box in its own frame (before `offset`).
    bounds: Aabb,
}

impl std::fmt::Debug for ConvexPart {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ConvexPart")
            .field("offset", &self.offset)
            .field("shape", &self.shape.shape_type())
            .finish()
    }
}

impl ConvexPart {
    /// An axis-aligned cuboid of full `size` centred at `centre`.
    pub fn cuboid(centre: Point3<f64>, size: Vector3<f64>) -> ConvexPart {
        let half = (size / 2.0).cast::<f32>();
        ConvexPart::new(
            Isometry3::translation(centre.x as f32, centre.y as f32, centre.z as f32),
            SharedShape::cuboid(half.x, half.y, half.z),
        )
    }

    /// The convex hull of `points`, or `None` when they span no volume.
    pub fn hull(points: &[Point3<f64>]) -> Option<ConvexPart> {
        let points: Vec<_> = points.iter().map(|p| p.cast::<f32>()).collect();
        Some(ConvexPart::new(
            Isometry3::identity(),
            SharedShape::convex_hull(&points)?,
        ))
    }

    fn new(offset: Isometry3<f32>, shape: SharedShape) -> ConvexPart {
        let bounds = shape.compute_local_aabb();
        ConvexPart {
            offset,
            shape,
            bounds,
        }
    }
}

/// Whether two placed geometries interpenetrate by more than `tolerance` metres: whether
/// [`penetration`] exceeds it, decided without a contact query for the pairs of parts whose
/// bounding boxes overlap by at most `tolerance` along some axis — sliding one part that far
/// along that axis separates them, so they cannot be deeper in each other. Stacked and
/// side-by-side objects, most of the pairs a scene holds, are settled so.
///
/// ```
/// use apf::geometry::{collision::penetrates, Geometry};
/// use nalgebra::{Isometry3, Vector3};
/// let block = Geometry::cuboid("block", Vector3::new(0.06, 0.06, 0.06));
/// let here = Isometry3::identity();
/// assert!(penetrates(&here, &block, &Isometry3::translation(0.05, 0.0, 0.0), &block, 0.001));
/// assert!(!penetrates(&here, &block, &Isometry3::translation(0.0, 0.0, 0.06), &block, 0.001));
/// ```
pub fn penetrates(
    pose_a: &Isometry3<f64>,
    a: &Geometry,
    pose_b: &Isometry3<f64>,
    b: &Geometry,
    tolerance: f64,
) -> bool {
    let (pose_a, pose_b) = (pose_a.cast::<f32>(), pose_b.cast::<f32>());
    let tolerance = tolerance as f32;
    a.parts.iter().any(|part_a| {
        let placed_a = pose_a * part_a.offset;
        let box_a = part_a.bounds.transform_by(&placed_a);
        b.parts.iter().any(|part_b| {
            let placed_b = pose_b * part_b.offset;
            let box_b = part_b.bounds.transform_by(&placed_b);
            let overlap = box_a.maxs.coords.inf(&box_b.maxs.coords)
                - box_a.mins.coords.sup(&box_b.mins.coords);
            overlap.min() > tolerance
                && pair_depth(&placed_a, part_a, &placed_b, part_b) > tolerance
        })
    })
}

/// How deep two placed geometries interpenetrate, in metres (0 when they touch or are apart):
/// the deepest overlap between any two of their convex parts.
///
/// ```
/// use apf::geometry::{collision::penetration, Geometry};
/// use nalgebra::{Isometry3, Vector3};
/// let block = Geometry::cuboid("block", Vector3::new(0.06, 0.06, 0.06));
/// let here = Isometry3::identity();
/// let beside = Isometry3::translation(0.05, 0.0, 0.0);
/// assert!((penetration(&here, &block, &beside, &block) - 0.01).abs() < 1e-5);
/// let on_top = Isometry3::translation(0.0, 0.0, 0.06);
/// assert!(penetration(&here, &block, &on_top, &block) < 1e-6);
/// ```
pub fn penetration(
    pose_a: &Isometry3<f64>,
    a: &Geometry,
    pose_b: &Isometry3<f64>,
    b: &Geometry,
) -> f64 {
    let (pose_a, pose_b) = (pose_a.cast::<f32>(), pose_b.cast::<f32>());
    let mut deepest = 0.0f32;
    for part_a in &a.parts {
        let placed_a = pose_a * part_a.offset;
        for part_b in &b.parts {
            let placed_b = pose_b * part_b.offset;
            deepest = deepest.max(pair_depth(&placed_a, part_a, &placed_b, part_b));
        }
    }
    deepest as f64
}

/// How deep two placed convex parts overlap (0 when apart). Two upright boxes — most pairs of
/// a tabletop scene — are separated along an axis by the separating-axis test, exactly and
/// without the contact query's iterations. Other pairs ask parry's contact query both ways:
/// for two deeply overlapping convex hulls it can come out near zero in one order and right in
/// the other (two cans 45 mm into each other read 0.2 mm one way), so the deeper is the depth.
/// Every pair is convex–convex, which parry always supports; an unsupported pair would mean a
/// new shape kind, and then "no contact" is the safe reading.
fn pair_depth(
    placed_a: &Isometry3<f32>,
    part_a: &ConvexPart,
    placed_b: &Isometry3<f32>,
    part_b: &ConvexPart,
) -> f32 {
    if let (Some(a), Some(b)) = (part_a.shape.as_cuboid(), part_b.shape.as_cuboid()) {
        if upright(placed_a) && upright(placed_b) {
            return upright_boxes_depth(placed_a, a, placed_b, b);
        }
    }
    let one_way = |p: &Isometry3<f32>, s: &ConvexPart, q: &Isometry3<f32>, t: &ConvexPart| {
        match query::contact(p, s.shape.as_ref(), q, t.shape.as_ref(), 0.0) {
            Ok(Some(contact)) => (-contact.dist).max(0.0),
            _ => 0.0,
        }
    };
    one_way(placed_a, part_a, placed_b, part_b).max(one_way(placed_b, part_b, placed_a, part_a))
}

/// Whether a placement turns only about the vertical.
fn upright(placed: &Isometry3<f32>) -> bool {
    let q = placed.rotation.quaternion();
    q.i.abs() < 1e-6 && q.j.abs() < 1e-6
}

/// The penetration depth of two boxes turned only about the vertical: the least overlap of
/// their projections on the separating-axis candidates, which for two such prisms are the
/// vertical and the four side normals (every edge–edge cross product is one of them); 0 when
/// an axis separates them.
fn upright_boxes_depth(
    placed_a: &Isometry3<f32>,
    a: &parry3d::shape::Cuboid,
    placed_b: &Isometry3<f32>,
    b: &parry3d::shape::Cuboid,
) -> f32 {
    let between = placed_b.translation.vector - placed_a.translation.vector;
    let vertical = a.half_extents.z + b.half_extents.z - between.z.abs();
    let sides = |placed: &Isometry3<f32>| {
        let x = placed.rotation * Vector3::x();
        [
            x.xy().normalize(),
            nalgebra::Vector2::new(-x.y, x.x).normalize(),
        ]
    };
    let (sides_a, sides_b) = (sides(placed_a), sides(placed_b));
    let reach = |sides: &[nalgebra::Vector2<f32>; 2], half: &Vector3<f32>, axis| {
        half.x * sides[0].dot(axis).abs() + half.y * sides[1].dot(axis).abs()
    };
    let across = between.xy();
    sides_a
        .iter()
        .chain(&sides_b)
        .map(|axis| {
            reach(&sides_a, &a.half_extents, axis) + reach(&sides_b, &b.half_extents, axis)
                - across.dot(axis).abs()
        })
        .fold(vertical, f32::min)
        .max(0.0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(500))]

        /// The separating-axis depth of two upright boxes is what parry's contact query
        /// (GJK and EPA, the deeper of both orders) reads, near, touching, deep and apart.
        #[test]
        fn upright_boxes_separate_as_the_contact_query_says(
            size_a in (0.01f32..0.3, 0.01f32..0.3, 0.005f32..0.3),
            size_b in (0.01f32..0.3, 0.01f32..0.3, 0.005f32..0.3),
            at in (-0.25f32..0.25, -0.25f32..0.25, -0.25f32..0.25),
            yaw_a in -3.2f32..3.2, yaw_b in -3.2f32..3.2,
        ) {
            let a = parry3d::shape::Cuboid::new(Vector3::new(size_a.0, size_a.1, size_a.2) / 2.0);
            let b = parry3d::shape::Cuboid::new(Vector3::new(size_b.0, size_b.1, size_b.2) / 2.0);
            let placed_a = Isometry3::new(Vector3::new(0.01, -0.02, 0.1), Vector3::z() * yaw_a);
            let placed_b = Isometry3::new(Vector3::new(at.0, at.1, 0.1 + at.2), Vector3::z() * yaw_b);
            let contact = |p: &Isometry3<f32>, s: &parry3d::shape::Cuboid, q: &Isometry3<f32>, t: &parry3d::shape::Cuboid| {
                match query::contact(p, s, q, t, 0.0) {
                    Ok(Some(c)) => (-c.dist).max(0.0),
                    _ => 0.0,
                }
            };
            let queried = contact(&placed_a, &a, &placed_b, &b).max(contact(&placed_b, &b, &placed_a, &a));
            let separated = upright_boxes_depth(&placed_a, &a, &placed_b, &b);
            prop_assert!((queried - separated).abs() < 2e-4, "query {queried}, axes {separated}");
        }
    }
}
