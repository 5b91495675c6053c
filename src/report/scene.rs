//! The scene as JSON: every object with its relation, pose, world pose and `clear`, and the
//! scene's validity.

use crate::geometry::GeometryDb;
use crate::scene::{Pose2, Relation, Scene, SceneGraph, Violation};
use nalgebra::Isometry3;
use serde::Serialize;

/// A pose in the world (table) frame: the centre of the object's base, metres and radians.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct WorldPose {
    /// Position.
    pub x: f64,
    /// Position.
    pub y: f64,
    /// Height of the base above the table top.
    pub z: f64,
    /// Rotation about the vertical.
    pub yaw: f64,
}

impl WorldPose {
    /// The position and yaw of an isometry whose rotation is about the vertical.
    pub fn from_isometry(pose: &Isometry3<f64>) -> WorldPose {
        let t = pose.translation.vector;
        WorldPose {
            x: t.x,
            y: t.y,
            z: t.z,
            yaw: pose.rotation.euler_angles().2,
        }
    }
}

/// One object.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ObjectReport {
    /// Its name.
    pub name: String,
    /// Its geometry.
    pub geometry: String,
    /// How it relates to its parent.
    pub relation: Relation,
    /// Its parent.
    pub parent: String,
    /// Its pose in the parent's support frame.
    pub pose: Pose2,
    /// Its pose in the world frame (`None` when a geometry on its chain is unknown).
    pub world: Option<WorldPose>,
    /// `(clear name)`.
    pub clear: bool,
}

/// A scene for JSON.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SceneReport {
    /// The problem's name.
    pub name: String,
    /// The table and its geometry.
    pub table: (String, String),
    /// Each robot and what it holds.
    pub robots: Vec<(String, Option<String>)>,
    /// The objects, parents before children.
    pub objects: Vec<ObjectReport>,
    /// Whether the scene has no violation.
    pub valid: bool,
    /// Every violation.
    pub violations: Vec<Violation>,
}

impl SceneReport {
    /// The report of a scene and its violations.
    pub fn new(scene: &Scene, database: &GeometryDb, violations: Vec<Violation>) -> SceneReport {
        let graph: &SceneGraph = &scene.graph;
        let table = graph.table();
        let objects = graph
            .topological()
            .into_iter()
            .filter_map(|id| {
                let (parent, relation) = graph.parent(id)?;
                Some(ObjectReport {
                    name: graph.name(id).to_string(),
                    geometry: graph.geometry_name(id)?.to_string(),
                    relation,
                    parent: graph.name(parent).to_string(),
                    pose: graph.pose(id)?,
                    world: graph
                        .world_pose(id, database)
                        .map(|pose| WorldPose::from_isometry(&pose)),
                    clear: graph.is_clear(id),
                })
            })
            .collect();
        SceneReport {
            name: scene.name.clone(),
            table: (
                graph.name(table).to_string(),
                graph.geometry_name(table).unwrap_or_default().to_string(),
            ),
            robots: graph
                .robots()
                .map(|robot| {
                    let held = graph
                        .children(robot)
                        .first()
                        .map(|(id, _)| graph.name(*id).to_string());
                    (graph.name(robot).to_string(), held)
                })
                .collect(),
            objects,
            valid: violations.is_empty(),
            violations,
        }
    }
}
