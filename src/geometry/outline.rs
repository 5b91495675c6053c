//! Outlines: the shape of a footprint or a support surface seen from above — a rectangle, or a
//! disc for round things (a can's base and lid) — and the one set of tests every check of
//! support and containment uses: how far a point, or another outline placed on it, reaches
//! beyond it.

use super::support::Rect2;
use nalgebra::{Point2, Rotation2, Vector2};
use serde::{Deserialize, Serialize};

/// The shape of a footprint or support surface in its owner's frame, seen from above.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "shape", rename_all = "kebab-case")]
pub enum Outline {
    /// An axis-aligned rectangle.
    Rect(Rect2),
    /// A disc (a round base or lid): it looks the same at every yaw.
    Disc {
        /// The centre.
        centre: Point2<f64>,
        /// The radius.
        radius: f64,
    },
}

impl Outline {
    /// The axis-aligned rectangle bounding it (what samplers draw positions from).
    ///
    /// ```
    /// use apf::geometry::Outline;
    /// use nalgebra::Point2;
    /// let lid = Outline::Disc { centre: Point2::origin(), radius: 0.03 };
    /// assert_eq!(lid.bounds().half.x, 0.03);
    /// ```
    pub fn bounds(&self) -> Rect2 {
        match *self {
            Outline::Rect(rect) => rect,
            Outline::Disc { centre, radius } => Rect2::new(centre, Vector2::new(radius, radius)),
        }
    }

    /// How far `point` lies outside (0 inside): the larger axis overshoot for a rectangle, the
    /// distance past the rim for a disc.
    ///
    /// ```
    /// use apf::geometry::Outline;
    /// use nalgebra::Point2;
    /// let lid = Outline::Disc { centre: Point2::origin(), radius: 0.03 };
    /// // On the diagonal, 10.8 mm past the rim: inside the bounding square, not on the lid.
    /// let corner = Point2::new(0.0288, 0.0288);
    /// assert!((lid.overshoot(&corner) - 0.0107).abs() < 1e-4);
    /// ```
    pub fn overshoot(&self, point: &Point2<f64>) -> f64 {
        match *self {
            Outline::Rect(rect) => rect.overshoot(point),
            Outline::Disc { centre, radius } => ((point - centre).norm() - radius).max(0.0),
        }
    }

    /// How far `child`, placed with its own frame at `position` turned by `yaw` in this
    /// outline's frame, reaches beyond this outline (0 when it lies wholly within).
    ///
    /// ```
    /// use apf::geometry::{Outline, Rect2};
    /// use nalgebra::{Point2, Vector2};
    /// let floor = Outline::Rect(Rect2::new(Point2::origin(), Vector2::new(0.072, 0.072)));
    /// let can = Outline::Disc { centre: Point2::origin(), radius: 0.033 };
    /// // A can 3 mm clear of the wall stays clear at any yaw.
    /// let near_wall = Point2::new(0.036, 0.0);
    /// assert_eq!(floor.overhang(&can, near_wall, 0.785), 0.0);
    /// ```
    pub fn overhang(&self, child: &Outline, position: Point2<f64>, yaw: f64) -> f64 {
        let rotation = Rotation2::new(yaw);
        match *child {
            Outline::Rect(rect) => rect
                .corners()
                .iter()
                .map(|corner| self.overshoot(&(position + rotation * corner.coords)))
                .fold(0.0, f64::max),
            Outline::Disc { centre, radius } => {
                let at = position + rotation * centre.coords;
                match *self {
                    Outline::Rect(rect) => {
                        let offset = (at - rect.centre).abs() - rect.half;
                        (offset.x.max(offset.y) + radius).max(0.0)
                    }
                    Outline::Disc {
                        centre: own,
                        radius: own_radius,
                    } => ((at - own).norm() + radius - own_radius).max(0.0),
                }
            }
        }
    }

    /// The outline moved inward by `margin` on every side (what "with `margin` to spare" tests
    /// against).
    pub fn shrunk(&self, margin: f64) -> Outline {
        match *self {
            Outline::Rect(rect) => Outline::Rect(Rect2::new(
                rect.centre,
                rect.half.add_scalar(-margin).map(|h| h.max(0.0)),
            )),
            Outline::Disc { centre, radius } => Outline::Disc {
                centre,
                radius: (radius - margin).max(0.0),
            },
        }
    }

