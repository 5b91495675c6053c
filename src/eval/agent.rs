//! One closed-loop run in the simulated world, judged against the ground truth: the harness the
//! tests, `apf run` and `cargo run --release --example evaluate_agent` share.

use crate::agent::goal::{fewest_actions, goal_holds_up_to_identical};
use crate::agent::{run, AgentConfig, AgentError, Observer, RunOutcome, Task};
use crate::filter::{known_objects, KnownObject};
use crate::geometry::GeometryDb;
use crate::pddl::ast::Domain;
use crate::scene::{write_problem, PoseFluents, Scene};
use crate::sensor::Camera;
use crate::sim::{SimConfig, SimWorld};
use serde::Serialize;
use std::time::Instant;

/// A run and its verdict.
#[derive(Clone, Debug, Serialize)]
pub struct TrialResult {
    /// The run.
    pub outcome: RunOutcome,
    /// Whether the goal holds in the final ground truth (objects of identical geometry
    /// interchangeable).
    pub goal_in_truth: bool,
    /// The fewest actions that reach the goal from the initial ground truth.
    pub fewest_actions: Option<usize>,
    /// What happened in the world, action by action.
    pub events: Vec<String>,
    /// Wall-clock seconds of the whole run.
    pub seconds: f64,
}

/// Runs the agent on a scene (its graph the ground truth, its goal the user's) in a simulated
/// world. The agent knows the scene's objects, and the surprises' objects as optional ones.
pub fn trial(
    scene: &Scene,
    domain: &Domain,
    database: &GeometryDb,
    camera: Camera,
    sim: SimConfig,
    agent: &AgentConfig,
    observer: &mut Observer<'_>,
) -> Result<TrialResult, AgentError> {
    let mut objects = known_objects(&scene.graph);
    for surprise in &sim.surprises {
        objects.push(KnownObject {
            name: surprise.name.clone(),
            geometry: surprise.geometry.clone(),
            optional: true,
            held_by: None,
        });
    }
    let task = Task {
        domain: domain.clone(),
        goal: scene.goal.clone(),
        objects,
        robots: scene
            .graph
            .robots()
            .map(|r| scene.graph.name(r).to_string())
            .collect(),
        table: scene
            .graph
            .geometry_name(scene.graph.table())
            .unwrap_or("table-top")
            .to_string(),
    };
    let fewest = fewest_actions(domain, &write_problem(scene, database, PoseFluents::Omit));
    let mut world = SimWorld::new(scene.graph.clone(), database.clone(), camera, sim)?;
    let start = Instant::now();
    let outcome = run(&mut world, &task, database, agent, observer)?;
    let seconds = start.elapsed().as_secs_f64();
    let truth = Scene {
        name: scene.name.clone(),
        graph: world.truth().clone(),
        goal: scene.goal.clone(),
    };
    Ok(TrialResult {
        goal_in_truth: goal_holds_up_to_identical(domain, &truth, database),
        fewest_actions: fewest,
        events: world.events.clone(),
        outcome,
        seconds,
    })
}
