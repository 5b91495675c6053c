//! The closed loop: observe → update the belief until converged → plan from the MAP axioms →
//! execute the first action → observe → replan when the estimate departs from what the plan
//! expected → stop when the goal holds in the estimate.

use super::act::{translate, ActError};
use super::goal::goal_holds;
use super::world::World;
use crate::filter::predict::predict_structure;
use crate::filter::{Belief, FilterConfig, KnownObject, Model, ModelError};
use crate::geometry::GeometryDb;
use crate::pddl::ast::{Domain, Formula};
use crate::pddl::plan::PlanStep;
use crate::pddl::planner::{solve, Options};
use crate::pddl::search::Outcome;
use crate::render::Renderer;
use crate::scene::{write_problem, PoseFluents, Scene};
use crate::sensor::DepthImage;
use serde::Serialize;
use std::time::Instant;

/// What the agent is asked to do and knows beforehand.
#[derive(Clone, Debug)]
pub struct Task {
    /// The tabletop domain.
    pub domain: Domain,
    /// The user's goal.
    pub goal: Formula,
    /// The objects that may be on the table (optional ones may appear later).
    pub objects: Vec<KnownObject>,
    /// The robot hands.
    pub robots: Vec<String>,
    /// The table's geometry.
    pub table: String,
}

/// How the agent works.
#[derive(Clone, Debug)]
pub struct AgentConfig {
    /// The filter's settings.
    pub filter: FilterConfig,
    /// Actions at most before the agent gives up.
    pub max_actions: usize,
    /// The spread the agent expects of its placements (metres), for prediction.
    pub placement_spread: f64,
}

impl AgentConfig {
    /// The default agent with its filter drawing from `seed`.
    pub fn seeded(seed: u64) -> AgentConfig {
        AgentConfig {
            filter: FilterConfig {
                seed,
                ..AgentConfig::default().filter
            },
            ..AgentConfig::default()
        }
    }
}

impl Default for AgentConfig {
    fn default() -> AgentConfig {
        AgentConfig {
            // The agent's loop was tuned with the joint filter's earlier model — a fixed
            // temperature and pixels without a reading ignored — and keeps it until the agent
            // moves to the factored belief (its evaluation, `evaluate_agent`, is the judge).
            filter: FilterConfig {
                temperature: Some(10.0),
                likelihood: crate::filter::LikelihoodModel::Robust {
                    missing: 0.0,
                    outlier: 0.1,
                    range: 4.5,
                    model_sigma: 0.003,
                },
                ..FilterConfig::default()
            },
            max_actions: 30,
            placement_spread: 0.004,
        }
    }
}

/// One turn of the loop: what the agent believed, planned and did.
#[derive(Clone, Debug, Serialize)]
pub struct StepRecord {
    /// 0 for the first observation.
    pub step: usize,
    /// The MAP graph class.
    pub estimate: String,
    /// Its probability.
    pub probability: f64,
    /// The runner-up graph classes with their probabilities and log evidence.
    pub alternatives: Vec<(String, f64, f64)>,
    /// Whether the filter converged.
    pub converged: bool,
    /// Filter iterations this step.
    pub iterations: usize,
    /// The MAP state as tabletop axioms.
    pub axioms: String,
    /// Whether the goal holds in the estimate.
    pub goal_holds: bool,
    /// The plan followed from here (its first step is the action), empty at the goal.
    pub plan: Vec<String>,
    /// Whether the agent planned afresh this step because the estimate departed from the
    /// plan's expectation (the first plan is not a replan).
    pub replanned: bool,
    /// The action executed, if any.
    pub action: Option<String>,
    /// Whether the action did what it should, as proprioception tells.
    pub action_succeeded: Option<bool>,
    /// Seconds spent estimating.
    pub estimation_seconds: f64,
    /// Seconds spent planning.
    pub planning_seconds: f64,
}

/// How a run ended.
#[derive(Clone, Debug, Serialize)]
pub struct RunOutcome {
    /// Whether the goal holds in the final estimate.
    pub goal_reached: bool,
    /// Actions executed.
    pub actions: usize,
    /// Times the agent replanned because the world departed from the plan.
    pub replans: usize,
    /// Every step.
    pub steps: Vec<StepRecord>,
    /// Seconds in estimation, all steps.
    pub estimation_seconds: f64,
    /// Seconds in planning, all steps.
    pub planning_seconds: f64,
    /// Why it stopped, for people.
    pub message: String,
}

