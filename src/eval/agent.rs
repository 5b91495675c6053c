//! One closed-loop run in the simulated world, judged against the ground truth: the harness the
//! tests, `apf run` and `cargo run --release --example evaluate_agent` share.

use crate::agent::goal::{failing_facts, fewest_actions, holds_up_to_identical};
use crate::agent::identical::{classes, variants};
use crate::agent::placement::{fits, fits_domain, with_pairs, FITS, ROOM_ON};
use crate::agent::{
    run, AgentConfig, AgentError, Observer, Proprioception, RobotAction, RunOutcome, Task, World,
};
use crate::filter::{known_objects, KnownObject};
use crate::geometry::GeometryDb;
use crate::pddl::ast::{Domain, Formula};
use crate::scene::SceneGraph;
use crate::scene::{write_problem, PoseFluents, Scene};
use crate::sensor::{Camera, DepthImage};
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
    /// Grasps the world made fail (the failure rate), each a wasted action not the agent's.
    pub failed_grasps: usize,
    /// The actions, the failed grasps aside, that did not bring the ground truth one action
    /// closer to the goal (the fewest actions from before it less one), `None` where the
    /// fewest from some state could not be counted. 0 for a run that took the fewest actions
    /// possible from wherever the failures left the world.
    pub wasted_actions: Option<usize>,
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

    /// Whether it succeeded with the fewest actions from wherever failed grasps left the world:
    /// no action wasted but those.
    pub fn minimal_up_to_failures(&self) -> bool {
        self.succeeded() && self.wasted_actions == Some(0)
    }
}

/// The world as the agent meets it, the ground truth before and after each action recorded.
struct Recorder<'w> {
    world: &'w mut SimWorld,
    actions: Vec<Transition>,
}

/// One action in the ground truth.
struct Transition {
    before: SceneGraph,
    after: SceneGraph,
    /// Whether the world made the grasp fail (the failure rate).
    failed_grasp: bool,
}

impl World for Recorder<'_> {
    fn camera(&self) -> Camera {
        self.world.camera()
    }

    fn observe(&mut self) -> DepthImage {
        self.world.observe()
    }

    fn execute(&mut self, action: &RobotAction) -> Proprioception {
        let before = self.world.truth().clone();
        let failed = self.world.failed_grasps();
        let feeling = self.world.execute(action);
        self.actions.push(Transition {
            before,
            after: self.world.truth().clone(),
            failed_grasp: self.world.failed_grasps() > failed,
        });
        feeling
    }

    fn events(&mut self) -> Vec<String> {
        self.world.events()
    }
}

/// The fewest actions that reach `goal` from `graph` (up to identical objects), counted as
/// the agent plans: place-in only where the outline fits the empty floor; every top counts as
/// roomy (the fewest actions ignore what stands beside a support).
fn fewest_from(
    graph: &SceneGraph,
    goal: &Formula,
    domain: &Domain,
    database: &GeometryDb,
) -> Option<usize> {
    let scene = Scene {
        name: "fewest".into(),
        graph: graph.clone(),
        goal: goal.clone(),
    };
    let problem = write_problem(&scene, database, PoseFluents::Omit);
    let goals = variants(goal, &classes(&known_objects(graph)));
    let (fits, room) = outline_fits(graph, database);
    let offered = with_pairs(&with_pairs(&problem, FITS, &fits), ROOM_ON, &room);
    fewest_actions(&fits_domain(domain), &offered, &goals)
}

/// The actions, failed grasps aside, after which the fewest actions to the goal were not one
/// less than before (`None` where a count failed).
fn wasted_actions(
    actions: &[Transition],
    goal: &Formula,
    domain: &Domain,
    database: &GeometryDb,
) -> Option<usize> {
    let mut wasted = 0;
    for action in actions.iter().filter(|a| !a.failed_grasp) {
        let before = fewest_from(&action.before, goal, domain, database)?;
        let after = fewest_from(&action.after, goal, domain, database)?;
        wasted += (after + 1 != before) as usize;
    }
    Some(wasted)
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
    let start_problem = write_problem(scene, database, PoseFluents::Omit);
    let fewest = fewest_from(&scene.graph, &scene.goal, domain, database);
    let mut world = SimWorld::new(scene.graph.clone(), database.clone(), camera, sim)?;
    let mut recorder = Recorder {
        world: &mut world,
        actions: Vec::new(),
    };
    let start = Instant::now();
    let outcome = run(&mut recorder, &task, database, agent, observer)?;
    let seconds = start.elapsed().as_secs_f64();
    let actions = recorder.actions;
    let wasted = wasted_actions(&actions, &scene.goal, domain, database);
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
        failed_grasps: actions.iter().filter(|a| a.failed_grasp).count(),
        wasted_actions: wasted,
        truth_start: init_text(&start_problem),
        truth_end: init_text(&end_problem),
        events: world.events.clone(),
        outcome,
        seconds,
    })
}

