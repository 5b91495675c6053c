//! `apf run PROBLEM` and `apf demo`: the closed loop in the simulated world, with a live
//! display and a report.

use super::error::{code, CliError, CliResult};
use super::exit;
use super::output::outln;
use super::run_report::{Report, Step};
use super::scene::{load_scene, Loaded, SceneSource};
use apf::agent::{AgentConfig, StepRecord};
use apf::eval::agent::{trial, TrialResult};
use apf::geometry::GeometryDb;
use apf::pddl::parse_problem;
use apf::scene::{read_scene, Pose2, Scene, BUNDLED_DOMAIN};

use apf::sim::{SimConfig, Surprise};
use indicatif::{ProgressBar, ProgressStyle};
use std::path::{Path, PathBuf};

/// The demo's scene: the paper's cluttered Tower of Colgate, to be rebuilt with the toothpaste
/// box between the blocks.
const DEMO_PROBLEM: &str = include_str!("../../problems/cluttered-tower-of-colgate.pddl");

/// How the simulated world behaves, shared by `run` and `demo`.
#[derive(clap::Args)]
pub struct WorldOptions {
    /// The camera (default: the bundled Kinect v1 on a PR2's head).
    #[arg(long, value_name = "FILE")]
    camera: Option<PathBuf>,
    /// The seed of the world's noise and failures and of the filter.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Probability that a grasp fails (the object drops to a random free spot).
    #[arg(long, default_value_t = 0.0, value_name = "P", value_parser = super::values::probability, allow_hyphen_values = true)]
    failure_rate: f64,
    /// Standard deviation of where placed objects land, millimetres.
    #[arg(long, default_value_t = 2.0, value_name = "MM", value_parser = super::values::non_negative, allow_hyphen_values = true)]
    placement_noise: f64,
    /// An object that appears mid-task: NAME:GEOMETRY@X,Y[@STEP] (metres on the table; before
    /// observation STEP, default 1). Repeatable. The agent knows it may appear.
    #[arg(long, value_name = "SPEC")]
    surprise: Vec<String>,
    /// Actions at most before the agent gives up.
    #[arg(long, default_value_t = 30)]
    max_actions: usize,
}

/// What `apf run` is asked.
#[derive(clap::Args)]
pub struct Request {
    #[command(flatten)]
    source: SceneSource,
    #[command(flatten)]
    world: WorldOptions,
    /// Replay a ROS 2 bag instead of simulating: each look takes its next depth frame, actions
    /// are logged, not executed (the problem names the objects and the goal).
    #[command(flatten)]
    bag: super::sensor::BagOptions,
    #[command(flatten)]
    sensor: super::sensor::SensorOptions,
    /// Write the report here: timeline.json, summary.json, per-step observation and estimate
    /// PNGs, timeline.png.
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
}

/// What `apf demo` is asked.
#[derive(clap::Args)]
pub struct DemoRequest {
    #[command(flatten)]
    world: WorldOptions,
    /// Where the report goes [default: a new folder in the system's temporary directory].
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
}

/// Runs `apf run`: 0 the agent stopped at its goal and the goal holds in the ground truth, 1
/// otherwise (not reached, no plan, gave up, refused — the reason printed), 31 bad input.
pub fn run(request: &Request) -> CliResult {
    let Loaded {
        scene,
        domain,
        database,
    } = load_scene(&request.source)?;
    if let Some(bag) = &request.bag.bag {
        let agent = AgentConfig {
            max_actions: request.world.max_actions,
            ..AgentConfig::seeded(request.world.seed)
        };
        return super::replay::replay(
            &scene,
            &domain,
            &database,
            bag,
            &request.bag,
            &request.sensor,
            &agent,
        );
    }
    if !request.sensor.is_empty() {
        return Err(CliError::Usage("--depth-scale, --camera-pose and --table apply to --bag replays; the simulated world has the problem's table and the --camera file's pose".into()));
    }
    execute(
        &scene,
        &domain,
        &database,
        &request.world,
        request.out.as_deref(),
    )
}

