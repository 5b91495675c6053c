//! A plane fitted to points: RANSAC (three-point hypotheses, the most inliers win) refined by
//! least squares (the inliers' centroid and their covariance's smallest eigenvector), so a few
//! outliers cannot tilt it and noise averages out.

use nalgebra::{Matrix3, Point3, Vector3};
use rand::{RngExt, SeedableRng};

/// The plane `normal · p = offset`, `normal` of unit length.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Plane {
    /// Unit normal.
    pub normal: Vector3<f64>,
    /// Signed distance of the plane from the origin along the normal.
    pub offset: f64,
}

impl Plane {
    /// The signed distance of `p` from the plane.
    pub fn distance(&self, p: &Point3<f64>) -> f64 {
        self.normal.dot(&p.coords) - self.offset
    }

    /// The same plane with the normal on the side of `point` (the camera, for a table).
    pub fn facing(self, point: &Point3<f64>) -> Plane {
        if self.distance(point) < 0.0 {
            Plane {
                normal: -self.normal,
                offset: -self.offset,
            }
        } else {
            self
        }
    }
}

/// What [`fit_plane`] does.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlaneOptions {
    /// A point within this of the plane is an inlier, metres.
    pub threshold: f64,
    /// RANSAC hypotheses.
    pub iterations: usize,
    /// Only planes whose normal is within `max_tilt` radians of this direction (either sign).
    pub up: Option<Vector3<f64>>,
    /// The largest tilt from `up`.
    pub max_tilt: f64,
    /// The hypotheses' seed.
    pub seed: u64,
}

impl Default for PlaneOptions {
    fn default() -> PlaneOptions {
        PlaneOptions {
            // A Kinect's noise and disparity step at 2 m are about 6 mm each.
            threshold: 0.015,
            iterations: 300,
            up: None,
            max_tilt: 30f64.to_radians(),
            seed: 0,
        }
    }
}

/// A fitted plane and how well it fits.
#[derive(Clone, Debug, PartialEq)]
pub struct PlaneFit {
    /// The plane.
    pub plane: Plane,
    /// Indices of the points within the threshold.
    pub inliers: Vec<usize>,
    /// Root-mean-square distance of the inliers, metres.
    pub rms: f64,
}

/// At most this many points enter the RANSAC scoring (an even subsample); the refinement uses
/// every point.
const SCORED_POINTS: usize = 5_000;

/// Fits the plane with the most inliers among `points`; `None` with fewer than three points or
/// no hypothesis meeting `options.up`.
///
/// ```
/// use apf::sensor::plane::{fit_plane, PlaneOptions};
/// use nalgebra::Point3;
/// let mut points: Vec<_> = (0..400)
///     .map(|i| Point3::new((i % 20) as f64 * 0.05, (i / 20) as f64 * 0.05, 0.3))
///     .collect();
/// points.push(Point3::new(0.5, 0.5, 1.0)); // an outlier
/// let fit = fit_plane(&points, &PlaneOptions::default()).unwrap();
/// assert!((fit.plane.normal.z.abs() - 1.0).abs() < 1e-9);
/// assert_eq!(fit.inliers.len(), 400);
/// ```
pub fn fit_plane(points: &[Point3<f64>], options: &PlaneOptions) -> Option<PlaneFit> {
    if points.len() < 3 {
        return None;
    }
    let stride = points.len().div_ceil(SCORED_POINTS).max(1);
    let scored: Vec<&Point3<f64>> = points.iter().step_by(stride).collect();
    let mut rng = rand::rngs::ChaCha8Rng::seed_from_u64(options.seed);
    let mut best: Option<(usize, Plane)> = None;
    for _ in 0..options.iterations {
        let [a, b, c] = [0; 3].map(|_| points[rng.random_range(0..points.len())]);
        let normal = (b - a).cross(&(c - a));
        if normal.norm() < 1e-9 {
            continue;
        }
        let normal = normal.normalize();
        if !acceptable(&normal, options) {
            continue;
        }
        let plane = Plane {
            normal,
            offset: normal.dot(&a.coords),
        };
        let count = scored
            .iter()
            .filter(|p| plane.distance(p).abs() <= options.threshold)
            .count();
        if best.as_ref().is_none_or(|(most, _)| count > *most) {
            best = Some((count, plane));
        }
    }
    let (_, mut plane) = best?;
    // Two rounds: the least-squares plane of the inliers, then of the inliers of that.
    for _ in 0..2 {
        let inliers = inliers_of(points, &plane, options.threshold);
        plane = least_squares(points, &inliers).unwrap_or(plane);
    }
    let inliers = inliers_of(points, &plane, options.threshold);
    let rms = (inliers
        .iter()
        .map(|i| plane.distance(&points[*i]).powi(2))
        .sum::<f64>()
        / inliers.len().max(1) as f64)
        .sqrt();
    Some(PlaneFit {
        plane,
        inliers,
        rms,
    })
}

