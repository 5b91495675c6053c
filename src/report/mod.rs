//! Outputs for people and scripts: the scene as JSON, as a Graphviz DOT graph and as a tree of
//! text; the filter's convergence plot.

mod dot;
mod plot;
mod reliability;
mod scene;
mod tree;

pub use dot::scene_dot;
pub use plot::{convergence_plot, height_picture, residual_png, PlotError};
pub use reliability::reliability_diagram;
pub use scene::{ObjectReport, SceneReport, WorldPose};
pub use tree::scene_tree;
