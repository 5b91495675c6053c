//! Where a container's walls are seen: poses of a tray or a bowl standing on the table that
//! the observed points trace.
//!
//! A shallow tray shows little of itself: its floor is 5 mm above the table, under two of the
//! Kinect's standard deviations at a metre, and what stands in it hides the rest, so
//! [`super::heights`]' plateaus often miss it. Its walls are what the camera sees: their top
//! and the outer face of the near ones, the inner face of the far ones, all at heights a
//! floor never reaches and all within the ring between the container's outer outline and its
//! inner one. A container left where it is not, holding what stands beside it, explains
//! almost all the image (the walls are thin) and no small step carries it 20 cm across the
//! table; so the points themselves propose where it stands.
//!
//! Every turn of the container (in steps of [`YAW_STEP`]) is tried: each point at wall height
//! votes for every centre that puts it within the ring, and the centres with most votes are
//! the proposals. A tall object's side face has points at wall height too, which line up with
//! it as well as a wall's; those with readings above the rim over them (within [`OVER`]) do not
//! vote.

use crate::geometry::Geometry;
use nalgebra::{Point2, Point3};
use std::collections::HashSet;

/// The turns tried, radians.
const YAW_STEP: f64 = 3.0 * std::f64::consts::PI / 180.0;

/// Accumulator cells, metres.
const CELL: f64 = 0.005;

/// A reading counts as on the walls this far beyond their outline (noise, the pixel's
/// footprint).
const TOLERANCE: f64 = 0.008;

/// A reading with another above the rim within this distance on the table belongs to a taller
/// object's side.
const OVER: f64 = 0.01;

/// Proposals apart by less than this (metres) and [`SAME_TURN`] are one.
const SAME_PLACE: f64 = 0.03;

/// See [`SAME_PLACE`] (radians).
const SAME_TURN: f64 = 0.15;

/// A container's pose on the table that the readings at its walls' height support.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RimPose {
    /// The centre of its footprint on the table (table frame).
    pub centre: Point2<f64>,
    /// Its turn about the vertical (radians, within its symmetry period).
    pub yaw: f64,
    /// The readings on its walls at that pose.
    pub votes: u32,
}

/// Up to `count` distinct poses of container `geometry` standing on the table whose walls
/// hold the most of `points` (table frame), most votes first. Empty for a geometry without a
/// cavity, or where no pose gathers a dozen readings.
pub fn rim_poses(points: &[Point3<f64>], geometry: &Geometry, count: usize) -> Vec<RimPose> {
    let Some(cavity) = geometry.cavity else {
        return Vec::new();
    };
    let outer = geometry.footprint.half;
    let inner = cavity.area.half;
    let (low, high) = (cavity.z + 0.008, geometry.size.z + TOLERANCE);
    let walls = wall_readings(points, low, high);
    let period = geometry.yaw_period().unwrap_or(2.0 * std::f64::consts::PI);
    let turns = (period / YAW_STEP).round().max(1.0) as usize;
    let mut found: Vec<RimPose> = (0..turns)
        .flat_map(|k| {
            let yaw = k as f64 * period / turns as f64;
            peaks(&walls, yaw, outer, inner)
        })
        .collect();
    found.sort_by_key(|pose| std::cmp::Reverse(pose.votes));
    let mut kept: Vec<RimPose> = Vec::new();
    for pose in found {
        let turn = |a: f64, b: f64| {
            let d = (a - b).rem_euclid(period);
            d.min(period - d)
        };
        let same = kept.iter().any(|k| {
            (k.centre - pose.centre).norm() < SAME_PLACE && turn(k.yaw, pose.yaw) < SAME_TURN
        });
        if !same && pose.votes >= 12 {
            kept.push(pose);
        }
        if kept.len() == count {
            break;
        }
    }
    kept
}

/// The readings between heights `low` and `high` with none above `high` over them.
fn wall_readings(points: &[Point3<f64>], low: f64, high: f64) -> Vec<Point2<f64>> {
    let cell = |p: &Point3<f64>| ((p.x / OVER).floor() as i64, (p.y / OVER).floor() as i64);
    let above: HashSet<(i64, i64)> = points.iter().filter(|p| p.z > high).map(cell).collect();
    points
        .iter()
        .filter(|p| p.z >= low && p.z <= high)
        .filter(|p| {
            let (x, y) = cell(p);
            !(-1..=1).any(|dx| (-1..=1).any(|dy| above.contains(&(x + dx, y + dy))))
        })
        .map(|p| p.xy())
        .collect()
}

