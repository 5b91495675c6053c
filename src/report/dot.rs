//! A scene graph as Graphviz DOT (petgraph's writer): nodes labelled with name and geometry,
//! edges with their relation.

use crate::scene::{NodeKind, SceneGraph};
use petgraph::dot::{Config, Dot};

/// The scene graph in DOT, parents above children.
///
/// ```
/// use apf::{report::scene_dot, scene::{Pose2, Relation, SceneGraph}};
/// let mut scene = SceneGraph::new("table", "table-top");
/// let table = scene.table();
/// scene.add_object("block1", "block-6cm", table, Relation::On, Pose2::default())?;
/// let dot = scene_dot(&scene);
/// assert!(dot.contains("block1") && dot.contains("label = \"on\""));
/// # Ok::<(), apf::scene::GraphError>(())
/// ```
pub fn scene_dot(scene: &SceneGraph) -> String {
    let graph = scene.petgraph();
    let dot = Dot::with_attr_getters(
        graph,
        &[Config::NodeNoLabel, Config::EdgeNoLabel],
        &|_, edge| format!("label = \"{}\"", edge.weight()),
        &|_, (_, node)| {
            let (detail, shape) = match &node.kind {
                NodeKind::Table { geometry } => (geometry.clone(), "box"),
                NodeKind::Robot { .. } => ("robot".to_string(), "diamond"),
                NodeKind::Object { geometry, pose } => (
                    format!(
                        "{geometry}\\nx {:.1} mm, y {:.1} mm, yaw {:.1}°",
                        pose.x * 1000.0,
                        pose.y * 1000.0,
                        pose.yaw.to_degrees()
                    ),
                    "ellipse",
                ),
            };
            format!("label = \"{}\\n{detail}\", shape = {shape}", node.name)
        },
    );
    format!("{dot:?}")
}
