//! `apf run PROBLEM` and `apf demo`: the closed loop in the simulated world, with a live
//! display and a report.

use super::error::{code, CliError, CliResult};
use super::exit;
use super::output::outln;
use super::run_report::{Report, Step};
use super::scene::{load_scene, Loaded, SceneSource};
use apf::agent::AgentConfig;
use apf::agent::StepRecord;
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
    pub camera: Option<PathBuf>,
    /// The seed of the world's noise and failures and of the filter.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Probability that a grasp fails (the object drops to a random free spot).
    #[arg(long, default_value_t = 0.0, value_name = "P", value_parser = super::values::probability, allow_hyphen_values = true)]
    pub failure_rate: f64,
    /// Standard deviation of where placed objects land, millimetres.
    #[arg(long, default_value_t = 2.0, value_name = "MM", value_parser = super::values::non_negative, allow_hyphen_values = true)]
    pub placement_noise: f64,
    /// An object that appears mid-task: NAME:GEOMETRY@X,Y[@STEP] (metres on the table; before
    /// observation STEP, default 1). Repeatable. The agent knows it may appear.
    #[arg(long, value_name = "SPEC")]
    pub surprise: Vec<String>,
    /// Actions at most before the agent gives up.
    #[arg(long, default_value_t = 30)]
    pub max_actions: usize,
}

/// What `apf run` is asked.
#[derive(clap::Args)]
pub struct Request {
    #[command(flatten)]
    source: SceneSource,
    #[command(flatten)]
    world: WorldOptions,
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

/// Runs `apf run`: 0 the goal holds in the ground truth at the end, 1 it does not, 31 bad input.
pub fn run(request: &Request) -> CliResult {
    let Loaded {
        scene,
        domain,
        database,
    } = load_scene(&request.source)?;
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
    let mut steps: Vec<Step> = Vec::new();
    let result = trial(
        scene,
        domain,
        database,
        camera,
        sim,
        &agent,
        &mut |record, observed, estimate| {
            progress.set_message(format!(
                "step {}: p = {:.3} → {}; step {}: observing and estimating…",
                record.step,
                record.probability,
                record.action.as_deref().unwrap_or("(goal holds)"),
                record.step + 1
            ));
            steps.push(Step {
                record: record.clone(),
                observed: observed.clone(),
                estimate: estimate.clone(),
            });
        },
    );
    progress.finish_and_clear();
    let result = result.map_err(CliError::input)?;
    let records: Vec<&StepRecord> = steps.iter().map(|step| &step.record).collect();
    for line in log_lines(&records, &result.events) {
        outln!("{line}");
    }
    print_summary(&result);
    if let Some(dir) = out {
        let working = camera.downsampled(agent.filter.downsample);
        let report = Report {
            dir,
            scene,
            database,
            options,
            result: &result,
            steps: &steps,
            camera: &working,
            full_width: camera.intrinsics.width,
        };
        report.write()?;
        outln!("report: {}", dir.join("index.html").display());
    }
    code(if result.goal_in_truth {
        exit::SUCCESS
    } else {
        exit::INVALID
    })
}

/// The run's log, step by step: the estimate and the action, the world's events at the step
/// they happened, the estimated graph whenever it changes, and once a note when the world's
/// object is not the one the action names but an identical one.
fn log_lines(records: &[&StepRecord], events: &[String]) -> Vec<String> {
    // The world logs one event per executed action, and one per arrival, which names the
    // observation it came before.
    let mut actions = events.iter().filter(|e| !e.starts_with("observation "));
    let arrivals: Vec<&String> = events
        .iter()
        .filter(|e| e.starts_with("observation "))
        .collect();
    let mut lines = Vec::new();
    let mut previous: Option<&str> = None;
    let mut swap_noted = false;
    for record in records {
        let prefix = format!("observation {}:", record.step);
        for arrival in arrivals.iter().filter(|e| e.starts_with(&prefix)) {
            lines.push(format!("  world: {arrival}"));
        }
        if previous != Some(record.estimate.as_str()) {
            let graph = record.estimate.as_str();
            lines.push(format!(
                "step {}: estimated graph {}",
                record.step,
                graph.strip_suffix(" | absent: ").unwrap_or(graph)
            ));
            previous = Some(&record.estimate);
        }
        lines.push(format!(
            "step {}: estimate p = {:.3}{} ({} iterations, {:.2} s){} → {}{}",
            record.step,
            record.probability,
            if record.converged {
                ""
            } else {
                ", not converged"
            },
            record.iterations,
            record.estimation_seconds,
            if record.replanned {
                " — the world departed from the plan: replanned"
            } else {
                ""
            },
            record.action.as_deref().unwrap_or("(goal holds)"),
            match record.action_succeeded {
                Some(false) => " ✗ (failed)",
                _ => "",
            }
        ));
        let Some(action) = &record.action else {
            continue;
        };
        let Some(event) = actions.next() else {
            continue;
        };
        lines.push(format!("  world: {event}"));
        if let (false, Some(named), Some(moved)) =
            (swap_noted, action_object(action), event_object(event))
        {
            if named != moved {
                lines.push(format!(
                    "  note: the world's `{moved}` is what the estimate calls `{named}`: identical objects are told apart only by where they stand, so their names may swap; the goal counts them as interchangeable"
                ));
                swap_noted = true;
            }
        }
    }
    lines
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

fn print_summary(result: &TrialResult) {
    let outcome = &result.outcome;
    outln!("{}", outcome.message);
    outln!(
        "goal in the ground truth: {}; {} actions ({} at least), {} replans; {:.2} s ({:.2} s estimating, {:.3} s planning)",
        if result.goal_in_truth { "reached" } else { "NOT reached" },
        outcome.actions,
        result.fewest_actions.map_or("?".into(), |n| n.to_string()),
        outcome.replans,
        result.seconds,
        outcome.estimation_seconds,
        outcome.planning_seconds
    );
}