/// (object, container or support) name pairs.
type Pairs = Vec<(String, String)>;

/// The (object, container) pairs of a scene where the object's outline fits the container's
/// empty floor, and the (object, support) pairs of every object and non-container.
fn outline_fits(graph: &SceneGraph, database: &GeometryDb) -> (Pairs, Pairs) {
    let shape = |id| graph.geometry_name(id).and_then(|g| database.get(g));
    let (mut fitting, mut room) = (Vec::new(), Vec::new());
    for c in graph.objects() {
        for x in graph.objects().filter(|x| *x != c) {
            if let (Some(object), Some(container)) = (shape(x), shape(c)) {
                let pair = (graph.name(x).to_string(), graph.name(c).to_string());
                if !container.is_container() {
                    room.push(pair);
                } else if fits(object, container) {
                    fitting.push(pair);
                }
            }
        }
    }
    (fitting, room)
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

/// The agent's evaluation tasks, beyond `problems/`: start scenes of 3–6 objects (blocks, the
/// toothpaste box, a can, a bowl; stacks, touching pairs, objects already in the bowl) with
/// the goals people ask for — a tower in a given order, unstack all, put X in the bowl (beside
/// what is there), take X out, swap a stack, the box between two blocks, a goal that already
/// holds (some only up to identical blocks). Each line: `name | objects | goal facts`; an object
/// is `NAME:KIND@PARENT,X,Y` (KIND `B` 6 cm block, `C` toothpaste box, `N` can, `W` bowl; X, Y
/// in the parent's support frame, metres).
pub const TASKS: &str = "\
tower-3 | b1:B@table,-0.2,0 b2:B@table,0,0 b3:B@table,0.2,0 | (on b1 b2) (on b2 b3)
tower-3-can | b1:B@table,-0.2,0.05 b2:B@table,0,0.1 b3:B@table,0.2,0 can:N@table,0.05,-0.08 | (on b1 b2) (on b2 b3)
tower-colgate-top | b1:B@table,-0.15,0 b2:B@table,0.05,0 colgate:C@table,0.05,0.12 | (on b2 b1) (on colgate b2)
tower-4 | b1:B@table,-0.21,0 b2:B@table,-0.07,0.08 b3:B@table,0.07,0 b4:B@table,0.21,0.08 | (on b1 b2) (on b2 b3) (on b3 b4)
unstack-3 | b3:B@table,0,0 b2:B@b3,0,0 b1:B@b2,0,0 | (on b1 table) (on b2 table) (on b3 table)
unstack-colgate-tower | b2:B@table,-0.05,0 colgate:C@b2,0,0 b1:B@colgate,0,0 can:N@table,0.2,0.1 | (on b1 table) (on b2 table) (on colgate table)
unstack-two-stacks | b2:B@table,-0.12,0 b1:B@b2,0,0 b4:B@table,0.12,0.02 b3:B@b4,0,0 | (on b1 table) (on b2 table) (on b3 table) (on b4 table)
unstack-touching | b1:B@table,-0.03,0 b2:B@table,0.03,0 b3:B@b2,0,0 colgate:C@table,0,0.13 | (on b1 table) (on b2 table) (on b3 table)
block-in-bowl | b1:B@table,-0.15,0 can:N@table,0,0.12 bowl:W@table,0.12,0.02 | (in b1 bowl)
can-in-bowl | can:N@table,-0.12,0 b1:B@table,0,0.12 bowl:W@table,0.12,0 | (in can bowl)
stacked-block-in-bowl | b2:B@table,-0.12,0 b1:B@b2,0,0 bowl:W@table,0.12,0.02 | (in b2 bowl)
second-block-in-bowl | bowl:W@table,0.1,0.02 b1:B@bowl,-0.035,-0.035 b2:B@table,-0.15,0 | (in b1 bowl) (in b2 bowl)
can-beside-block-in-bowl | bowl:W@table,0.1,0.02 b1:B@bowl,0.035,0.035 can:N@table,-0.15,0.05 colgate:C@table,-0.05,-0.1 | (in can bowl) (in b1 bowl)
two-blocks-into-bowl | b1:B@table,-0.2,0 b2:B@table,-0.05,0.1 can:N@table,-0.05,-0.08 bowl:W@table,0.14,0.02 | (in b1 bowl) (in b2 bowl)
take-block-out | bowl:W@table,0.1,0.02 b1:B@bowl,-0.035,0.035 b2:B@table,-0.15,0 | (on b1 table) (on b2 table)
take-can-out | bowl:W@table,-0.1,0.02 can:N@bowl,0.03,-0.03 b1:B@table,0.12,0 | (on can table)
take-out-and-stack | bowl:W@table,0.1,0.02 b1:B@bowl,0.035,-0.035 b2:B@table,-0.15,0 colgate:C@table,-0.1,0.13 | (on b1 b2) (on b2 table)
take-out-onto-colgate | bowl:W@table,0.12,0.02 b1:B@bowl,-0.03,0.03 colgate:C@table,-0.1,0 | (on b1 colgate)
swap-colgate-block | b1:B@table,0,0 colgate:C@b1,0,0 can:N@table,0.2,0.1 | (on b1 colgate)
swap-block-can | can:N@table,-0.1,0 b1:B@can,0,0 b2:B@table,0.15,0.05 | (on can b1)
swap-identical-stack | b2:B@table,-0.1,0 b1:B@b2,0,0 colgate:C@table,0.1,0.1 | (on b2 b1)
swap-colgate-stack-with-bowl | b1:B@table,-0.12,0 colgate:C@b1,0,0 bowl:W@table,0.14,0.04 b2:B@table,0.1,-0.1 | (on b1 colgate) (in b2 bowl)
colgate-between-separated | b1:B@table,-0.15,0 b2:B@table,0.15,0.05 colgate:C@table,0,0.13 | (on colgate b1) (on b2 colgate)
colgate-between-stacked | b1:B@table,-0.1,0 b2:B@b1,0,0 colgate:C@table,0.08,0.12 | (on colgate b1) (on b2 colgate)
colgate-between-touching | b1:B@table,-0.03,0 b2:B@table,0.03,0 colgate:C@table,0,0.12 can:N@table,0.2,-0.05 | (on colgate b1) (on b2 colgate)
colgate-between-with-bowl | b1:B@table,-0.2,0 b2:B@table,0,-0.05 colgate:C@table,-0.08,0.13 bowl:W@table,0.16,0.04 can:N@table,0.02,0.06 | (on colgate b1) (on b2 colgate)
holds-tower | b2:B@table,-0.1,0 b1:B@b2,0,0 can:N@table,0.12,0.05 | (on b1 b2)
holds-in-bowl | bowl:W@table,0.1,0.02 b1:B@bowl,-0.035,0.035 b2:B@table,-0.12,0 | (in b1 bowl)
holds-up-to-identical | colgate:C@table,0,0 b1:B@colgate,0,0 b2:B@table,0.18,0.08 | (on b2 colgate)
holds-block-in-bowl-identical | bowl:W@table,0.12,0.02 b1:B@bowl,0.03,0.03 b2:B@table,-0.15,0 b3:B@table,-0.02,0.1 can:N@table,-0.05,-0.08 | (in b2 bowl)
block-on-can | b1:B@table,-0.15,0 can:N@table,0.02,0.05 bowl:W@table,0.16,0 | (on b1 can)
colgate-on-can | colgate:C@table,-0.05,-0.1 can:N@table,0.15,0.06 b1:B@table,-0.15,0.08 | (on colgate can)
six-objects-tower | b1:B@table,-0.22,0 b2:B@table,-0.1,0.1 b3:B@table,0.0,-0.02 can:N@table,0.22,-0.05 colgate:C@table,-0.1,-0.12 bowl:W@table,0.15,0.1 | (on b1 b2) (on b2 b3)
six-objects-bowl | bowl:W@table,0.15,0.06 b1:B@bowl,-0.035,-0.035 b2:B@table,-0.2,0 b3:B@table,-0.05,0.1 can:N@table,-0.06,-0.06 colgate:C@table,0.1,-0.12 | (in can bowl) (on b2 b3)
";

/// The toothpaste box into the bowl: no placement can reach it (19 cm against a 14.4 cm floor).
pub const MISFIT_TASK: &str =
    "colgate-in-bowl | colgate:C@table,-0.1,0 bowl:W@table,0.12,0.02 b1:B@table,0.1,-0.1 | (in colgate bowl)";

/// A second block for a bowl whose middle the first one blocks: no free spot is left beside it,
/// and the agent does not repack (take the first out to put both at the edges).
pub const CROWDED_TASK: &str =
    "crowded-bowl | bowl:W@table,0.12,0.02 b1:B@bowl,0,0 b2:B@table,-0.12,0 | (in b1 bowl) (in b2 bowl)";

/// Why a task line is not a scene.
#[derive(Debug, thiserror::Error)]
pub enum TaskError {
    /// The line is not `name | objects | goal`, or an object not `NAME:KIND@PARENT,X,Y`.
    #[error("task line `{0}`: expected `name | NAME:KIND@PARENT,X,Y ... | goal facts`")]
    Syntax(String),
    /// The PDDL it makes does not parse or is no scene.
    #[error("task `{0}`: {1}")]
    Scene(String, String),
}

/// The scene of one task line.
pub fn task_scene(line: &str, database: &GeometryDb) -> Result<Scene, TaskError> {
    let syntax = || TaskError::Syntax(line.to_string());
    let parts: Vec<&str> = line.split('|').map(str::trim).collect();
    let [name, objects, goal] = parts.as_slice() else {
        return Err(syntax());
    };
    let (mut declared, mut facts, mut poses) = (Vec::new(), Vec::new(), Vec::new());
    let mut containers = Vec::new();
    let mut parents = Vec::new();
    for spec in objects.split_whitespace() {
        let (object, rest) = spec.split_once(':').ok_or_else(syntax)?;
        let (kind, place) = rest.split_once('@').ok_or_else(syntax)?;
        let mut place = place.split(',');
        let (Some(parent), Some(x), Some(y), None) =
            (place.next(), place.next(), place.next(), place.next())
        else {
            return Err(syntax());
        };
        let (geometry, ty) = match kind {
            "B" => ("block-6cm", "solid"),
            "C" => ("colgate-box", "solid"),
            "N" => ("can-330ml", "solid"),
            "W" => ("bowl-16cm", "container"),
            _ => return Err(syntax()),
        };
        if ty == "container" {
            containers.push(object.to_string());
        }
        let relation = if containers.iter().any(|c| c == parent) {
            "in"
        } else {
            "on"
        };
        declared.push(format!("{object} - {ty}"));
        facts.push(format!(
            "(geometry {object} {geometry}) ({relation} {object} {parent})"
        ));
        poses.push(format!(
            "(= (x {object}) {x}) (= (y {object}) {y}) (= (yaw {object}) 0)"
        ));
        parents.push(parent.to_string());
    }
    for declaration in &declared {
        let object = declaration.split(' ').next().unwrap_or_default();
        if !parents.iter().any(|p| p == object) {
            facts.push(format!("(clear {object})"));
        }
    }
    let text = format!(
        "(define (problem {name}) (:domain tabletop)
  (:objects table - table pr2 - robot table-top block-6cm colgate-box can-330ml bowl-16cm - shape {})
  (:init (geometry table table-top) (handempty pr2) {} {})
  (:goal (and {goal})))",
        declared.join(" "),
        facts.join(" "),
        poses.join(" ")
    );
    let scene_error = |e: String| TaskError::Scene(name.to_string(), e);
    let problem = crate::pddl::parse_problem(&text).map_err(|e| scene_error(e.to_string()))?;
    crate::scene::read_scene(&problem, database).map_err(|e| scene_error(e.to_string()))
}

/// The scenes of [`TASKS`].
pub fn tasks(database: &GeometryDb) -> Result<Vec<Scene>, TaskError> {
    TASKS
        .lines()
        .filter(|l| !l.trim().is_empty())
        .map(|l| task_scene(l, database))
        .collect()
}
