//! `ReplayWorld`: a [`World`] fed from recorded frames (a ROS 2 bag's, in order): each look
//! returns the next frame, and actions are logged, not executed — the recording already holds
//! what happened. Proprioception reports what the action asked for (a pick holds, a place
//! frees the hand), as no gripper is there to say otherwise.

use super::world::{Proprioception, RobotAction, World};
use crate::sensor::{Camera, DepthImage};

/// A world replaying recorded depth frames.
///
/// ```
/// use apf::agent::{ReplayWorld, World};
/// use apf::sensor::{Camera, DepthImage};
/// let camera = Camera::kinect_pr2();
/// let (w, h) = (camera.intrinsics.width, camera.intrinsics.height);
/// let frames = vec![DepthImage::invalid(w, h), DepthImage::invalid(w, h)];
/// let mut world = ReplayWorld::new(camera, frames).unwrap();
/// world.observe();
/// world.observe();
/// assert!(world.exhausted());
/// ```
pub struct ReplayWorld {
    camera: Camera,
    frames: Vec<DepthImage>,
    next: usize,
    log: Vec<RobotAction>,
}

impl ReplayWorld {
    /// A replay of `frames` (at least one) seen by `camera`.
    pub fn new(camera: Camera, frames: Vec<DepthImage>) -> Option<ReplayWorld> {
        (!frames.is_empty()).then_some(ReplayWorld {
            camera,
            frames,
            next: 0,
            log: Vec::new(),
        })
    }

    /// The actions the agent asked for, in order.
    pub fn actions(&self) -> &[RobotAction] {
        &self.log
    }

    /// Whether every frame has been observed.
    pub fn exhausted(&self) -> bool {
        self.next >= self.frames.len()
    }

    /// How many frames no look has taken yet.
    pub fn frames_left(&self) -> usize {
        self.frames.len().saturating_sub(self.next)
    }

    /// How many looks asked for a frame past the last (each got the last frame again).
    pub fn looks_past_end(&self) -> usize {
        self.next.saturating_sub(self.frames.len())
    }
}

impl World for ReplayWorld {
    fn camera(&self) -> Camera {
        self.camera
    }

    fn observe(&mut self) -> DepthImage {
        let index = self.next.min(self.frames.len() - 1);
        self.next += 1;
        self.frames[index].clone()
    }

    fn execute(&mut self, action: &RobotAction) -> Proprioception {
        self.log.push(action.clone());
        Proprioception {
            holding: matches!(action, RobotAction::Pick { .. }),
        }
    }
}