fn acceptable(normal: &Vector3<f64>, options: &PlaneOptions) -> bool {
    options
        .up
        .is_none_or(|up| normal.dot(&up.normalize()).abs() >= options.max_tilt.cos())
}

fn inliers_of(points: &[Point3<f64>], plane: &Plane, threshold: f64) -> Vec<usize> {
    (0..points.len())
        .filter(|i| plane.distance(&points[*i]).abs() <= threshold)
        .collect()
}

/// The plane through the centroid of `points[indices]` normal to their least spread.
fn least_squares(points: &[Point3<f64>], indices: &[usize]) -> Option<Plane> {
    if indices.len() < 3 {
        return None;
    }
    let n = indices.len() as f64;
    let centroid = indices
        .iter()
        .fold(Vector3::zeros(), |sum, i| sum + points[*i].coords)
        / n;
    let covariance = indices.iter().fold(Matrix3::zeros(), |sum, i| {
        let d = points[*i].coords - centroid;
        sum + d * d.transpose()
    }) / n;
    let eigen = covariance.symmetric_eigen();
    let smallest = eigen.eigenvalues.imin();
    let normal = eigen.eigenvectors.column(smallest).into_owned().normalize();
    Some(Plane {
        normal,
        offset: normal.dot(&centroid),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand_distr::{Distribution, Normal};

    #[test]
    fn a_noisy_tilted_plane_with_clutter_is_recovered() {
        let mut rng = rand::rngs::ChaCha8Rng::seed_from_u64(7);
        let truth = Plane {
            normal: Vector3::new(0.1, -0.2, 1.0).normalize(),
            offset: 0.4,
        };
        let noise = Normal::new(0.0, 0.003).expect("σ");
        let mut points = Vec::new();
        for i in 0..3000 {
            let (x, y) = ((i % 60) as f64 * 0.02, (i / 60) as f64 * 0.02);
            let z = (truth.offset - truth.normal.x * x - truth.normal.y * y) / truth.normal.z;
            points.push(Point3::new(x, y, z + noise.sample(&mut rng)));
        }
        for _ in 0..1000 {
            points.push(Point3::new(
                rng.random_range(0.0..1.2),
                rng.random_range(0.0..1.0),
                rng.random_range(0.5..0.9),
            ));
        }
        let fit = fit_plane(&points, &PlaneOptions::default()).expect("a plane");
        let plane = fit.plane.facing(&Point3::new(0.0, 0.0, 10.0));
        assert!(plane.normal.angle(&truth.normal).to_degrees() < 0.5);
        assert!((plane.offset - truth.offset).abs() < 0.002);
        assert!(fit.rms < 0.005);
        let sideways = PlaneOptions {
            up: Some(Vector3::x()),
            ..PlaneOptions::default()
        };
        let fit = fit_plane(&points, &sideways);
        assert!(fit.is_none_or(|f| f.inliers.len() < 1500));
    }
}
