//! Support surfaces: the flat, upward-facing rectangles other objects can rest on, and the
//! footprints objects rest with.

use nalgebra::{Point2, Vector2};
use serde::{Deserialize, Serialize};

/// An axis-aligned rectangle in the xy plane of an object's frame.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Rect2 {
    /// The centre.
    pub centre: Point2<f64>,
    /// Half the side lengths.
    pub half: Vector2<f64>,
}

impl Rect2 {
    /// The rectangle from its centre and half side lengths.
    pub fn new(centre: Point2<f64>, half: Vector2<f64>) -> Rect2 {
        Rect2 { centre, half }
    }

    /// How far `point` lies outside the rectangle (0 inside), measured as the larger overshoot
    /// of the two axes.
    ///
    /// ```
    /// use apf::geometry::Rect2;
    /// use nalgebra::{Point2, Vector2};
    /// let square = Rect2::new(Point2::origin(), Vector2::new(1.0, 1.0));
    /// assert_eq!(square.overshoot(&Point2::new(0.5, 0.0)), 0.0);
    /// assert_eq!(square.overshoot(&Point2::new(1.5, -1.25)), 0.5);
    /// ```
    pub fn overshoot(&self, point: &Point2<f64>) -> f64 {
        let offset = (point - self.centre).abs() - self.half;
        offset.x.max(offset.y).max(0.0)
    }

    /// The four corners, counter-clockwise from the lowest.
    pub fn corners(&self) -> [Point2<f64>; 4] {
        let (c, h) = (self.centre, self.half);
        [
            Point2::new(c.x - h.x, c.y - h.y),
            Point2::new(c.x + h.x, c.y - h.y),
            Point2::new(c.x + h.x, c.y + h.y),
            Point2::new(c.x - h.x, c.y + h.y),
        ]
    }

    /// The area.
    pub fn area(&self) -> f64 {
        4.0 * self.half.x * self.half.y
    }
}

/// A flat surface an object can rest on: an outline at height `z` of its owner's frame. A child
/// resting on it has its pose measured from the bounding rectangle's centre (its support frame).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct SupportSurface {
    /// The rectangle bounding the usable area.
    pub area: Rect2,
    /// The usable area's real shape (a can's lid is a disc) in the support frame — centred
    /// where `area` is: what support and containment test.
    pub outline: super::Outline,
    /// Its height above the owner's base.
    pub z: f64,
}

impl SupportSurface {
    /// A rectangular surface.
    pub fn rect(area: Rect2, z: f64) -> SupportSurface {
        SupportSurface {
            area,
            outline: Rect2::new(Point2::origin(), area.half).into(),
            z,
        }
    }
}
