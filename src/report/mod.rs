//! Outputs for people and scripts: the scene as JSON, as a Graphviz DOT graph and as a tree of
//! text; pictures of depth images, the residual and the run's timeline; the filter's
//! convergence plot; a report page as one self-contained HTML file.

mod dot;
mod figure;
mod html;
mod plot;
mod reliability;
mod scene;
mod tree;

pub use dot::{scene_dot, DotEstimate};
pub use figure::{
    height_colour, height_figure, height_raster, object_outlines, residual_colour, residual_figure,
    timeline_figure, DrawError, Outline, TimelineStep, HEIGHT_RANGE, NO_READING, RESIDUAL_RANGE,
    TABLE_COLOUR,
};
pub use html::{Block, Page, Picture};
pub use plot::{convergence_plot, write as write_picture, PlotError, Thresholds};
pub use reliability::reliability_diagram;
pub use scene::{ObjectReport, SceneReport, WorldPose};
pub use tree::scene_tree;

/// A graph class as people read it: without the empty ` | absent: ` list the class key ends in
/// when every object is present.
///
/// ```
/// assert_eq!(apf::report::graph_label("table: block-6cm[] | absent: "), "table: block-6cm[]");
/// assert_eq!(apf::report::graph_label("table: [] | absent: can"), "table: [] | absent: can");
/// ```
pub fn graph_label(class: &str) -> &str {
    class.strip_suffix(" | absent: ").unwrap_or(class)
}
