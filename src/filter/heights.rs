//! Heights above the table, per pixel and smoothed: what finds objects too low for a single
//! reading to tell from the table's noise (a tray's 5 mm floor is under 2σ of a Kinect's
//! noise at a metre), and where low flat containers stand.
//!
//! A single reading says little about a surface a few millimetres up; the mean of the readings
//! around it (a 5 × 5 window, about 4 cm at the working resolution) has a fifth of the noise.
//! [`HeightMap::low`] marks pixels whose smoothed height is clearly above the table but far
//! below any solid's top; [`HeightMap::plateaus`] joins them into regions and fits each the
//! smallest rectangle: where a tray's floor, or a bowl's, is seen.

use crate::geometry::Rect2;
use crate::sensor::{Camera, DepthImage, KinectNoise};
use nalgebra::{Point2, Vector2};

/// Half the smoothing window, pixels.
const HALF_WINDOW: isize = 2;

/// A smoothed height counts as above the table from this height (metres) …
const LOW_FROM: f64 = 0.003;

/// … or this many standard deviations of the smoothed noise, whichever is more.
const LOW_SIGMAS: f64 = 4.0;

/// A low surface is one whose smoothed height stays under this (metres): floors and trays,
/// not the tops of solids.
const LOW_BELOW: f64 = 0.015;

/// Low pixels are eroded by this many pixels before they are joined: the window's mean lifts
/// the table beside a wall, and a rectangle fitted to them would grow by as much.
const EROSION: isize = HALF_WINDOW;

/// Plateaus of fewer pixels than this are noise or object bottoms.
const MIN_PLATEAU: usize = 20;

/// Per pixel of an observation: the height above the table of its reading, and the mean over
/// its window.
#[derive(Clone, Debug)]
pub struct HeightMap {
    width: usize,
    height: usize,
    /// The reading's point (table frame), where there is one over the table.
    points: Vec<Option<nalgebra::Point3<f64>>>,
    /// The window mean of the heights and the noise of that mean (metres).
    smoothed: Vec<Option<(f64, f64)>>,
}

/// A low flat region of the image: where a tray's or a bowl's floor may be seen.
#[derive(Clone, Debug, PartialEq)]
pub struct Plateau {
    /// The smallest rectangle holding its points on the table (table frame).
    pub area: Rect2,
    /// The rectangle's turn about the vertical (radians, modulo a quarter turn).
    pub yaw: f64,
    /// Its pixels.
    pub pixels: usize,
}

impl HeightMap {
    /// The heights of `observation` (at the camera's resolution) over `table` (its top's area
    /// in the table frame; readings off it are left out).
    pub fn new(observation: &DepthImage, camera: &Camera, table: &Rect2) -> HeightMap {
        let (width, height) = (observation.width() as usize, observation.height() as usize);
        let points: Vec<_> = (0..width * height)
            .map(|index| {
                let (u, v) = (index % width, index / width);
                let z = observation.get(u as u32, v as u32)?;
                let point = camera.back_project(u as f64, v as f64, z as f64);
                (table.overshoot(&point.xy()) == 0.0).then_some(point)
            })
            .collect();
        let kinect = KinectNoise::default();
        let smoothed = (0..width * height)
            .map(|index| {
                let (u, v) = ((index % width) as isize, (index / width) as isize);
                points[index]?;
                let (mut sum, mut count, mut depth) = (0.0, 0usize, 0.0);
                for dv in -HALF_WINDOW..=HALF_WINDOW {
                    for du in -HALF_WINDOW..=HALF_WINDOW {
                        let (x, y) = (u + du, v + dv);
                        if x < 0 || y < 0 || x as usize >= width || y as usize >= height {
                            continue;
                        }
                        let k = y as usize * width + x as usize;
                        if let Some(p) = points[k] {
                            sum += p.z;
                            count += 1;
                            depth += observation.data()[k] as f64;
                        }
                    }
                }
                let n = count as f64;
                Some((sum / n, kinect.sigma(depth / n) / n.sqrt()))
            })
            .collect();
        HeightMap {
            width,
            height,
            points,
            smoothed,
        }
    }

    /// The reading of pixel `index` as a point of the table frame, where it lies over the table.
    pub fn point(&self, index: usize) -> Option<nalgebra::Point3<f64>> {
        self.points[index]
    }

