//! Which scene graphs the observed heights allow, before a particle is drawn: a cheap,
//! sound cut of the graphs a belief has to weigh.
//!
//! Seen from a camera above every object, the top of an object is either seen or hidden
//! behind something nearer the camera along the same ray — and that ray is higher there, so
//! something at least as high is seen. Hence no object of a right graph stands higher than the
//! highest reading (plus noise), and the highest reading is some object's top: the tallest
//! stack of a right graph reaches it (less noise). Both bounds need no poses, only each
//! object's height above the table through its chain of supports, so a group of six objects'
//! 1,600 graphs shrink to those whose stacks are as tall as the image shows.
//!
//! The same bounds cut the factored belief's assignments of objects to groups
//! ([`HeightBounds::admits_objects`]).
//!
//! When no graph meets both bounds — something the model does not know stands tallest, or a
//! group was assigned too few objects — only the upper bound is applied (nothing known can be
//! taller than what is seen); when none meets even that, every graph stays: the cut never
//! leaves a belief without hypotheses.

use super::hypotheses::Structure;
use super::initialize::ObservedPoints;
use super::model::Model;
use crate::scene::Pose2;

/// How much higher than the highest reading an object's top may stand (metres): the reading's
/// noise and a mesh's top below its bounding box.
const ABOVE: f64 = 0.02;

/// How much higher the highest reading may be than the tallest top (metres): the noise of
/// the highest of many readings.
const BELOW: f64 = 0.025;

/// The camera must see every top from above by this much for the bounds to hold (metres).
const CAMERA_CLEARANCE: f64 = 0.1;

/// What the observed heights allow of a graph's tallest top.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HeightBounds {
    /// The highest reading above the table (metres).
    pub highest: f64,
}

impl HeightBounds {
    /// The bounds of an observation's points; `None` where they do not hold: no reading above
    /// the table, or a camera not clear above the highest.
    pub fn of(model: &Model, points: &ObservedPoints) -> Option<HeightBounds> {
        let highest = points.highest()?;
        (model.renderer.camera().centre().z >= highest + CAMERA_CLEARANCE)
            .then_some(HeightBounds { highest })
    }

    /// Whether no top of a graph whose tallest top is `tallest` stands above what is seen.
    pub fn below(&self, tallest: f64) -> bool {
        tallest <= self.highest + ABOVE
    }

    /// Whether a graph whose tallest top is `tallest` reaches what is seen.
    pub fn reaches(&self, tallest: f64) -> bool {
        tallest >= self.highest - BELOW
    }

    /// Whether a graph whose tallest top is `tallest` meets both bounds.
    pub fn admits(&self, tallest: f64) -> bool {
        self.below(tallest) && self.reaches(tallest)
    }

    /// Whether objects of these heights can be what is seen: none taller than the highest
    /// reading (an object's top stands at least its own height up), and all of them stacked
    /// reaching it (no graph of theirs stands taller than that). The factored belief's cut of
    /// assignments: a 27 cm box cannot be in a group seen 8 cm high, nor two blocks in a group
    /// seen 20 cm high.
    pub fn admits_objects(&self, heights: &[f64]) -> bool {
        heights.iter().all(|h| self.below(*h)) && self.reaches(heights.iter().sum())
    }
}

/// The graphs of `structures` the observed heights allow (see the module's documentation).
pub fn admitted(
    structures: Vec<Structure>,
    model: &Model,
    points: &ObservedPoints,
) -> Vec<Structure> {
    let Some(bounds) = HeightBounds::of(model, points) else {
        return structures;
    };
    let tallest: Vec<f64> = structures.iter().map(|s| tallest_top(model, s)).collect();
    let both = |t: f64| bounds.admits(t);
    let below = |t: f64| bounds.below(t);
    for keep in [&both as &dyn Fn(f64) -> bool, &below] {
        if tallest.iter().any(|t| keep(*t)) {
            return structures
                .into_iter()
                .zip(&tallest)
                .filter(|(_, t)| keep(**t))
                .map(|(s, _)| s)
                .collect();
        }
    }
    structures
}

/// The height above the table of the highest top of a structure's objects on the table's
/// chains (held and absent objects left out; 0 when none stands).
pub fn tallest_top(model: &Model, structure: &Structure) -> f64 {
    let poses = vec![Pose2::default(); model.objects.len()];
    let mut world = Vec::new();
    model.world_poses(structure, &poses, &mut world);
    world
        .iter()
        .zip(&model.geometries)
        .filter_map(|(pose, geometry)| pose.map(|p| p.translation.vector.z + geometry.size.z))
        .fold(0.0, f64::max)
}
