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
                && pair_depth(&placed_a, part_a, &placed_b, part_b)
                    .max(pair_depth(&placed_b, part_b, &placed_a, part_a))
                    > tolerance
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
    // parry's contact of two deeply overlapping convex hulls can come out near zero in one
    // order of the pair and right in the other (two cans 45 mm into each other read 0.2 mm one
    // way): the deeper of both orders is the depth.
    one_way(pose_a, a, pose_b, b).max(one_way(pose_b, b, pose_a, a))
}

fn one_way(pose_a: &Isometry3<f64>, a: &Geometry, pose_b: &Isometry3<f64>, b: &Geometry) -> f64 {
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

/// How deep two placed convex parts overlap, as parry's contact reads it in this order (0
/// when apart). Every pair is convex–convex, which parry always supports; an unsupported pair
/// would mean a new shape kind, and then "no contact" is the safe reading.
fn pair_depth(
    placed_a: &Isometry3<f32>,
    part_a: &ConvexPart,
    placed_b: &Isometry3<f32>,
    part_b: &ConvexPart,
) -> f32 {
    match query::contact(
        placed_a,
        part_a.shape.as_ref(),
        placed_b,
        part_b.shape.as_ref(),
        0.0,
    ) {
        Ok(Some(contact)) => (-contact.dist).max(0.0),
        _ => 0.0,
    }
}
