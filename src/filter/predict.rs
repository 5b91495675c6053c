//! Prediction: what a robot action does to each hypothesis. Picking X puts X in the hand
//! (`(has r X)`); placing X on Y puts it on Y near Y's centre, with the placement's spread.

use super::hypotheses::{Parent, Structure};
use super::model::Model;
use super::Particle;
use crate::scene::Pose2;
use rand::Rng;
use rand_distr::{Distribution, Normal};

/// Where a placed object goes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Destination {
    /// On the table at a point (metres, table frame).
    Table {
        /// x.
        x: f64,
        /// y.
        y: f64,
    },
    /// On object `i`.
    On(usize),
    /// In container `i`.
    In(usize),
}

/// A robot action as the filter sees it, by object and robot index.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Action {
    /// Robot `robot` picks object `object`.
    Pick {
        /// The robot.
        robot: usize,
        /// The object.
        object: usize,
    },
    /// Robot `robot` places the object it holds.
    Place {
        /// The robot.
        robot: usize,
        /// The object.
        object: usize,
        /// Where.
        destination: Destination,
    },
}

/// The structure after the action. Whatever rested on a picked object (in hypotheses where
/// something did) is left on the picked object's old parent.
pub fn predict_structure(structure: &Structure, action: &Action) -> Structure {
    let mut next = structure.clone();
    match *action {
        Action::Pick { robot, object } => {
            let old = next.parents[object];
            for child in structure.children(object).collect::<Vec<_>>() {
                next.parents[child] = if old == Parent::Absent {
                    Parent::Table
                } else {
                    old
                };
            }
            next.parents[object] = Parent::Held(robot);
        }
        Action::Place {
            object,
            destination,
            ..
        } => {
            next.parents[object] = match destination {
                Destination::Table { .. } => Parent::Table,
                Destination::On(target) => Parent::On(target),
                Destination::In(target) => Parent::In(target),
            };
        }
    }
    next
}

/// The particle after the action: a picked object's pose in the hand is the identity; a placed
/// one lands at its destination with N(0, spread²) in x and y.
pub fn predict_particle(
    particle: &mut Particle,
    before: &Structure,
    after: &Structure,
    action: &Action,
    model: &Model,
    spread: f64,
    rng: &mut impl Rng,
) {
    match *action {
        Action::Pick { object, .. } => {
            for child in before.children(object) {
                particle.poses[child] = particle.poses[object];
            }
            particle.poses[object] = Pose2::default();
        }
        Action::Place {
            object,
            destination,
            ..
        } => {
            let (x, y) = match destination {
                Destination::Table { x, y } => (x, y),
                _ => (0.0, 0.0),
            };
            let noise = Normal::new(0.0, spread.max(1e-9)).ok();
            let mut pose = Pose2::new(x, y, 0.0);
            if let Some(noise) = noise {
                pose.x += noise.sample(rng);
                pose.y += noise.sample(rng);
            }
            model.clamp(object, after.parents[object], &mut pose);
            particle.poses[object] = pose;
        }
    }
}
