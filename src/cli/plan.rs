//! `apf plan [DOMAIN] PROBLEM`: ground, search, print an IPC plan (stdout) and statistics
//! (stderr).

use super::error::{code, CliError, CliResult};
use super::input::load_task;
use super::output::{errln, out};
use apf::atomic_write::write_atomic;
use apf_pddl::deadline::{Clock, Deadline};
use apf_pddl::heuristics::HeuristicKind;
use apf_pddl::plan::write_plan;
use apf_pddl::planner::{solve_with, Alias, Options, PlannerError};
use apf_pddl::search::{Limits, Outcome, Progress, SearchKind};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// What `apf plan` takes.
#[derive(clap::Args)]
pub struct Request {
    /// The domain file and the problem file; given the problem alone, the domain beside it,
    /// found as Fast Downward's driver finds it (`domain.pddl`, `PROBLEM-domain.pddl`,
    /// `domain_PROBLEM`, ...).
    #[arg(num_args = 1..=2, required = true, value_name = "[DOMAIN] PROBLEM")]
    pub files: Vec<PathBuf>,
    /// A whole configuration, as Fast Downward's `--alias`: lama-first. Overrides --search,
    /// --heuristic and --weight.
    #[arg(long)]
    pub alias: Option<Alias>,
    /// Search engine: astar, wastar, gbfs, lazy-gbfs, bfs.
    #[arg(long, default_value = "astar")]
    pub search: SearchKind,
    /// Heuristic: lmcut, lmcp-uniform, lmcp-optimal (admissible landmark cost partitionings),
    /// lmcount, hmax, hadd, ff, goal-count, blind [default: lmcut, or hmax for tasks with
    /// conditional effects].
    #[arg(long)]
    pub heuristic: Option<HeuristicKind>,
    /// Weight of weighted A*.
    #[arg(long, default_value_t = 5)]
    pub weight: u64,
    /// Wall-clock limit, grounding included: seconds, or with Fast Downward's suffixes `30s`,
    /// `30m`, `1h`.
    #[arg(long, value_name = "SECS", value_parser = super::values::time_limit, allow_hyphen_values = true)]
    pub time_limit: Option<Duration>,
    /// Which clock the time limit counts: wall, or cpu (the process's CPU time, as Fast
    /// Downward's driver counts it).
    #[arg(long, default_value = "wall", value_name = "wall|cpu")]
    pub clock: Clock,
    /// Resident memory limit: MiB, or with Fast Downward's suffixes `500M`, `4G`.
    #[arg(long, value_name = "MB", value_parser = super::values::memory_limit, allow_hyphen_values = true)]
    pub memory_limit: Option<u64>,
    /// Also write the plan to this file.
    #[arg(long, value_name = "PATH")]
    pub plan_file: Option<PathBuf>,
    /// Write statistics as JSON to this file.
    #[arg(long, value_name = "PATH")]
    pub stats_json: Option<PathBuf>,
}

