//! The closed loop, one [`Agent::step`] at a time: estimate (looking again while the MAP is
//! doubtful) → notice whether the last action did what it should → stop when the goal holds in
//! the estimate up to identical objects → plan from the MAP axioms (again when the estimate,
//! names included, departs from what the plan expected) → execute the first action → update the
//! belief with the action and the new image.

use super::act::{floor_spot, room_on, translate, Translated};
use super::goal::{holds_up_to_identical, plan_up_to_identical, Planned};
use super::identical::{classes, variants};
use super::look::{runner_up, up_to_identical, Contender, Doubt};
use super::placement::{fits_domain, misfit, pack, with_pairs, Misfit, FITS, ROOM_ON};
use super::world::{RobotAction, World};
use crate::filter::hypotheses::enumerate;
use crate::filter::predict::predict_structure;
use crate::filter::{
    Action, Belief, Destination, Estimate, FilterConfig, KnownObject, Model, ModelError, Parent,
    Structure,
};
use crate::geometry::GeometryDb;
use crate::pddl::ast::{Domain, Formula, Problem};
use crate::pddl::plan::PlanStep;
use crate::render::Renderer;
use crate::scene::{write_problem, PoseFluents, Scene};
use crate::sensor::DepthImage;
use nalgebra::Point2;
use serde::Serialize;
use std::collections::BTreeMap;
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
    /// Below this MAP probability, or when the estimate does not explain the image (a bad fit),
    /// the agent looks again (a new image, more iterations) before acting.
    pub look_below: f64,
    /// Looks at most per step.
    pub max_looks: usize,
    /// No further look once a step's estimate has taken this long (seconds): a look costs
    /// about what the estimate before it did, and in a crowded scene that is many seconds.
    pub look_seconds: f64,
    /// Particles for every plausible graph together: each graph gets the filter's
    /// `particles_per_graph` or fewer (20 at least) so that a step's estimate stays cheap in
    /// scenes of many graphs (a 6-object scene has about 400, 1,500 with an optional block; each
    /// comes back with its own particles when the belief is brought in line after an action).
    pub particle_budget: usize,
    /// Particles for a sampled belief's graphs together (past the enumeration budget, the
    /// filter's `sampled_graphs`, e.g. 6 objects and an optional seventh): its graph moves need
    /// many iterations within the time limit more than many particles a graph.
    pub sampled_particles: usize,
    /// A runner-up graph at least this probable is planned from too; when its first action
    /// differs from the MAP's (up to identical objects), the agent looks again.
    pub runner_up_above: f64,
    /// A less probable runner-up counts too when its own estimate explains the image and its
    /// explained share of the pixels trails the MAP's by at most this much (`None`: by the
    /// probability alone).
    pub runner_up_within: Option<f64>,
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
                // A step's estimate (and each look) stops after 5 s with what it has: in a
                // 6-object scene a run to convergence took up to a minute.
                time_limit: Some(4.0),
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
            look_below: 0.5,
            max_looks: 2,
            look_seconds: 4.0,
            runner_up_above: 0.1,
            runner_up_within: Some(0.005),
            particle_budget: 4000,
            sampled_particles: 1600,
        }
    }
}

/// One turn of the loop: what the agent believed, noticed, planned and did.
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
    /// The temperature the posterior was computed at (what log-likelihoods were divided by:
    /// fixed, or measured by the filter from the residual's correlation).
    pub temperature: f64,
    /// Whether the filter converged.
    pub converged: bool,
    /// Filter iterations this step.
    pub iterations: usize,
    /// Times the agent looked again this step because the MAP was doubtful.
    pub looks: usize,
    /// Why it looked again, one reason a look.
    pub looked_because: Vec<String>,
    /// The MAP state as tabletop axioms.
    pub axioms: String,
    /// Whether the goal holds in the estimate (up to identical objects).
    pub goal_holds: bool,
    /// What the agent noticed went wrong with its last action, if anything.
    pub noticed: Option<String>,
    /// The plan followed from here (its first step is the action), empty at the goal.
    pub plan: Vec<String>,
    /// Whether the agent planned afresh this step because the estimate departed from the
    /// plan's expectation or an action failed (the first plan is not a replan).
    pub replanned: bool,
    /// The action executed, if any.
    pub action: Option<String>,
    /// What the robot was told: where to grasp, where to put down.
    pub command: Option<RobotAction>,
    /// Whether the action did what it should, as proprioception tells.
    pub action_succeeded: Option<bool>,
    /// What the world reported happened during this step (the simulator's log).
    pub events: Vec<String>,
    /// Seconds spent estimating.
    pub estimation_seconds: f64,
    /// Seconds the belief took to take in the action and the image after it
    /// ([`Belief::update`]).
    pub update_seconds: f64,
    /// Seconds spent planning.
    pub planning_seconds: f64,
}

