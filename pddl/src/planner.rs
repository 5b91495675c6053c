//! Planning from Rust in a few lines: ground, build the heuristic, search, return an IPC plan.
//!
//! ```
//! use apf_pddl::planner::{solve, Options};
//! use apf_pddl::{parse_domain, parse_problem, search::Outcome};
//!
//! let domain = parse_domain(include_str!("../../domains/blocks.pddl")).unwrap();
//! let problem = parse_problem(include_str!("../../problems/blocks/reverse-stack.pddl")).unwrap();
//! let solution = solve(&domain, &problem, &Options::default()).unwrap();
//! assert_eq!(solution.outcome, Outcome::Solved);
//! assert_eq!(solution.plan.steps.len(), 4); // unstack, put-down, pick-up, stack
//! ```

use crate::ast::{Domain, Problem};
use crate::deadline::Clock;
use crate::ground::{ground_with, GroundError, GroundStats};
use crate::heuristics::ff::Ff;
use crate::heuristics::lmcount::LmCount;
use crate::heuristics::{HeuristicError, HeuristicKind};
use crate::kinds::named_kinds;
use crate::plan::{Cost, Plan, PlanStep};
use crate::search::{
    search, search_alternating, Limits, Outcome, SearchKind, SearchResult, Statistics,
};
use crate::task::Task;
use std::time::{Duration, Instant};

named_kinds! {
    /// A whole configuration by one name, as Fast Downward's `--alias`.
    pub enum Alias ("alias") {
        /// LAMA's first iteration.
        LamaFirst => "lama-first", "lazy greedy search, h_FF and landmark count (RHW) in alternation, unit costs, preferred operators of h_FF, boosting (Fast Downward's alias)";
    }
}

/// How to plan.
#[derive(Clone, Debug)]
pub struct Options {
    /// A named configuration; when given, `search`, `heuristic` and `weight` are ignored.
    pub alias: Option<Alias>,
    /// The search engine.
    pub search: SearchKind,
    /// The heuristic; `None` picks LM-cut, or h_max where the task has conditional effects or
    /// derived predicates (which LM-cut refuses).
    pub heuristic: Option<HeuristicKind>,
    /// Weighted A*'s weight.
    pub weight: u64,
    /// Time limit from the call, by `clock`, over every phase (grounding, heuristic, search).
    pub time_limit: Option<Duration>,
    /// Which clock the time limit counts: wall-clock time (the default) or CPU time, as Fast
    /// Downward's driver counts it.
    pub clock: Clock,
    /// Resident memory limit in MiB.
    pub memory_limit_mib: Option<u64>,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            alias: None,
            search: SearchKind::AStar,
            heuristic: None,
            weight: 1,
            time_limit: None,
            clock: Clock::Wall,
            memory_limit_mib: None,
        }
    }
}

