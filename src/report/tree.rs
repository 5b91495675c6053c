//! A scene graph as an indented tree for people: each object with its relation, geometry, pose
//! in its parent's frame and world pose.

use crate::geometry::GeometryDb;
use crate::scene::{NodeId, NodeKind, Scene};
use std::fmt::Write;

/// The tree, one line a node, poses in millimetres and degrees.
///
/// ```
/// let scene = apf::scene::Scene {
///     name: "empty".into(),
///     graph: apf::scene::SceneGraph::new("table", "table-top"),
///     goal: apf::pddl::ast::Formula::and(vec![]),
/// };
/// let text = apf::report::scene_tree(&scene, &apf::geometry::GeometryDb::bundled());
/// assert!(text.contains("table [table-top]"));
/// ```
pub fn scene_tree(scene: &Scene, database: &GeometryDb) -> String {
    let graph = &scene.graph;
    let robots = graph.robots().count();
    let mut out = String::new();
    let _ = writeln!(
        out,
        "scene {}: {} objects, {} robot{} (poses in mm and degrees; world = centre of the base)",
        scene.name,
        graph.object_count(),
        robots,
        if robots == 1 { "" } else { "s" }
    );
    let table = graph.table();
    let _ = writeln!(
        out,
        "{} [{}]",
        graph.name(table),
        graph.geometry_name(table).unwrap_or_default()
    );
    children(scene, database, table, "", &mut out);
    for robot in graph.robots() {
        let held = graph.children(robot);
        let _ = writeln!(
            out,
            "{} [robot{}]",
            graph.name(robot),
            if held.is_empty() { ", hand empty" } else { "" }
        );
        children(scene, database, robot, "", &mut out);
    }
    out
}

fn children(scene: &Scene, database: &GeometryDb, id: NodeId, indent: &str, out: &mut String) {
    let graph = &scene.graph;
    let children = graph.children(id);
    for (index, (child, relation)) in children.iter().enumerate() {
        let last = index + 1 == children.len();
        let NodeKind::Object { geometry, pose } = &graph.node(*child).kind else {
            continue;
        };
        let world = graph
            .world_pose(*child, database)
            .map(|pose| {
                let t = pose.translation.vector * 1000.0;
                let yaw = pose.rotation.euler_angles().2.to_degrees();
                format!("world ({:7.1} {:7.1} {:7.1}) {yaw:6.1}°", t.x, t.y, t.z)
            })
            .unwrap_or_else(|| "world unknown".into());
        let _ = writeln!(
            out,
            "{indent}{} {relation} {} [{geometry}]  pose ({:7.1} {:7.1}) {:6.1}°  {world}",
            if last { "└─" } else { "├─" },
            graph.name(*child),
            pose.x * 1000.0,
            pose.y * 1000.0,
            pose.yaw.to_degrees(),
        );
        let deeper = format!("{indent}{}", if last { "   " } else { "│  " });
        self::children(scene, database, *child, &deeper, out);
    }
}