/// Why a run stopped.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(tag = "stop", content = "reason", rename_all = "kebab-case")]
pub enum Stop {
    /// The goal holds in the estimate.
    GoalHolds,
    /// The goal asks for what no placement can give; nothing was done.
    Refused(String),
    /// No plan reaches the goal from the estimate.
    NoPlan(String),
    /// The agent gave up: out of actions, or an action failing again and again.
    GaveUp(String),
}

impl Stop {
    /// Whether the agent believes it reached the goal.
    pub fn reached(&self) -> bool {
        *self == Stop::GoalHolds
    }
}

/// How a run ended.
#[derive(Clone, Debug, Serialize)]
pub struct RunOutcome {
    /// Whether the goal holds in the final estimate.
    pub goal_reached: bool,
    /// Why it stopped.
    pub stop: Stop,
    /// Actions executed.
    pub actions: usize,
    /// Times the agent replanned because the world departed from the plan.
    pub replans: usize,
    /// Times the agent looked again before acting.
    pub looks: usize,
    /// Of these, the looks because the runner-up graph would have changed the first action.
    pub runner_up_looks: usize,
    /// Actions the agent noticed had failed.
    pub failures_noticed: usize,
    /// Every step.
    pub steps: Vec<StepRecord>,
    /// Seconds in estimation, all steps.
    pub estimation_seconds: f64,
    /// Seconds in planning, all steps.
    pub planning_seconds: f64,
    /// Why it stopped, for people.
    pub message: String,
}