    /// Half the extents of the axis-aligned box it covers when turned by `yaw`.
    ///
    /// ```
    /// use apf::geometry::{Outline, Rect2};
    /// use nalgebra::{Point2, Vector2};
    /// let block = Outline::Rect(Rect2::new(Point2::origin(), Vector2::new(0.03, 0.03)));
    /// let half = block.rotated_half(std::f64::consts::FRAC_PI_4);
    /// assert!((half.x - 0.03 * 2f64.sqrt()).abs() < 1e-12);
    /// ```
    pub fn rotated_half(&self, yaw: f64) -> Vector2<f64> {
        match *self {
            Outline::Rect(rect) => {
                let (s, c) = yaw.sin_cos();
                let (s, c) = (s.abs(), c.abs());
                Vector2::new(
                    c * rect.half.x + s * rect.half.y,
                    s * rect.half.x + c * rect.half.y,
                )
            }
            Outline::Disc { radius, .. } => Vector2::new(radius, radius),
        }
    }

    /// The disc through `points` (about the origin) when they lie on one — at least 12 points
    /// on the outermost ring (within 2% of its radius), centred, with no angular gap over 45°,
    /// as a many-sided prism's are — else `None`. Meshes have no outline of their own; this
    /// tells a can from a box.
    pub(crate) fn disc_through(points: impl Iterator<Item = Point2<f64>>) -> Option<Outline> {
        let points: Vec<Point2<f64>> = points.collect();
        let radius = points.iter().map(|p| p.coords.norm()).fold(0.0, f64::max);
        if radius <= 0.0 {
            return None;
        }
        let mut angles: Vec<f64> = points
            .iter()
            .filter(|p| p.coords.norm() >= radius / 1.02)
            .map(|p| p.y.atan2(p.x))
            .collect();
        angles.sort_by(f64::total_cmp);
        angles.dedup_by(|a, b| (*a - *b).abs() < 1e-6);
        let centroid = points.iter().map(|p| p.coords).sum::<Vector2<f64>>() / points.len() as f64;
        let widest_gap = angles
            .windows(2)
            .map(|w| w[1] - w[0])
            .chain(
                angles
                    .first()
                    .zip(angles.last())
                    .map(|(a, b)| a + std::f64::consts::TAU - b),
            )
            .fold(0.0, f64::max);
        let round = angles.len() >= 12
            && widest_gap <= std::f64::consts::FRAC_PI_4 + 1e-9
            && centroid.norm() < 0.02 * radius;
        round.then_some(Outline::Disc {
            centre: Point2::origin(),
            radius,
        })
    }
}

impl From<Rect2> for Outline {
    fn from(rect: Rect2) -> Outline {
        Outline::Rect(rect)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_polygon_of_many_sides_is_a_disc_and_a_square_is_not() {
        let ring = |sides: usize| {
            (0..sides).map(move |k| {
                let angle = k as f64 * std::f64::consts::TAU / sides as f64;
                Point2::new(0.033 * angle.cos(), 0.033 * angle.sin())
            })
        };
        assert!(matches!(
            Outline::disc_through(ring(24)),
            Some(Outline::Disc { radius, .. }) if (radius - 0.033).abs() < 1e-12
        ));
        assert_eq!(Outline::disc_through(ring(4)), None);
        assert_eq!(Outline::disc_through(ring(8)), None);
    }

    #[test]
    fn a_rotated_box_overhangs_by_its_corner() {
        let top = Outline::Rect(Rect2::new(Point2::origin(), Vector2::new(0.03, 0.03)));
        let block = Outline::Rect(Rect2::new(Point2::origin(), Vector2::new(0.03, 0.03)));
        assert_eq!(top.overhang(&block, Point2::origin(), 0.0), 0.0);
        let turned = top.overhang(&block, Point2::origin(), std::f64::consts::FRAC_PI_4);
        assert!((turned - 0.03 * (2f64.sqrt() - 1.0)).abs() < 1e-12);
    }
}
