//! One closed-loop run in the simulated world, judged against the ground truth: the harness the
//! tests, `apf run` and `cargo run --release --example evaluate_agent` share.

use crate::agent::goal::{failing_facts, fewest_actions, holds_up_to_identical};
use crate::agent::identical::{classes, variants};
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
    /// The goal's facts that fail in the final ground truth (up to identical objects).
    pub failing_in_truth: Vec<String>,
    /// The fewest actions that reach the goal from the initial ground truth (up to identical
    /// objects).
    pub fewest_actions: Option<usize>,
    /// The ground truth at the start, as tabletop axioms.
    pub truth_start: String,
    /// The ground truth at the end, as tabletop axioms.
    pub truth_end: String,
    /// What happened in the world, action by action.
    pub events: Vec<String>,
    /// Wall-clock seconds of the whole run.
    pub seconds: f64,
}

impl TrialResult {
    /// Whether the run succeeded: the agent stopped at the goal and the goal holds in the
    /// ground truth.
    pub fn succeeded(&self) -> bool {
        self.outcome.goal_reached && self.goal_in_truth
    }

    /// Whether it succeeded with the fewest actions.
    pub fn minimal(&self) -> bool {
        self.succeeded() && Some(self.outcome.actions) == self.fewest_actions
    }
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
    let goals = variants(&scene.goal, &classes(&known_objects(&scene.graph)));
    let start_problem = write_problem(scene, database, PoseFluents::Omit);
    let fewest = fewest_actions(domain, &start_problem, &goals);
    let mut world = SimWorld::new(scene.graph.clone(), database.clone(), camera, sim)?;
    let start = Instant::now();
    let outcome = run(&mut world, &task, database, agent, observer)?;
    let seconds = start.elapsed().as_secs_f64();
    let truth = Scene {
        name: scene.name.clone(),
        graph: world.truth().clone(),
        goal: scene.goal.clone(),
    };
    let end_problem = write_problem(&truth, database, PoseFluents::Omit);
    // Objects that appeared meanwhile count among the identical ones too.
    let end_goals = variants(&scene.goal, &classes(&known_objects(&truth.graph)));
    Ok(TrialResult {
        goal_in_truth: holds_up_to_identical(domain, &end_problem, &end_goals),
        failing_in_truth: failing_facts(domain, &end_problem, &end_goals),
        fewest_actions: fewest,
        truth_start: init_text(&start_problem),
        truth_end: init_text(&end_problem),
        events: world.events.clone(),
        outcome,
        seconds,
    })
}

/// A problem's initial state, one fact a line, geometry facts left out.
fn init_text(problem: &crate::pddl::ast::Problem) -> String {
    problem
        .init
        .iter()
        .map(|e| e.to_string())
        .filter(|e| !e.starts_with("(geometry "))
        .collect::<Vec<_>>()
        .join(" ")
}
