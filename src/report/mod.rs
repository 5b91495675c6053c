//! Outputs for people and scripts: the scene as JSON and as a Graphviz DOT graph.

mod dot;
mod scene;

pub use dot::scene_dot;
pub use scene::{ObjectReport, SceneReport, WorldPose};
