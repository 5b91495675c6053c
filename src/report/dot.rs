//! A scene graph as Graphviz DOT: each edge from child to parent, labelled with the relation
//! (`block1 -> table [label="on"]` reads "block1 on table"), parents drawn above children; the
//! graph labelled with the scene's name and, for an estimate, its probability and each object's
//! pose spread.

use crate::scene::{NodeKind, SceneGraph};
use std::fmt::Write;

/// What an estimate adds to the graph's labels.
#[derive(Clone, Debug, Default)]
pub struct DotEstimate {
    /// The MAP graph's probability.
    pub probability: f64,
    /// Each object's position spread (standard deviation), metres.
    pub spreads: Vec<(String, f64)>,
}

/// The scene graph in DOT.
///
/// ```
/// use apf::{report::scene_dot, scene::{Pose2, Relation, SceneGraph}};
/// let mut scene = SceneGraph::new("table", "table-top");
/// let table = scene.table();
/// scene.add_object("block1", "block-6cm", table, Relation::On, Pose2::default())?;
/// let dot = scene_dot(&scene, "example", None);
/// assert!(dot.contains("\"block1\" -> \"table\" [label=\"on\"]"), "{dot}");
/// # Ok::<(), apf::scene::GraphError>(())
/// ```
pub fn scene_dot(scene: &SceneGraph, name: &str, estimate: Option<&DotEstimate>) -> String {
    let mut dot = String::new();
    let title = match estimate {
        Some(estimate) => format!("{name}: MAP graph, p = {:.3}", estimate.probability),
        None => name.to_string(),
    };
    let _ = writeln!(dot, "digraph \"{}\" {{", quote(name));
    let _ = writeln!(
        dot,
        "    label = \"{}\";\n    labelloc = t;\n    rankdir = BT;",
        quote(&title)
    );
    let mut nodes: Vec<_> = scene.nodes().collect();
    nodes.sort_by_key(|id| scene.name(*id).to_string());
    for id in &nodes {
        let node = scene.node(*id);
        let (lines, shape) = match &node.kind {
            NodeKind::Table { geometry } => (vec![node.name.clone(), geometry.clone()], "box"),
            NodeKind::Robot { .. } => (vec![node.name.clone(), "robot".into()], "diamond"),
            NodeKind::Object { geometry, pose } => {
                let mut lines = vec![
                    node.name.clone(),
                    geometry.clone(),
                    format!(
                        "x {:.1} mm, y {:.1} mm, yaw {:.1}°",
                        pose.x * 1000.0,
                        pose.y * 1000.0,
                        pose.yaw.to_degrees()
                    ),
                ];
                let spread = estimate.and_then(|e| e.spreads.iter().find(|(n, _)| *n == node.name));
                if let Some((_, spread)) = spread {
                    lines.push(format!("± {:.1} mm", spread * 1000.0));
                }
                (lines, "ellipse")
            }
        };
        let label: Vec<String> = lines.iter().map(|line| quote(line)).collect();
        let _ = writeln!(
            dot,
            "    \"{}\" [label = \"{}\", shape = {shape}];",
            quote(&node.name),
            label.join("\\n")
        );
    }
    for id in &nodes {
        if let Some((parent, relation)) = scene.parent(*id) {
            let _ = writeln!(
                dot,
                "    \"{}\" -> \"{}\" [label=\"{relation}\"];",
                quote(scene.name(*id)),
                quote(scene.name(parent))
            );
        }
    }
    dot.push_str("}\n");
    dot
}

/// Text safe inside a DOT double-quoted string.
fn quote(text: &str) -> String {
    text.replace('\\', "\\\\").replace('"', "\\\"")
}