/// Runs `apf demo`: the cluttered Tower of Colgate, end to end, with a report.
pub fn demo(request: &DemoRequest) -> CliResult {
    let database = GeometryDb::bundled();
    let bundled = |what: &str| CliError::Input(format!("the bundled demo {what} does not parse"));
    let domain = apf::pddl::parse_domain(BUNDLED_DOMAIN).map_err(|_| bundled("domain"))?;
    let problem = parse_problem(DEMO_PROBLEM).map_err(|_| bundled("problem"))?;
    let scene = read_scene(&problem, &database)
        .map_err(|error| CliError::Input(format!("the bundled demo scene: {error}")))?;
    outln!("apf demo: the cluttered Tower of Colgate (the paper's Fig. 1): a stack of two blocks with the");
    outln!("toothpaste box lying against it. Goal, in the user's order: the toothpaste box between the blocks.");
    let out = request
        .out
        .clone()
        .unwrap_or_else(|| std::env::temp_dir().join(format!("apf-demo-{}", std::process::id())));
    execute(&scene, &domain, &database, &request.world, Some(&out))
}

fn parse_surprise(spec: &str) -> Result<Surprise, String> {
    let bad =
        || format!("--surprise `{spec}`: expected NAME:GEOMETRY@X,Y or NAME:GEOMETRY@X,Y@STEP");
    let (object, rest) = spec.split_once('@').ok_or_else(bad)?;
    let (name, geometry) = object.split_once(':').ok_or_else(bad)?;
    let mut parts = rest.split('@');
    let (x, y) = parts
        .next()
        .and_then(|xy| xy.split_once(','))
        .ok_or_else(bad)?;
    let (x, y): (f64, f64) = (
        x.trim().parse().map_err(|_| bad())?,
        y.trim().parse().map_err(|_| bad())?,
    );
    let step = match parts.next() {
        Some(step) => step.trim().parse().map_err(|_| bad())?,
        None => 1,
    };
    if !(x.is_finite() && y.is_finite()) {
        return Err(bad());
    }
    Ok(Surprise {
        step,
        name: name.trim().to_lowercase(),
        geometry: geometry.trim().to_lowercase(),
        pose: Pose2::new(x, y, 0.0),
    })
}