/// Why the agent could not start or go on.
#[derive(Debug, thiserror::Error)]
pub enum AgentError {
    /// The filter's model could not be built.
    #[error(transparent)]
    Model(#[from] ModelError),
    /// The renderer could not be built.
    #[error(transparent)]
    Render(#[from] crate::render::RenderError),
    /// An observation is unusable.
    #[error(transparent)]
    Observation(#[from] crate::filter::LikelihoodError),
}

/// What an observer of the run is shown after each step: the record, the observation (working
/// resolution) and the rendering of the estimate.
pub type Observer<'a> = dyn FnMut(&StepRecord, &DepthImage, &DepthImage) + 'a;

/// One step's result: the record, what the agent saw and believed, and whether it stopped.
pub struct Turn {
    /// The record.
    pub record: StepRecord,
    /// The observation the estimate came from (working resolution).
    pub observation: DepthImage,
    /// The rendering of the estimate.
    pub rendering: DepthImage,
    /// Why the run stops here, if it does.
    pub stop: Option<Stop>,
}

/// What the agent expects after an action that proprioception confirmed.
struct Expected {
    structure: Structure,
    class: String,
    action: Action,
    text: String,
    spot: Point2<f64>,
    floor_spot: Option<(usize, Point2<f64>)>,
}

/// The agent between steps.
pub struct Agent<'a> {
    task: &'a Task,
    database: &'a GeometryDb,
    config: &'a AgentConfig,
    domain: Domain,
    variants: Vec<Formula>,
    belief: Belief,
    observation: DepthImage,
    plan: Vec<PlanStep>,
    expected: Option<Expected>,
    stale: bool,
    held: Vec<Option<usize>>,
    avoid: Vec<Vec<Point2<f64>>>,
    failures: BTreeMap<String, usize>,
    step: usize,
    outcome: RunOutcome,
}

impl<'a> Agent<'a> {
    /// The agent's first look at `world`.
    pub fn new(
        world: &mut dyn World,
        task: &'a Task,
        database: &'a GeometryDb,
        config: &'a AgentConfig,
    ) -> Result<Agent<'a>, AgentError> {
        let camera = world.camera();
        let renderer = Renderer::new(
            camera.downsampled(config.filter.downsample),
            database,
            &task.table,
        )?;
        let model = Model::new(
            task.objects.clone(),
            task.robots.clone(),
            database,
            &task.table,
            renderer,
            config.filter.validity,
        )?;
        let observation = world.observe().downsampled(config.filter.downsample);
        let filter = FilterConfig {
            particles_per_graph: particles_per_graph(task, database, config),
            ..config.filter.clone()
        };
        let belief = Belief::new(model, filter, observation.clone())?;
        let held = task
            .objects
            .iter()
            .map(|o| {
                o.held_by
                    .as_ref()
                    .and_then(|r| task.robots.iter().position(|x| x == r))
            })
            .collect();
        Ok(Agent {
            domain: fits_domain(&task.domain),
            variants: variants(&task.goal, &classes(&task.objects)),
            task,
            database,
            config,
            belief,
            observation,
            plan: Vec::new(),
            expected: None,
            stale: false,
            held,
            avoid: vec![Vec::new(); task.objects.len()],
            failures: BTreeMap::new(),
            step: 0,
            outcome: RunOutcome::new(),
        })
    }

    /// Estimates, notices, plans and acts once.
    pub fn step(&mut self, world: &mut dyn World) -> Result<Turn, AgentError> {
        let mut events = world.events();
        let (estimate, iterations, looked_because, estimation_seconds) = self.estimate(world)?;
        events.extend(world.events());
        let scene = Scene {
            name: format!("step-{}", self.step),
            graph: estimate.scene_graph(self.belief.model()),
            goal: self.task.goal.clone(),
        };
        let problem = write_problem(&scene, self.database, PoseFluents::Include);
        let holds = holds_up_to_identical(&self.task.domain, &problem, &self.variants);
        let mut record = StepRecord {
            step: self.step,
            estimate: estimate.map_class().to_string(),
            probability: estimate.map_probability(),
            alternatives: estimate
                .posterior
                .iter()
                .take(4)
                .map(|g| (g.class.to_string(), g.probability, g.log_evidence))
                .collect(),
            temperature: self.belief.temperature(),
            converged: estimate.converged,
            iterations,
            looks: looked_because.len(),
            looked_because,
            axioms: crate::pddl::print_problem(&problem),
            goal_holds: holds,
            noticed: None,
            plan: Vec::new(),
            replanned: false,
            action: None,
            command: None,
            action_succeeded: None,
            events,
            estimation_seconds,
            update_seconds: 0.0,
            planning_seconds: 0.0,
        };
        let observation = self.observation.clone();
        let rendering = self
            .belief
            .model()
            .renderer
            .render_scene(&scene.graph, self.database);
        self.step += 1;
        let stop = self.decide_and_act(world, &estimate, &problem, &mut record)?;
        Ok(Turn {
            record,
            observation,
            rendering,
            stop,
        })
    }

    /// The estimate, looking again (a new image, more iterations) while it is in doubt
    /// ([`Agent::doubt`]); the reasons for the looks.
    fn estimate(
        &mut self,
        world: &mut dyn World,
    ) -> Result<(Estimate, usize, Vec<String>, f64), AgentError> {
        let start = Instant::now();
        let before = self.belief.history().len();
        let mut estimate = self.belief.run(|_| {});
        let mut looked_because = Vec::new();
        while looked_because.len() < self.config.max_looks
            && start.elapsed().as_secs_f64() < self.config.look_seconds
        {
            let Some(doubt) = self.doubt(&estimate) else {
                break;
            };
            self.outcome.runner_up_looks += doubt.is_runner_up() as usize;
            looked_because.push(doubt.to_string());
            // Nothing was done: the hypotheses stand, only the image is new. An estimate that
            // does not explain the image is stuck (an object where another stands, one out of
            // view): its particles start afresh from the new image.
            self.observation = world.observe().downsampled(self.config.filter.downsample);
            self.belief.observe(self.observation.clone())?;
            if doubt == Doubt::BadFit {
                self.belief.restart();
            }
            let before = estimate.map_class().to_string();
            estimate = self.belief.run(|_| {});
            // A confident reading that one more look left as it was, and that explains the
            // image, will not change with more; one that still leaves part of the image
            // unexplained may have the right graph with an object in the wrong place.
            let settled = estimate.map_class() == before
                && estimate.map_probability() >= self.config.look_below
                && estimate.fit.good;
            if settled {
                break;
            }
        }
        let seconds = start.elapsed().as_secs_f64();
        self.outcome.looks += looked_because.len();
        self.outcome.estimation_seconds += seconds;
        Ok((
            estimate,
            self.belief.history().len() - before,
            looked_because,
            seconds,
        ))
    }

    /// Why the estimate should not be acted on yet: its MAP improbable (below `look_below`),
    /// its fit bad, or a runner-up graph probable enough (`runner_up_above`) whose own first
    /// action differs from the MAP's up to identical objects.
    fn doubt(&self, estimate: &Estimate) -> Option<Doubt> {
        if !estimate.fit.good {
            return Some(Doubt::BadFit);
        }
        if estimate.map_probability() < self.config.look_below {
            return Some(Doubt::Improbable(estimate.map_probability()));
        }
        let (second, probability) = runner_up(
            &self.belief,
            estimate,
            &self.config.filter,
            Contender {
                above: self.config.runner_up_above,
                within: self.config.runner_up_within,
            },
        )?;
        let runner_up = self.first_action(&second)?;
        let map = self.first_action(estimate)?;
        (map != runner_up).then_some(Doubt::RunnerUp {
            probability,
            map,
            runner_up,
        })
    }

    /// What the agent would do first were `estimate` the truth, up to identical objects:
    /// `Some(None)` to stop (the goal holds), `None` when no plan reaches the goal.
    fn first_action(&self, estimate: &Estimate) -> Option<Option<String>> {
        let scene = Scene {
            name: "look".into(),
            graph: estimate.scene_graph(self.belief.model()),
            goal: self.task.goal.clone(),
        };
        let problem = write_problem(&scene, self.database, PoseFluents::Include);
        if holds_up_to_identical(&self.task.domain, &problem, &self.variants) {
            return Some(None);
        }
        match self.plan(&problem, estimate).0 {
            Planned::Plan(plan) => plan
                .first()
                .map(|step| Some(up_to_identical(&step_text(step), &self.task.objects))),
            Planned::Unreachable | Planned::Failed(_) => None,
        }
    }

    fn decide_and_act(
        &mut self,
        world: &mut dyn World,
        estimate: &Estimate,
        problem: &Problem,
        record: &mut StepRecord,
    ) -> Result<Option<Stop>, AgentError> {
        let mut departed = self.stale;
        if let Some(expected) = self.expected.take() {
            departed |= expected.structure != estimate.structure;
            if let Some(noticed) = self.missed(&expected, estimate) {
                record.noticed = Some(noticed.clone());
                if let Some(stop) =
                    self.failed(&expected.text, expected.spot, expected.floor_spot, &noticed)
                {
                    return Ok(Some(stop));
                }
            }
        }
        if record.goal_holds {
            return Ok(Some(Stop::GoalHolds));
        }
        if self.outcome.actions >= self.config.max_actions {
            return Ok(Some(Stop::GaveUp(format!(
                "{} actions without reaching the goal (the budget is {})",
                self.outcome.actions, self.config.max_actions
            ))));
        }
        if self.plan.is_empty() || departed {
            if let Some(stop) = self.replan(estimate, problem, record, departed) {
                return Ok(Some(stop));
            }
        }
        record.plan = self.plan.iter().map(step_text).collect();
        let next = self.plan.remove(0);
        let text = step_text(&next);
        record.action = Some(text.clone());
        let translated = match translate(&next, estimate, self.belief.model(), &self.avoid) {
            Ok(translated) => translated,
            Err(error) => return Ok(Some(Stop::GaveUp(format!("{text}: {error}")))),
        };
        record.command = Some(translated.robot.clone());
        self.act(world, estimate, translated, text, record)
    }

    /// Plans afresh; the stop when no plan can be had.
    fn replan(
        &mut self,
        estimate: &Estimate,
        problem: &Problem,
        record: &mut StepRecord,
        departed: bool,
    ) -> Option<Stop> {
        let start = Instant::now();
        let (planned, crowded) = self.plan(problem, estimate);
        record.planning_seconds = start.elapsed().as_secs_f64();
        self.outcome.planning_seconds += record.planning_seconds;
        self.stale = false;
        match planned {
            Planned::Plan(plan) if !plan.is_empty() => {
                record.replanned = self.step > 1 && departed;
                self.outcome.replans += record.replanned as usize;
                self.plan = plan;
                None
            }
            Planned::Plan(_) | Planned::Unreachable => {
                let why = if crowded.is_empty() {
                    String::new()
                } else {
                    format!(
                        " ({})",
                        crowded
                            .iter()
                            .map(|m| m.to_string())
                            .collect::<Vec<_>>()
                            .join("; ")
                    )
                };
                Some(Stop::NoPlan(format!(
                    "no plan reaches the goal from the estimated state{why}"
                )))
            }
            Planned::Failed(reason) => Some(Stop::NoPlan(reason)),
        }
    }

    /// Plans from `problem` for the goal's variants, `place-in` offered where the estimate
    /// leaves room on the floor (`fits`) and `place-on` where it leaves room on top
    /// (`room-on`); the misfits of the containers that have none. Room on top is judged where
    /// the support stands now, and a plan may move it first: when no plan respects it, every
    /// top is offered.
    fn plan(&self, problem: &Problem, estimate: &Estimate) -> (Planned, Vec<Misfit>) {
        let (fits, crowded) = self.fits(estimate);
        let with_fits = with_pairs(problem, FITS, &fits);
        let model = self.belief.model();
        let roomy = with_pairs(&with_fits, ROOM_ON, &room_on(estimate, model, true));
        match plan_up_to_identical(&self.domain, &roomy, &self.variants) {
            Planned::Unreachable => {
                let every = with_pairs(&with_fits, ROOM_ON, &room_on(estimate, model, false));
                (
                    plan_up_to_identical(&self.domain, &every, &self.variants),
                    crowded,
                )
            }
            planned => (planned, crowded),
        }
    }

    /// The (object, container) pairs where the object has a free spot on the container's floor
    /// as the estimate has it, and the misfits of the pairs where it has none.
    fn fits(&self, estimate: &Estimate) -> (Vec<(String, String)>, Vec<Misfit>) {
        let model = self.belief.model();
        let present = |k: usize| estimate.structure.parents[k] != Parent::Absent;
        let (mut fits, mut crowded) = (Vec::new(), Vec::new());
        for j in
            (0..model.objects.len()).filter(|j| model.geometries[*j].is_container() && present(*j))
        {
            for i in (0..model.objects.len()).filter(|i| *i != j && present(*i)) {
                match floor_spot(estimate, model, i, j, &self.avoid[j]) {
                    Ok(_) => {
                        fits.push((model.objects[i].name.clone(), model.objects[j].name.clone()))
                    }
                    Err(misfit) => crowded.push(misfit),
                }
            }
        }
        (fits, crowded)
    }

    /// Executes the action and updates the belief with it and the new image.
    fn act(
        &mut self,
        world: &mut dyn World,
        estimate: &Estimate,
        translated: Translated,
        text: String,
        record: &mut StepRecord,
    ) -> Result<Option<Stop>, AgentError> {
        let feeling = world.execute(&translated.robot);
        self.outcome.actions += 1;
        record.events.extend(world.events());
        let action = translated.filter;
        let (succeeded, object, robot) = match action {
            Action::Pick { robot, object } => (feeling.holding, object, robot),
            Action::Place { robot, object, .. } => (!feeling.holding, object, robot),
        };
        record.action_succeeded = Some(succeeded);
        let mut stop = None;
        if succeeded {
            self.held[object] = matches!(action, Action::Pick { .. }).then_some(robot);
            let structure = predict_structure(&estimate.structure, &action);
            let floor_spot = match &action {
                Action::Place {
                    destination: Destination::In(j),
                    object,
                    ..
                } => floor_spot(estimate, self.belief.model(), *object, *j, &self.avoid[*j])
                    .ok()
                    .map(|(local, _)| (*j, local)),
                _ => None,
            };
            self.expected = Some(Expected {
                class: structure
                    .class_key(&self.belief.model().objects)
                    .to_string(),
                structure,
                action,
                text,
                spot: translated.spot,
                floor_spot,
            });
        } else {
            if matches!(action, Action::Pick { .. }) {
                self.held[object] = None;
            }
            let noticed = format!(
                "{text} at ({:.3}, {:.3}) did not do what it should: the hand {}",
                translated.spot.x,
                translated.spot.y,
                if feeling.holding {
                    "still holds it"
                } else {
                    "came up empty"
                }
            );
            record.noticed = Some(noticed.clone());
            stop = self.failed(&text, translated.spot, None, &noticed);
            // Whatever the estimate says next, the plan is stale.
            self.stale = true;
            self.plan.clear();
        }
        self.observation = world.observe().downsampled(self.config.filter.downsample);
        let acted = succeeded.then_some((&action, self.config.placement_spread));
        let start = Instant::now();
        self.belief
            .update(acted, self.observation.clone(), &self.held, !succeeded)?;
        record.update_seconds = start.elapsed().as_secs_f64();
        Ok(stop)
    }

    /// What went wrong with a confirmed action, as the new estimate shows: a placement that did
    /// not land where it should.
    fn missed(&self, expected: &Expected, estimate: &Estimate) -> Option<String> {
        let Action::Place {
            object,
            destination,
            ..
        } = expected.action
        else {
            return None;
        };
        let wanted = match destination {
            Destination::Table { .. } => Parent::Table,
            Destination::On(j) => Parent::On(j),
            Destination::In(j) => Parent::In(j),
        };
        let got = estimate.structure.parents[object];
        if got == wanted || estimate.map_class() == expected.class {
            return None;
        }
        let model = self.belief.model();
        let name = |k: usize| model.objects[k].name.clone();
        let place = match got {
            Parent::Table => "on the table".to_string(),
            Parent::On(k) => format!("on `{}`", name(k)),
            Parent::In(k) => format!("in `{}`", name(k)),
            Parent::Held(_) => "in the hand".to_string(),
            Parent::Absent => "nowhere in view".to_string(),
        };
        Some(format!(
            "{} did not land: the estimate has `{}` {place}",
            expected.text,
            name(object)
        ))
    }

    /// Counts a failure of `text` at `spot`; the same failure twice at the same spot moves a
    /// placement in a container to another spot, and gives up otherwise.
    fn failed(
        &mut self,
        text: &str,
        spot: Point2<f64>,
        floor_spot: Option<(usize, Point2<f64>)>,
        noticed: &str,
    ) -> Option<Stop> {
        self.outcome.failures_noticed += 1;
        self.stale = true;
        let key = format!("{text} at ({:.2}, {:.2})", spot.x, spot.y);
        let count = self.failures.entry(key).or_insert(0);
        *count += 1;
        if *count < 2 {
            return None;
        }
        match floor_spot {
            Some((j, local)) if self.avoid[j].len() < 4 => {
                self.avoid[j].push(local);
                None
            }
            _ => Some(Stop::GaveUp(format!(
                "the same action failed twice at the same spot: {noticed}"
            ))),
        }
    }

    fn finish(mut self, stop: Stop, steps: Vec<StepRecord>) -> RunOutcome {
        self.outcome.finish(stop, steps);
        self.outcome
    }
}

impl RunOutcome {
    fn new() -> RunOutcome {
        RunOutcome {
            goal_reached: false,
            stop: Stop::GoalHolds,
            actions: 0,
            replans: 0,
            looks: 0,
            runner_up_looks: 0,
            failures_noticed: 0,
            steps: Vec::new(),
            estimation_seconds: 0.0,
            planning_seconds: 0.0,
            message: String::new(),
        }
    }

