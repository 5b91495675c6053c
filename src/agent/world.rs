//! `World`: all the agent knows of the world — it looks (`observe`) and acts (`execute`).
//!
//! A real robot stands in by implementing this trait: `observe` returns the head camera's
//! latest depth image (a ROS `16UC1` image converted with [`DepthImage::from_metres`]),
//! `camera` its calibration, `execute` runs the pick or place through the arm's controller —
//! grasping at the given point, placing at the given spot — and reports from the gripper's
//! sensors whether the hand now holds something. A recorded log stands in the same way, replaying
//! its images and recorded outcomes. The simulator ([`crate::sim::SimWorld`]) is one such world.

use crate::sensor::{Camera, DepthImage};
use nalgebra::Point3;
use serde::Serialize;

/// Where a held object is to go. Objects are named by where the agent believes they are (a
/// robot grasps at a place, not at a name), with their geometry.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub enum PlaceTarget {
    /// On the table, the object's base centred at `(x, y)` (table frame, metres).
    Table {
        /// x.
        x: f64,
        /// y.
        y: f64,
    },
    /// On the top of the object of geometry `geometry` whose top centre is at `at`.
    On {
        /// The estimated top centre of the object to place on.
        at: Point3<f64>,
        /// Its geometry.
        geometry: String,
    },
    /// Inside the container of geometry `geometry` whose base centre is at `at`, the object's
    /// base centre at `spot` on its floor (a free spot the agent chose).
    In {
        /// The estimated base centre of the container.
        at: Point3<f64>,
        /// Its geometry.
        geometry: String,
        /// Where the object's base centre goes (table frame, metres).
        spot: Point3<f64>,
    },
}

/// A robot action, as a controller takes it.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub enum RobotAction {
    /// Grasp the object of geometry `geometry` whose base centre is estimated at `at`.
    Pick {
        /// Where the object is believed to be (base centre, table frame).
        at: Point3<f64>,
        /// Its geometry.
        geometry: String,
    },
    /// Put down what the hand holds.
    Place {
        /// Where.
        target: PlaceTarget,
    },
}

/// What the robot feels after acting.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub struct Proprioception {
    /// Whether the hand holds an object.
    pub holding: bool,
}

/// The world as the agent meets it.
pub trait World {
    /// The camera the observations come from.
    fn camera(&self) -> Camera;
    /// The current depth image (the camera's full resolution).
    fn observe(&mut self) -> DepthImage;
    /// Executes an action; returns what proprioception reports afterwards.
    fn execute(&mut self, action: &RobotAction) -> Proprioception;
    /// What the world reports happened since the last call, for the record (a simulator's log,
    /// a controller's messages); the agent never decides by it. None by default.
    fn events(&mut self) -> Vec<String> {
        Vec::new()
    }
}