fn execute(
    scene: &Scene,
    domain: &apf::pddl::Domain,
    database: &GeometryDb,
    options: &WorldOptions,
    out: Option<&Path>,
) -> CliResult {
    let sensible = (0.0..=1.0).contains(&options.failure_rate)
        && options.placement_noise >= 0.0
        && options.placement_noise.is_finite();
    if !sensible {
        return Err(CliError::Usage("--failure-rate must lie in 0..1 and --placement-noise be a non-negative number of millimetres".into()));
    }
    let camera = super::input::load_camera(options.camera.as_deref())?;
    let mut surprises = Vec::new();
    for spec in &options.surprise {
        let surprise = parse_surprise(spec).map_err(CliError::Usage)?;
        if database.get(&surprise.geometry).is_none() {
            return Err(CliError::Input(format!(
                "--surprise: geometry `{}` is not in the geometry database",
                surprise.geometry
            )));
        }
        surprises.push(surprise);
    }
    let sim = SimConfig {
        placement_noise: options.placement_noise / 1000.0,
        failure_rate: options.failure_rate,
        surprises,
        seed: options.seed,
        ..SimConfig::default()
    };
    let agent = AgentConfig {
        max_actions: options.max_actions,
        ..AgentConfig::seeded(options.seed)
    };
    if let Some(dir) = out {
        std::fs::create_dir_all(dir).map_err(|error| {
            CliError::Output(format!("cannot create {}: {error}", dir.display()))
        })?;
    }
    let progress = ProgressBar::new_spinner();
    progress.set_style(
        ProgressStyle::with_template("{spinner} {msg}")
            .unwrap_or_else(|_| ProgressStyle::default_spinner()),
    );
    progress.enable_steady_tick(std::time::Duration::from_millis(120));
    progress.set_message("step 0: observing and estimating…");
    let mut write_failure: Option<String> = None;
    let mut records: Vec<StepRecord> = Vec::new();
    let mut steps: Vec<Step> = Vec::new();
    let mut log = Log::default();
    let result = trial(
        scene,
        domain,
        database,
        camera,
        sim,
        &agent,
        &mut |record, observed, estimate| {
            for line in log.lines(record) {
                if progress.is_hidden() {
                    outln!("{line}");
                } else {
                    progress.println(line);
                }
            }
            progress.set_message(format!(
                "step {}: observing and estimating…",
                record.step + 1
            ));
            records.push(record.clone());
            if let Some(dir) = out {
                if let Err(error) = write_partial_timeline(dir, scene, options, &records) {
                    write_failure.get_or_insert(error);
                }
            }
            steps.push(Step {
                record: record.clone(),
                observed: observed.clone(),
                estimate: estimate.clone(),
            });
        },
    );
    progress.finish_and_clear();
    let result = result.map_err(CliError::input)?;
    print_summary(&result);
    if let Some(dir) = out {
        if let Some(message) = write_failure {
            return Err(CliError::Output(message));
        }
        let working = camera.downsampled(agent.filter.downsample);
        let report = Report {
            dir,
            scene,
            database,
            summary: summary(scene, options, &result),
            result: &result,
            steps: &steps,
            camera: &working,
            full_width: camera.intrinsics.width,
        };
        report.write()?;
        outln!("report: {}", dir.join("index.html").display());
    }
    code(if result.succeeded() {
        exit::SUCCESS
    } else {
        exit::INVALID
    })
}

/// What the log adds to each step's line: the estimated graph when it changes, and once a
/// note when the world moved an object identical to the one the action names.
#[derive(Default)]
struct Log {
    graph: Option<String>,
    swap_noted: bool,
}

impl Log {
    /// A step's lines: the graph if new, the step, what was noticed, the world's events.
    fn lines(&mut self, record: &StepRecord) -> Vec<String> {
        let mut lines = Vec::new();
        if self.graph.as_deref() != Some(record.estimate.as_str()) {
            let graph = record.estimate.as_str();
            lines.push(format!(
                "step {}: estimated graph {}",
                record.step,
                apf::report::graph_label(graph)
            ));
            self.graph = Some(record.estimate.clone());
        }
        lines.push(step_line(record));
        lines.extend(
            record
                .looked_because
                .iter()
                .map(|why| format!("  looked again: {why}")),
        );
        lines.extend(record.noticed.iter().map(|n| format!("  noticed: {n}")));
        for event in &record.events {
            lines.push(format!("  world: {event}"));
            let named = record.action.as_deref().and_then(action_object);
            if let (false, Some(named), Some(moved)) = (self.swap_noted, named, event_object(event))
            {
                if named != moved && (event.starts_with("picked") || event.starts_with("placed")) {
                    lines.push(format!(
                        "  note: the world's `{moved}` is what the estimate calls `{named}`: identical objects are told apart only by where they stand, so their names may swap; the goal counts them as interchangeable"
                    ));
                    self.swap_noted = true;
                }
            }
        }
        lines
    }
}

/// The object an action moves: its second argument (the first is the robot).
fn action_object(action: &str) -> Option<&str> {
    action
        .trim_matches(|c| c == '(' || c == ')')
        .split_whitespace()
        .nth(2)
}

/// The object a world event names in backquotes.
fn event_object(event: &str) -> Option<&str> {
    let start = event.find('`')? + 1;
    let end = start + event[start..].find('`')?;
    Some(&event[start..end])
}