/// Runs the subcommand; returns the exit code (Fast Downward's: 0, 11, 12, 22, 23; 31 bad input;
/// 34 unsupported).
pub fn run(request: &Request) -> CliResult {
    let start = Instant::now();
    if let Some(mib) = request.memory_limit {
        super::memory::set_limit(mib);
    }
    let time_limit = request.time_limit;
    // Parsing does not poll the limit: past it by a quarter second, this thread ends the run
    // with Fast Downward's out-of-time code. It is stopped once planning has returned.
    let watchdog = Deadline::new(request.clock, start, time_limit).watchdog(
        Duration::from_millis(250),
        || {
            errln!("time limit reached");
            std::process::exit(i32::from(Outcome::OutOfTime.exit_code()));
        },
    );
    let (domain_path, problem_path) = match request.files.as_slice() {
        [domain, problem] => (domain.clone(), problem.clone()),
        [problem] => {
            let domain = find_domain(problem).ok_or_else(|| {
                CliError::Usage(format!(
                    "no domain given, and no domain file beside {} (domain.pddl, ...)",
                    problem.display()
                ))
            })?;
            (domain, problem.clone())
        }
        _ => return Err(CliError::Usage("give [DOMAIN] PROBLEM".into())),
    };
    let (domain, problem) = load_task(&domain_path, &problem_path)?;
    let options = Options {
        alias: request.alias,
        search: request.search,
        heuristic: request.heuristic,
        weight: request.weight,
        time_limit,
        clock: request.clock,
        memory_limit_mib: request.memory_limit,
    };
    let mut report = |progress: &Progress| {
        errln!(
            "[t={:.1}s] f = {}, {} expanded, {} evaluated",
            progress.elapsed,
            progress.bound,
            progress.expanded,
            progress.evaluated
        );
    };
    let mut limits = Limits {
        time: options.time_limit,
        clock: options.clock,
        start,
        memory_mib: options.memory_limit_mib,
        progress: Some(&mut report),
        progress_interval: Duration::from_secs(5),
    };
    let planned = solve_with(&domain, &problem, &options, &mut limits);
    drop(watchdog);
    let solution = planned.map_err(|error| match error {
        PlannerError::Ground(apf_pddl::ground::GroundError::Unsupported(_))
        | PlannerError::Heuristic(_) => CliError::Unsupported(error.to_string()),
        PlannerError::Ground(_) => CliError::Input(error.to_string()),
    })?;
    let statistics = &solution.statistics;
    errln!(
        "grounding: {} facts, {} operators ({} schemas, {} reachable atoms) in {:.3} s",
        solution.ground.facts,
        solution.ground.operators,
        solution.ground.schemas,
        solution.ground.reachable_atoms,
        solution.grounding_time
    );
    match request.alias {
        Some(alias) => errln!("search: {alias}"),
        None => match statistics.initial_h {
            Some(h) => errln!(
                "search: {} with {}, initial h {h}",
                request.search,
                solution.heuristic
            ),
            None => errln!("search: {} with {}", request.search, solution.heuristic),
        },
    }
    errln!(
        "expanded {}, generated {}, evaluated {}, reopened {}, dead ends {}, states {}",
        statistics.expanded,
        statistics.generated,
        statistics.evaluated,
        statistics.reopened,
        statistics.dead_ends,
        statistics.registered
    );
    errln!(
        "search time {:.3} s, total time {:.3} s, peak memory {} KiB",
        statistics.search_time,
        start.elapsed().as_secs_f64(),
        statistics
            .peak_memory_kib
            .map_or("unknown".to_string(), |kib| kib.to_string())
    );
    let outcome = solution.outcome;
    match outcome {
        Outcome::Solved => {
            let text = write_plan(&solution.plan, solution.cost);
            out!("{text}");
            errln!(
                "solution found: {} steps, cost {}",
                solution.plan.steps.len(),
                solution.cost
            );
            if let Some(path) = &request.plan_file {
                write_atomic(path, text.as_bytes()).map_err(|error| {
                    CliError::Output(format!(
                        "{}: cannot write the plan: {error}",
                        path.display()
                    ))
                })?;
            }
        }
        Outcome::Unsolvable => errln!("no plan exists: the reachable state space was exhausted"),
        Outcome::Incomplete => errln!("search ended without a plan (incomplete search)"),
        Outcome::OutOfTime => errln!("time limit reached"),
        Outcome::OutOfMemory => errln!("memory limit reached"),
    }
    if let Some(path) = &request.stats_json {
        write_stats(path, request, &solution, start)?;
    }
    code(outcome.exit_code())
}

fn write_stats(
    path: &Path,
    request: &Request,
    solution: &apf_pddl::planner::Solution,
    start: Instant,
) -> Result<(), CliError> {
    let stats = serde_json::json!({
        "search": request.alias.map_or(request.search.name(), Alias::name),
        "heuristic": solution.heuristic.name(),
        "outcome": solution.outcome,
        "exit_code": solution.outcome.exit_code(),
        "plan_length": solution.plan.steps.len(),
        "plan_cost": match solution.cost {
            apf_pddl::plan::Cost::Unit(steps) => steps as f64,
            apf_pddl::plan::Cost::General(cost) => cost,
        },
        "grounding": solution.ground,
        "grounding_time": solution.grounding_time,
        "search_statistics": solution.statistics,
        "total_time": start.elapsed().as_secs_f64(),
    });
    let text = serde_json::to_string_pretty(&stats).map_err(CliError::output)?;
    write_atomic(path, (text + "\n").as_bytes())
        .map_err(|error| CliError::Output(format!("{}: cannot write: {error}", path.display())))
}

/// The domain file Fast Downward's driver pairs with `problem`, in its order of preference.
fn find_domain(problem: &Path) -> Option<PathBuf> {
    let folder = problem.parent().unwrap_or(Path::new("."));
    let name = problem.file_name()?.to_str()?;
    let (stem, extension) = name.rsplit_once('.').unwrap_or((name, ""));
    let extension = if extension.is_empty() {
        String::new()
    } else {
        format!(".{extension}")
    };
    let prefix: String = name.chars().take(3).collect();
    [
        "domain.pddl".to_string(),
        format!("{stem}-domain{extension}"),
        format!("{prefix}-domain.pddl"),
        format!("domain_{name}"),
        format!("domain-{name}"),
    ]
    .into_iter()
    .map(|candidate| folder.join(candidate))
    .find(|candidate| candidate.is_file() && candidate != problem)
}