/// Why planning could not start.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum PlannerError {
    /// The task could not be grounded.
    #[error(transparent)]
    Ground(#[from] GroundError),
    /// The heuristic does not apply to the task.
    #[error(transparent)]
    Heuristic(#[from] HeuristicError),
}

/// What planning produced.
#[derive(Clone, Debug)]
pub struct Solution {
    /// How the search ended.
    pub outcome: Outcome,
    /// The plan (empty unless solved).
    pub plan: Plan,
    /// Its cost, as the IPC cost line states it.
    pub cost: Cost,
    /// The heuristic that was used (the first, under an alias).
    pub heuristic: HeuristicKind,
    /// The alias that was used.
    pub alias: Option<Alias>,
    /// Grounded task sizes.
    pub ground: GroundStats,
    /// Seconds spent grounding.
    pub grounding_time: f64,
    /// Search counters.
    pub statistics: Statistics,
    /// The grounded task.
    pub task: Task,
}

/// Plans for `problem` of `domain`.
pub fn solve(
    domain: &Domain,
    problem: &Problem,
    options: &Options,
) -> Result<Solution, PlannerError> {
    let mut limits = Limits {
        time: options.time_limit,
        clock: options.clock,
        memory_mib: options.memory_limit_mib,
        ..Limits::default()
    };
    solve_with(domain, problem, options, &mut limits)
}

/// [`solve`] with caller-provided limits (a start instant, a progress callback). The time
/// limit holds in every phase: a limit reached while grounding or building the heuristic
/// ends with [`Outcome::OutOfTime`], as one reached while searching does.
pub fn solve_with(
    domain: &Domain,
    problem: &Problem,
    options: &Options,
    limits: &mut Limits<'_>,
) -> Result<Solution, PlannerError> {
    let start = Instant::now();
    let deadline = limits.deadline();
    let out_of_time = |grounding_time: f64, task: Task| Solution {
        outcome: Outcome::OutOfTime,
        plan: Plan { steps: Vec::new() },
        cost: Cost::Unit(0),
        heuristic: options.heuristic.unwrap_or(HeuristicKind::LmCut),
        alias: options.alias,
        ground: GroundStats::default(),
        grounding_time,
        statistics: Statistics::default(),
        task,
    };
    let grounded = match ground_with(domain, problem, &deadline) {
        Ok(grounded) => grounded,
        Err(GroundError::OutOfTime(_)) => {
            return Ok(out_of_time(start.elapsed().as_secs_f64(), Task::default()))
        }
        Err(error) => return Err(error.into()),
    };
    let grounding_time = start.elapsed().as_secs_f64();
    let task = grounded.task;
    let heuristic_kind =
        match options.alias {
            Some(Alias::LamaFirst) => HeuristicKind::Ff,
            None => options.heuristic.unwrap_or(
                if task.has_conditional_effects() || task.has_axioms() {
                    HeuristicKind::HMax
                } else {
                    HeuristicKind::LmCut
                },
            ),
        };
    let result = if grounded.goal_unreachable {
        SearchResult {
            outcome: Outcome::Unsolvable,
            plan: Vec::new(),
            cost: 0,
            statistics: Statistics::default(),
        }
    } else {
        match run(&task, options, heuristic_kind, &deadline, limits)? {
            Some(result) => result,
            None => {
                return Ok(Solution {
                    ground: grounded.stats,
                    ..out_of_time(grounding_time, task)
                })
            }
        }
    };
    let steps: Vec<PlanStep> = result
        .plan
        .iter()
        .map(|op| &task.operators[op.index()])
        .filter(|op| !op.artificial)
        .map(|op| step_of(&op.name))
        .collect();
    let cost = if task.unit_cost {
        Cost::Unit(steps.len())
    } else {
        Cost::General(result.cost as f64)
    };
    Ok(Solution {
        outcome: result.outcome,
        plan: Plan { steps },
        cost,
        heuristic: heuristic_kind,
        alias: options.alias,
        ground: grounded.stats,
        grounding_time,
        statistics: result.statistics,
        task,
    })
}

/// Builds the evaluators and searches; `None` when the time limit ran out while building them.
fn run(
    task: &Task,
    options: &Options,
    heuristic_kind: HeuristicKind,
    deadline: &crate::deadline::Deadline,
    limits: &mut Limits<'_>,
) -> Result<Option<SearchResult>, PlannerError> {
    match options.alias {
        Some(Alias::LamaFirst) => {
            let mut ff = Ff::with_costs(task, true);
            let mut landmarks = LmCount::new(task, false);
            if deadline.expired() {
                return Ok(None);
            }
            Ok(Some(search_alternating(
                task,
                &mut [&mut ff, &mut landmarks],
                limits,
            )))
        }
        None => {
            let mut heuristic = heuristic_kind.build(task)?;
            if deadline.expired() {
                return Ok(None);
            }
            Ok(Some(search(
                task,
                options.search,
                heuristic.as_mut(),
                options.weight,
                limits,
            )))
        }
    }
}

/// A plan step from an operator name `(action arg ...)`.
fn step_of(name: &str) -> PlanStep {
    let mut words = name
        .trim_matches(|c| c == '(' || c == ')')
        .split_whitespace();
    let action = crate::ast::Name::new(words.next().unwrap_or_default());
    PlanStep::new(action, words.map(crate::ast::Name::new).collect())
}