    /// Whether pixel `index` sees a low surface: its smoothed height clearly above the table
    /// and below [`LOW_BELOW`], its own reading too.
    pub fn low(&self, index: usize) -> bool {
        match (self.points[index], self.smoothed[index]) {
            (Some(point), Some((mean, sigma))) => {
                mean > LOW_FROM.max(LOW_SIGMAS * sigma)
                    && mean < LOW_BELOW
                    && point.z < 2.0 * LOW_BELOW
            }
            _ => false,
        }
    }

    /// The low regions (8-connected) of at least [`MIN_PLATEAU`] pixels, largest first, after
    /// an erosion by [`EROSION`] pixels.
    pub fn plateaus(&self) -> Vec<Plateau> {
        let (w, h) = (self.width as isize, self.height as isize);
        let low: Vec<bool> = (0..self.points.len()).map(|i| self.low(i)).collect();
        let marked: Vec<Option<()>> = (0..self.points.len())
            .map(|i| {
                let (u, v) = ((i % self.width) as isize, (i / self.width) as isize);
                let inner = (-EROSION..=EROSION).all(|dv| {
                    (-EROSION..=EROSION).all(|du| {
                        let (x, y) = (u + du, v + dv);
                        x >= 0 && y >= 0 && x < w && y < h && low[(y * w + x) as usize]
                    })
                });
                inner.then_some(())
            })
            .collect();
        let mut plateaus: Vec<Plateau> = super::groups::regions(&marked, self.width, self.height)
            .into_iter()
            .filter(|pixels| pixels.len() >= MIN_PLATEAU)
            .filter_map(|pixels| {
                let xy: Vec<Point2<f64>> = pixels
                    .iter()
                    .filter_map(|i| self.points[*i].map(|p| p.xy()))
                    .collect();
                let (area, yaw) = smallest_rectangle(&xy)?;
                Some(Plateau {
                    area,
                    yaw,
                    pixels: pixels.len(),
                })
            })
            .collect();
        plateaus.sort_by_key(|p| std::cmp::Reverse(p.pixels));
        plateaus
    }
}

/// The smallest rectangle (by area, over 18 turns of a quarter turn) holding `points`: its
/// centre and half sides in the table frame, its sides along the turn; `None` for fewer than
/// three points.
pub fn smallest_rectangle(points: &[Point2<f64>]) -> Option<(Rect2, f64)> {
    const TURNS: usize = 18;
    // Drawn once: the data-driven start asks for rectangles by the ten thousand.
    static TURNED: std::sync::LazyLock<[(f64, f64, f64); TURNS]> = std::sync::LazyLock::new(|| {
        std::array::from_fn(|k| {
            let angle = k as f64 * std::f64::consts::FRAC_PI_2 / TURNS as f64;
            let (s, c) = angle.sin_cos();
            (angle, s, c)
        })
    });
    if points.len() < 3 {
        return None;
    }
    TURNED
        .iter()
        .map(|&(angle, s, c)| {
            let (mut low, mut high) = (
                Vector2::repeat(f64::INFINITY),
                Vector2::repeat(f64::NEG_INFINITY),
            );
            for p in points {
                let local = Vector2::new(c * p.x + s * p.y, -s * p.x + c * p.y);
                low = low.inf(&local);
                high = high.sup(&local);
            }
            let middle = (low + high) / 2.0;
            let centre = Point2::new(c * middle.x - s * middle.y, s * middle.x + c * middle.y);
            (Rect2::new(centre, (high - low) / 2.0), angle)
        })
        .min_by(|a, b| (a.0.half.x * a.0.half.y).total_cmp(&(b.0.half.x * b.0.half.y)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_smallest_rectangle_of_a_turned_grid_finds_its_turn_and_centre() {
        let (s, c) = 0.4f64.sin_cos();
        let points: Vec<Point2<f64>> = (0..=10)
            .flat_map(|i| (0..=6).map(move |j| (i as f64 * 0.03 - 0.15, j as f64 * 0.03 - 0.09)))
            .map(|(x, y)| Point2::new(0.1 + c * x - s * y, -0.05 + s * x + c * y))
            .collect();
        let (area, yaw) = smallest_rectangle(&points).expect("a rectangle");
        assert!(
            (area.centre - Point2::new(0.1, -0.05)).norm() < 1e-6,
            "{area:?}"
        );
        assert!((yaw - 0.4).abs() < 0.05, "{yaw}");
        assert!(
            (area.half - Vector2::new(0.15, 0.09)).norm() < 0.01,
            "{area:?}"
        );
    }
}