/// Why the agent could not start.
#[derive(Debug, thiserror::Error)]
pub enum AgentError {
    /// The filter's model could not be built.
    #[error(transparent)]
    Model(#[from] ModelError),
    /// The renderer could not be built.
    #[error(transparent)]
    Render(#[from] crate::render::RenderError),
    /// The first observation is unusable.
    #[error(transparent)]
    Observation(#[from] crate::filter::LikelihoodError),
}

/// What an observer of the run is shown after each step: the record, the observation (working
/// resolution) and the rendering of the estimate.
pub type Observer<'a> = dyn FnMut(&StepRecord, &DepthImage, &DepthImage) + 'a;

/// Runs the agent in `world` until the goal holds in its estimate, no plan exists, or
/// `max_actions` pass.
pub fn run(
    world: &mut dyn World,
    task: &Task,
    database: &GeometryDb,
    config: &AgentConfig,
    observer: &mut Observer<'_>,
) -> Result<RunOutcome, AgentError> {
    let camera = world.camera();
    let factor = config.filter.downsample;
    let renderer = Renderer::new(camera.downsampled(factor), database, &task.table)?;
    let model = Model::new(
        task.objects.clone(),
        task.robots.clone(),
        database,
        &task.table,
        renderer,
        config.filter.validity,
    )?;
    let mut observation = world.observe().downsampled(factor);
    let mut belief = Belief::new(model, config.filter.clone(), observation.clone())?;
    let mut outcome = RunOutcome {
        goal_reached: false,
        actions: 0,
        replans: 0,
        steps: Vec::new(),
        estimation_seconds: 0.0,
        planning_seconds: 0.0,
        message: String::new(),
    };
    let mut plan: Vec<PlanStep> = Vec::new();
    let mut expected: Option<String> = None;
    let mut held: Vec<Option<usize>> = task
        .objects
        .iter()
        .map(|o| {
            o.held_by
                .as_ref()
                .and_then(|r| task.robots.iter().position(|x| x == r))
        })
        .collect();
    for step in 0.. {
        let start = Instant::now();
        let before = belief.history().len();
        let estimate = belief.run(|_| {});
        let estimation_seconds = start.elapsed().as_secs_f64();
        outcome.estimation_seconds += estimation_seconds;
        let scene = Scene {
            name: format!("step-{step}"),
            graph: estimate.scene_graph(belief.model()),
            goal: task.goal.clone(),
        };
        let problem = write_problem(&scene, database, PoseFluents::Include);
        let holds = goal_holds(&task.domain, &problem);
        let mut record = StepRecord {
            step,
            estimate: estimate.map_class().to_string(),
            probability: estimate.map_probability(),
            alternatives: estimate
                .posterior
                .iter()
                .take(4)
                .map(|g| (g.class.to_string(), g.probability, g.log_evidence))
                .collect(),
            converged: estimate.converged,
            iterations: belief.history().len() - before,
            axioms: crate::pddl::print_problem(&problem),
            goal_holds: holds,
            plan: Vec::new(),
            replanned: false,
            action: None,
            action_succeeded: None,
            estimation_seconds,
            planning_seconds: 0.0,
        };
        let rendering = belief.model().renderer.render_scene(&scene.graph, database);
        if holds {
            outcome.goal_reached = true;
            outcome.message = format!(
                "the goal holds in the estimate after {} actions",
                outcome.actions
            );
            observer(&record, &observation, &rendering);
            outcome.steps.push(record);
            break;
        }
        if outcome.actions >= config.max_actions {
            outcome.message = format!(
                "gave up: {} actions without reaching the goal (the budget is {})",
                outcome.actions, config.max_actions
            );
            observer(&record, &observation, &rendering);
            outcome.steps.push(record);
            break;
        }
        let departed = expected
            .as_deref()
            .is_some_and(|e| e != estimate.map_class());
        if plan.is_empty() || departed {
            let start = Instant::now();
            let solution = solve(&task.domain, &problem, &Options::default());
            record.planning_seconds = start.elapsed().as_secs_f64();
            outcome.planning_seconds += record.planning_seconds;
            match solution {
                Ok(solution) if solution.outcome == Outcome::Solved => {
                    record.replanned = !outcome.steps.is_empty() && departed;
                    outcome.replans += record.replanned as usize;
                    plan = solution.plan.steps;
                }
                Ok(solution) => {
                    outcome.message = format!("no plan from the estimate ({:?})", solution.outcome);
                    observer(&record, &observation, &rendering);
                    outcome.steps.push(record);
                    break;
                }
                Err(error) => {
                    outcome.message = format!("cannot plan from the estimate: {error}");
                    observer(&record, &observation, &rendering);
                    outcome.steps.push(record);
                    break;
                }
            }
        }
        record.plan = plan.iter().map(step_text).collect();
        let next = plan.remove(0);
        record.action = Some(step_text(&next));
        let (robot_action, filter_action) = match translate(&next, &estimate, belief.model()) {
            Ok(actions) => actions,
            Err(ActError::Unplaced(name)) => {
                outcome.message = format!("the estimate does not place `{name}`");
                observer(&record, &observation, &rendering);
                outcome.steps.push(record);
                break;
            }
            Err(error) => {
                outcome.message = error.to_string();
                observer(&record, &observation, &rendering);
                outcome.steps.push(record);
                break;
            }
        };
        let feeling = world.execute(&robot_action);
        outcome.actions += 1;
        let (succeeded, object, robot) = match filter_action {
            crate::filter::Action::Pick { robot, object } => (feeling.holding, object, robot),
            crate::filter::Action::Place { robot, object, .. } => (!feeling.holding, object, robot),
        };
        record.action_succeeded = Some(succeeded);
        if succeeded {
            belief.predict(&filter_action, config.placement_spread);
            held[object] =
                matches!(filter_action, crate::filter::Action::Pick { .. }).then_some(robot);
            expected = Some(
                predict_structure(&estimate.structure, &filter_action)
                    .class_key(&belief.model().objects)
                    .to_string(),
            );
        } else {
            // The world did not do what the plan assumed: whatever the estimate says next, the
            // plan is stale.
            expected = Some(String::from("the action failed"));
            if matches!(filter_action, crate::filter::Action::Pick { .. }) {
                held[object] = None;
            }
        }
        observer(&record, &observation, &rendering);
        outcome.steps.push(record);
        observation = world.observe().downsampled(factor);
        belief.observe(observation.clone())?;
        // After the new image, so graphs that enter start from what it shows.
        belief.refresh(&held);
        if !succeeded {
            // The world contradicted the estimate: look again from scratch.
            belief.restart();
        }
    }
    Ok(outcome)
}

fn step_text(step: &PlanStep) -> String {
    let mut text = format!("({}", step.action.as_str());
    for arg in &step.args {
        text.push(' ');
        text.push_str(arg.as_str());
    }
    text.push(')');
    text
}