/// One line a step: what the agent believed and what it did.
fn step_line(record: &StepRecord) -> String {
    let action = match (&record.action, record.goal_holds) {
        (Some(action), _) => action.clone(),
        (None, true) => "the goal holds in the estimate".to_string(),
        (None, false) => "stops".to_string(),
    };
    format!(
        "step {}: estimate p = {:.3}{} ({} iterations{}, {:.2} s){} → {}{}",
        record.step,
        record.probability,
        if record.converged {
            ""
        } else {
            ", not converged"
        },
        record.iterations,
        match record.looks {
            0 => String::new(),
            n => format!(", looked again {n}×"),
        },
        record.estimation_seconds,
        if record.replanned {
            " — the world departed from the plan: replanned"
        } else {
            ""
        },
        action,
        match record.action_succeeded {
            Some(false) => " ✗ (failed)",
            _ => "",
        }
    )
}

/// The run's settings, for the report.
fn settings(scene: &Scene, options: &WorldOptions) -> serde_json::Value {
    serde_json::json!({
        "problem": scene.name,
        "seed": options.seed,
        "failure_rate": options.failure_rate,
        "placement_noise_mm": options.placement_noise,
    })
}

/// timeline.json while the run goes on: the steps so far, so a killed run leaves what it did.
fn write_partial_timeline(
    dir: &Path,
    scene: &Scene,
    options: &WorldOptions,
    steps: &[StepRecord],
) -> Result<(), String> {
    let mut summary = settings(scene, options);
    summary["finished"] = serde_json::Value::Bool(false);
    let timeline = serde_json::json!({ "summary": summary, "steps": steps });
    let text = serde_json::to_string_pretty(&timeline).map_err(|e| e.to_string())?;
    let path = dir.join("timeline.json");
    apf::atomic_write::write_atomic(&path, text.as_bytes())
        .map_err(|e| format!("cannot write {}: {e}", path.display()))
}

fn print_summary(result: &TrialResult) {
    let outcome = &result.outcome;
    outln!("{}", outcome.message);
    let failing = if result.failing_in_truth.is_empty() {
        String::new()
    } else {
        format!(" (failing: {})", result.failing_in_truth.join(" "))
    };
    outln!(
        "goal in the ground truth: {}{failing}; {} actions ({} at least, identical objects interchangeable), {} replans, {} looks again ({} for the runner-up), {} failures noticed; {:.2} s ({:.2} s estimating, {:.3} s planning)",
        if result.goal_in_truth { "reached" } else { "NOT reached" },
        outcome.actions,
        result.fewest_actions.map_or("?".into(), |n| n.to_string()),
        outcome.replans,
        outcome.looks,
        outcome.runner_up_looks,
        outcome.failures_noticed,
        result.seconds,
        outcome.estimation_seconds,
        outcome.planning_seconds
    );
}

/// summary.json's content: the settings and how the run went.
fn summary(scene: &Scene, options: &WorldOptions, result: &TrialResult) -> serde_json::Value {
    let mut summary = settings(scene, options);
    let extra = serde_json::json!({
        "finished": true,
        "succeeded": result.succeeded(),
        "stop": result.outcome.stop,
        "goal_in_truth": result.goal_in_truth,
        "goal_in_estimate": result.outcome.goal_reached,
        "failing_in_truth": result.failing_in_truth,
        "truth_start": result.truth_start,
        "truth_end": result.truth_end,
        "estimate_end": result.outcome.steps.last().map(|s| s.axioms.clone()),
        "actions": result.outcome.actions,
        "fewest_actions": result.fewest_actions,
        "replans": result.outcome.replans,
        "looks": result.outcome.looks,
        "runner_up_looks": result.outcome.runner_up_looks,
        "failures_noticed": result.outcome.failures_noticed,
        "seconds": result.seconds,
        "estimation_seconds": result.outcome.estimation_seconds,
        "planning_seconds": result.outcome.planning_seconds,
        "message": result.outcome.message,
        "events": result.events,
    });
    if let (Some(summary), Some(extra)) = (summary.as_object_mut(), extra.as_object()) {
        summary.extend(extra.clone());
    }
    summary
}