    fn finish(&mut self, stop: Stop, steps: Vec<StepRecord>) {
        self.goal_reached = stop.reached();
        self.message = match &stop {
            Stop::GoalHolds => format!(
                "the goal holds in the estimate after {} actions",
                self.actions
            ),
            Stop::Refused(reason) => format!("refused, nothing done: {reason}"),
            Stop::NoPlan(reason) => format!("stopped after {} actions: {reason}", self.actions),
            Stop::GaveUp(reason) => format!("gave up after {} actions: {reason}", self.actions),
        };
        self.stop = stop;
        self.steps = steps;
    }
}

/// The particles each graph gets: the filter's `particles_per_graph`, or fewer where the task's
/// plausible graphs would together hold more than the agent's `particle_budget` (20 a graph at
/// least).
fn particles_per_graph(task: &Task, database: &GeometryDb, config: &AgentConfig) -> usize {
    let wanted = config.filter.particles_per_graph;
    let Some(graphs) = enumerate(
        &task.objects,
        &task.robots,
        database,
        config.filter.enumeration_budget,
    ) else {
        let share = config.sampled_particles / config.filter.sampled_graphs.max(1);
        return wanted.min(share.max(20));
    };
    let share = config.particle_budget / graphs.len().max(1);
    wanted.min(share.max(20))
}

/// Why the goal can never be reached by any placement, before the robot moves: an object the
/// goal puts in a container whose floor cannot take its outline, or all the objects it puts in
/// one container together.
pub fn refusal(task: &Task, database: &GeometryDb) -> Option<Misfit> {
    let geometry = |name: &str| {
        let object = task.objects.iter().find(|o| o.name == name)?;
        database.get(&object.geometry)
    };
    let mut wanted: BTreeMap<String, Vec<String>> = BTreeMap::new();
    collect_in(&task.goal, &mut wanted);
    for (container, objects) in &wanted {
        let Some(floor) = geometry(container) else {
            continue;
        };
        let mut outlines = Vec::new();
        for object in objects {
            let Some(shape) = geometry(object) else {
                continue;
            };
            if let Some(misfit) = misfit(object, shape, container, floor) {
                return Some(misfit);
            }
            outlines.push(shape);
        }
        if !pack(floor, &outlines) {
            return Some(Misfit {
                object: objects.join("`, `"),
                container: container.clone(),
                reason: "their outlines do not fit its floor together".to_string(),
            });
        }
    }
    None
}

/// The `(in x c)` atoms a goal asks for (under `and`), by container.
fn collect_in(goal: &Formula, wanted: &mut BTreeMap<String, Vec<String>>) {
    match goal {
        Formula::And { formulas, .. } => formulas.iter().for_each(|f| collect_in(f, wanted)),
        Formula::Atom(atom) if atom.predicate.as_str() == "in" && atom.args.len() == 2 => {
            if let (crate::pddl::ast::Term::Constant(x), crate::pddl::ast::Term::Constant(c)) =
                (&atom.args[0], &atom.args[1])
            {
                wanted
                    .entry(c.as_str().to_string())
                    .or_default()
                    .push(x.as_str().to_string());
            }
        }
        _ => {}
    }
}

/// Runs the agent in `world` until the goal holds in its estimate (up to identical objects), no
/// plan exists, or it gives up. A goal no placement can reach is refused before the first look.
pub fn run(
    world: &mut dyn World,
    task: &Task,
    database: &GeometryDb,
    config: &AgentConfig,
    observer: &mut Observer<'_>,
) -> Result<RunOutcome, AgentError> {
    if let Some(misfit) = refusal(task, database) {
        let mut outcome = RunOutcome::new();
        outcome.finish(Stop::Refused(misfit.to_string()), Vec::new());
        return Ok(outcome);
    }
    let mut agent = Agent::new(world, task, database, config)?;
    let mut steps = Vec::new();
    loop {
        let turn = agent.step(world)?;
        observer(&turn.record, &turn.observation, &turn.rendering);
        steps.push(turn.record);
        if let Some(stop) = turn.stop {
            return Ok(agent.finish(stop, steps));
        }
    }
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
