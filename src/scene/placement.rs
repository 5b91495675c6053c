//! The placement kernel: where an object resting on a support surface is in the world — the one
//! frame convention the scene graph, the filter and the simulator share.
//!
//! A pose ([`Pose2`]) is measured in its parent's *support frame*: origin at the centre of the
//! surface the object rests on (the table's top, a box's top, a container's inner floor) at the
//! surface's height, axes as the parent's. An object's own frame is the centre of its base, so an
//! object at pose `p` on a surface has its frame at `support_frame(parent, surface) * p`.

use crate::geometry::SupportSurface;
use crate::scene::Pose2;
use nalgebra::{Isometry3, Point2, Translation3};

/// The support frame of `surface` on a parent whose own frame is at `parent` in the world.
///
/// ```
/// use apf::geometry::{Rect2, SupportSurface};
/// use apf::scene::placement::support_frame;
/// use nalgebra::{Isometry3, Point2, Point3, Vector2};
/// let top = SupportSurface::rect(Rect2::new(Point2::new(0.01, 0.0), Vector2::new(0.03, 0.03)), 0.06);
/// let frame = support_frame(&Isometry3::translation(0.1, 0.0, 0.0), &top);
/// assert!((frame * Point3::origin() - Point3::new(0.11, 0.0, 0.06)).norm() < 1e-12);
/// ```
pub fn support_frame(parent: &Isometry3<f64>, surface: &SupportSurface) -> Isometry3<f64> {
    parent * Translation3::new(surface.area.centre.x, surface.area.centre.y, surface.z)
}

/// The world placement of an object at `pose` on `surface` of a parent at `parent`.
pub fn rest_on(parent: &Isometry3<f64>, surface: &SupportSurface, pose: &Pose2) -> Isometry3<f64> {
    support_frame(parent, surface) * pose.on_support(Point2::origin(), 0.0)
}