/// At turn `yaw`, the two best-supported centres at least [`SAME_PLACE`] apart.
fn peaks(
    walls: &[Point2<f64>],
    yaw: f64,
    outer: nalgebra::Vector2<f64>,
    inner: nalgebra::Vector2<f64>,
) -> Vec<RimPose> {
    if walls.is_empty() {
        return Vec::new();
    }
    let (s, c) = yaw.sin_cos();
    // In the container's turned frame its outline is axis-aligned: a reading q lies on the
    // walls of a container centred at m when q − m is in the ring, i.e. m is in the ring
    // around q. Each reading adds its ring to a summed-area grid.
    let turned: Vec<Point2<f64>> = walls
        .iter()
        .map(|p| Point2::new(c * p.x + s * p.y, -s * p.x + c * p.y))
        .collect();
    let (reach_x, reach_y) = (outer.x + TOLERANCE, outer.y + TOLERANCE);
    let (hole_x, hole_y) = (inner.x - TOLERANCE, inner.y - TOLERANCE);
    let min_x = turned.iter().map(|q| q.x).fold(f64::INFINITY, f64::min) - reach_x;
    let min_y = turned.iter().map(|q| q.y).fold(f64::INFINITY, f64::min) - reach_y;
    let max_x = turned.iter().map(|q| q.x).fold(f64::NEG_INFINITY, f64::max) + reach_x;
    let max_y = turned.iter().map(|q| q.y).fold(f64::NEG_INFINITY, f64::max) + reach_y;
    let width = ((max_x - min_x) / CELL).ceil() as usize + 2;
    let height = ((max_y - min_y) / CELL).ceil() as usize + 2;
    let mut grid = vec![0i32; width * height];
    let index = |x: f64, y: f64| {
        let i = (((x - min_x) / CELL).round().max(0.0) as usize).min(width - 1);
        let j = (((y - min_y) / CELL).round().max(0.0) as usize).min(height - 1);
        (i, j)
    };
    let mut stamp = |x0: f64, y0: f64, x1: f64, y1: f64, sign: i32| {
        let (i0, j0) = index(x0, y0);
        let (i1, j1) = index(x1, y1);
        let (i1, j1) = ((i1 + 1).min(width - 1), (j1 + 1).min(height - 1));
        grid[j0 * width + i0] += sign;
        grid[j0 * width + i1] -= sign;
        grid[j1 * width + i0] -= sign;
        grid[j1 * width + i1] += sign;
    };
    for q in &turned {
        stamp(
            q.x - reach_x,
            q.y - reach_y,
            q.x + reach_x,
            q.y + reach_y,
            1,
        );
        if hole_x > 0.0 && hole_y > 0.0 {
            stamp(q.x - hole_x, q.y - hole_y, q.x + hole_x, q.y + hole_y, -1);
        }
    }
    for j in 0..height {
        for i in 1..width {
            grid[j * width + i] += grid[j * width + i - 1];
        }
    }
    for j in 1..height {
        for i in 0..width {
            grid[j * width + i] += grid[(j - 1) * width + i];
        }
    }
    let at = |k: usize| {
        let (i, j) = (k % width, k / width);
        let (x, y) = (min_x + i as f64 * CELL, min_y + j as f64 * CELL);
        // Back from the turned frame to the table's.
        Point2::new(c * x - s * y, s * x + c * y)
    };
    let mut best: Vec<RimPose> = Vec::new();
    for _ in 0..2 {
        let top = (0..grid.len())
            .filter(|k| {
                best.iter()
                    .all(|b| (at(*k) - b.centre).norm() >= SAME_PLACE)
            })
            .max_by_key(|k| grid[*k]);
        let Some(k) = top.filter(|k| grid[*k] > 0) else {
            break;
        };
        best.push(RimPose {
            centre: at(k),
            yaw,
            votes: grid[k] as u32,
        });
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::GeometryDb;

    /// Points on the walls of a tray centred at `centre`, turned by `yaw`: its rim and the
    /// outer face of its near long wall.
    fn tray_walls(geometry: &Geometry, centre: Point2<f64>, yaw: f64) -> Vec<Point3<f64>> {
        let half = geometry.footprint.half;
        let (s, c) = yaw.sin_cos();
        let mut local = Vec::new();
        let steps = 60;
        for k in 0..=steps {
            let t = k as f64 / steps as f64;
            let x = -half.x + 2.0 * half.x * t;
            let y = -half.y + 2.0 * half.y * t;
            local.push((x, half.y - 0.002, geometry.size.z));
            local.push((x, -half.y + 0.002, geometry.size.z));
            local.push((half.x - 0.002, y, geometry.size.z));
            local.push((-half.x + 0.002, y, geometry.size.z));
            local.push((x, -half.y, 0.6 * geometry.size.z));
        }
        local
            .into_iter()
            .map(|(x, y, z)| Point3::new(centre.x + c * x - s * y, centre.y + s * x + c * y, z))
            .collect()
    }

    #[test]
    fn a_tray_is_found_where_its_walls_are_among_a_tall_boxs_sides() {
        let database = GeometryDb::bundled();
        let tray = database.get("tray-30cm").expect("the tray");
        let (centre, yaw) = (Point2::new(0.12, -0.08), 0.4);
        let mut points = tray_walls(tray, centre, yaw);
        // A cereal box's near face beside it: readings from the table to 27 cm.
        for k in 0..40 {
            for h in 0..27 {
                points.push(Point3::new(-0.2 + 0.005 * k as f64, 0.1, 0.01 * h as f64));
            }
        }
        let found = rim_poses(&points, tray, 3);
        let first = found.first().expect("a proposal");
        assert!((first.centre - centre).norm() < 0.01, "{first:?}");
        let turn = (first.yaw - yaw).rem_euclid(std::f64::consts::PI);
        assert!(turn.min(std::f64::consts::PI - turn) < 0.06, "{first:?}");
    }

    #[test]
    fn nothing_is_proposed_for_a_solid_or_without_readings() {
        let database = GeometryDb::bundled();
        let block = database.get("block-6cm").expect("the block");
        let tray = database.get("tray-30cm").expect("the tray");
        assert!(rim_poses(&[Point3::new(0.0, 0.0, 0.02)], block, 3).is_empty());
        assert!(rim_poses(&[], tray, 3).is_empty());
    }
}
