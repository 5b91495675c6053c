//! `Pose2`: where an object rests in its parent's support frame.

use nalgebra::{Isometry3, Point2, Translation3, UnitQuaternion, Vector3};
use serde::{Deserialize, Serialize};

/// A pose on a support surface: a position (metres) and a rotation about the vertical (radians),
/// measured in the parent's support frame — the centre of the surface the object rests on, axes
/// as the parent's. The pose fluents `x`, `y` and `yaw` of the tabletop domain.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Pose2 {
    /// Along the parent's x axis.
    pub x: f64,
    /// Along the parent's y axis.
    pub y: f64,
    /// Rotation about the vertical, counter-clockwise seen from above.
    pub yaw: f64,
}

impl Pose2 {
    /// The pose `(x, y, yaw)`.
    pub fn new(x: f64, y: f64, yaw: f64) -> Pose2 {
        Pose2 { x, y, yaw }
    }

    /// The position as a point of the support plane.
    pub fn position(&self) -> Point2<f64> {
        Point2::new(self.x, self.y)
    }

    /// The 3D placement this pose gives on a support at height `z`, with `origin` the support
    /// frame's centre.
    ///
    /// ```
    /// use apf::scene::Pose2;
    /// use nalgebra::{Point2, Point3};
    /// let pose = Pose2::new(0.1, 0.0, std::f64::consts::FRAC_PI_2);
    /// let placed = pose.on_support(Point2::origin(), 0.06);
    /// let corner = placed * Point3::new(0.03, 0.0, 0.0);
    /// assert!((corner - Point3::new(0.1, 0.03, 0.06)).norm() < 1e-12);
    /// ```
    pub fn on_support(&self, origin: Point2<f64>, z: f64) -> Isometry3<f64> {
        Isometry3::from_parts(
            Translation3::new(origin.x + self.x, origin.y + self.y, z),
            UnitQuaternion::from_axis_angle(&Vector3::z_axis(), self.yaw),
        )
    }

    /// Whether every component is a finite number.
    pub fn is_finite(&self) -> bool {
        self.x.is_finite() && self.y.is_finite() && self.yaw.is_finite()
    }
}
