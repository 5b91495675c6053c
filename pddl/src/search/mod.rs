//! Search engines, one file each, over a grounded `Task` (`crate::task`).
//!
//! | engine | what | optimal with an admissible heuristic |
//! |---|---|---|
//! | [`eager`] in A* order | A*: f = g + h, ties toward lower h, reopening | yes |
//! | [`eager`] in A* order with a weight | weighted A*: f = g + w·h | within a factor w |
//! | [`eager`] in greedy order | eager greedy best-first on h | no |
//! | [`lazy`] | lazy greedy best-first with preferred operators (Fast Downward's `lazy_greedy`) | no |
//! | [`bfs`] | breadth-first, no heuristic | in plan length |
//!
//! States are stored once in a [`registry::StateRegistry`], packed by the domain sizes of the
//! task's finite-domain variables ([`packing`]), and unpacked into one bit per fact to be
//! expanded; operators applicable in a state come from [`successors::Successors`], a decision
//! tree over those variables. Every engine honours [`Limits`]: a time
//! limit and a memory limit checked by the process itself, with Fast Downward's outcomes.

pub mod bfs;
pub mod eager;
pub mod lazy;
pub mod packing;
pub mod registry;
mod space;
pub mod successors;

use crate::deadline::{Clock, Deadline, Poll};
use crate::heuristics::Heuristic;
use crate::kinds::named_kinds;
use crate::task::{OperatorId, Task};
use eager::Order;
use serde::Serialize;
use std::time::{Duration, Instant};

/// How a search ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum Outcome {
    /// A plan was found.
    Solved,
    /// The reachable space was exhausted: no plan exists.
    Unsolvable,
    /// The search ended without a plan and without proof that none exists.
    Incomplete,
    /// The time limit ran out.
    OutOfTime,
    /// The memory limit was reached.
    OutOfMemory,
}

impl Outcome {
    /// Fast Downward's exit code for the outcome.
    pub fn exit_code(self) -> u8 {
        match self {
            Outcome::Solved => 0,
            Outcome::Unsolvable => 11,
            Outcome::Incomplete => 12,
            Outcome::OutOfMemory => 22,
            Outcome::OutOfTime => 23,
        }
    }
}

/// Counters of a search.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct Statistics {
    /// States expanded.
    pub expanded: u64,
    /// Successor states generated.
    pub generated: u64,
    /// Heuristic evaluations.
    pub evaluated: u64,
    /// Closed states reopened with a cheaper path.
    pub reopened: u64,
    /// States the heuristic proved dead ends.
    pub dead_ends: u64,
    /// Distinct states registered.
    pub registered: u64,
    /// Bytes one registered state takes, packed by its variables' domain sizes.
    pub bytes_per_state: u64,
    /// Seconds spent searching.
    pub search_time: f64,
    /// Peak resident memory of the process, in KiB, when known.
    pub peak_memory_kib: Option<u64>,
    /// The heuristic's value of the initial state, where the engine reports it (eager search):
    /// Fast Downward's "Initial heuristic value".
    pub initial_h: Option<u64>,
}

/// What a search returns.
#[derive(Clone, Debug)]
pub struct SearchResult {
    /// How it ended.
    pub outcome: Outcome,
    /// The plan when solved: operators in order.
    pub plan: Vec<OperatorId>,
    /// The plan's cost.
    pub cost: u64,
    /// Counters.
    pub statistics: Statistics,
}

/// What a progress report carries (every few seconds of a long search).
#[derive(Clone, Debug)]
pub struct Progress {
    /// The current f (A*) or best h (greedy) value.
    pub bound: u64,
    /// States expanded so far.
    pub expanded: u64,
    /// States evaluated so far.
    pub evaluated: u64,
    /// Seconds since the search started.
    pub elapsed: f64,
}

/// Resource limits and progress reporting of a search.
pub struct Limits<'a> {
    /// Time limit: wall-clock time counted from `start`, or the process's CPU time (see
    /// `clock`).
    pub time: Option<Duration>,
    /// Which clock `time` counts.
    pub clock: Clock,
    /// When the clock started (usually when the process started).
    pub start: Instant,
    /// Resident memory limit in MiB.
    pub memory_mib: Option<u64>,
    /// Called every [`Limits::progress_interval`].
    pub progress: Option<&'a mut dyn FnMut(&Progress)>,
    /// How often to report progress.
    pub progress_interval: Duration,
}

impl Default for Limits<'_> {
    fn default() -> Self {
        Limits {
            time: None,
            clock: Clock::Wall,
            start: Instant::now(),
            memory_mib: None,
            progress: None,
            progress_interval: Duration::from_secs(5),
        }
    }
}

impl Limits<'_> {
    /// The time limit as a deadline.
    pub fn deadline(&self) -> Deadline {
        Deadline::new(self.clock, self.start, self.time)
    }
}

/// Checks limits often enough to stop within milliseconds of the time limit, rarely enough
/// to cost nothing measurable: the clock every 16 expansions and every 16 heuristic
/// evaluations (one expansion may evaluate thousands of successors), memory every 256
/// expansions (reading `/proc` costs microseconds).
pub(crate) struct Watch<'l, 'a> {
    limits: &'l mut Limits<'a>,
    clock: Poll,
    counter: u32,
    last_progress: Instant,
    pub peak_kib: Option<u64>,
}

impl<'l, 'a> Watch<'l, 'a> {
    pub fn new(limits: &'l mut Limits<'a>) -> Self {
        Watch {
            last_progress: Instant::now(),
            clock: Poll::new(limits.deadline(), 16),
            limits,
            counter: 0,
            peak_kib: None,
        }
    }

    /// Call after each heuristic evaluation: whether the time limit has run out.
    pub fn evaluated(&self) -> bool {
        self.clock.tick().is_err()
    }

    /// Whether a poll has seen the time limit run out.
    pub fn out_of_time(&self) -> bool {
        self.clock.is_expired()
    }

    /// Call once per expansion: `Some(outcome)` when a limit is hit.
    pub fn check(&mut self, bound: u64, statistics: &Statistics) -> Option<Outcome> {
        if self.clock.tick().is_err() {
            return Some(Outcome::OutOfTime);
        }
        self.counter += 1;
        if self.counter % 256 != 0 {
            return None;
        }
        if let Some(limit) = self.limits.memory_mib {
            if let Some(resident) = resident_kib() {
                self.peak_kib = Some(self.peak_kib.unwrap_or(0).max(resident));
                if resident >= limit * 1024 {
                    return Some(Outcome::OutOfMemory);
                }
            }
        }
        if self.last_progress.elapsed() >= self.limits.progress_interval {
            self.last_progress = Instant::now();
            let progress = Progress {
                bound,
                expanded: statistics.expanded,
                evaluated: statistics.evaluated,
                elapsed: self.limits.start.elapsed().as_secs_f64(),
            };
            if let Some(report) = self.limits.progress.as_deref_mut() {
                report(&progress);
            }
        }
        None
    }
}

/// The process's resident memory in KiB (Linux `/proc`); `None` elsewhere.
pub fn resident_kib() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|line| line.starts_with("VmRSS:"))?;
    line.split_whitespace().nth(1)?.parse().ok()
}

/// The process's peak resident memory in KiB (Linux `/proc`); `None` elsewhere.
pub fn peak_resident_kib() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|line| line.starts_with("VmHWM:"))?;
    line.split_whitespace().nth(1)?.parse().ok()
}

named_kinds! {
    /// Which search engine to run, by the names the CLI takes.
    pub enum SearchKind ("search") {
        /// A*.
        AStar => "astar", "A*: f = g + h, reopening (optimal with an admissible heuristic)";
        /// Weighted A*.
        WeightedAStar => "wastar", "weighted A*: f = g + w·h";
        /// Eager greedy best-first search.
        Gbfs => "gbfs", "eager greedy best-first search on h";
        /// Lazy greedy best-first search with preferred operators.
        LazyGbfs => "lazy-gbfs", "lazy greedy best-first search with preferred operators";
        /// Breadth-first search.
        Bfs => "bfs", "breadth-first search, no heuristic";
    }
}

/// Runs the chosen engine. `weight` is used by weighted A* (and must be ≥ 1).
pub fn search(
    task: &Task,
    kind: SearchKind,
    heuristic: &mut dyn Heuristic,
    weight: u64,
    limits: &mut Limits<'_>,
) -> SearchResult {
    timed(|| match kind {
        SearchKind::AStar => eager::search(task, heuristic, Order::AStar { weight: 1 }, limits),
        SearchKind::WeightedAStar => {
            let weight = weight.max(1);
            eager::search(task, heuristic, Order::AStar { weight }, limits)
        }
        SearchKind::Gbfs => eager::search(task, heuristic, Order::Greedy, limits),
        SearchKind::LazyGbfs => lazy::search(task, &mut [heuristic], limits),
        SearchKind::Bfs => bfs::search(task, limits),
    })
}

/// Lazy greedy best-first search with several evaluators in alternation (see [`lazy`]), as
/// `lama-first` runs it.
pub fn search_alternating(
    task: &Task,
    evaluators: &mut [&mut dyn Heuristic],
    limits: &mut Limits<'_>,
) -> SearchResult {
    timed(|| lazy::search(task, evaluators, limits))
}

/// Runs `engine` and records its time and the process's peak memory.
fn timed(engine: impl FnOnce() -> SearchResult) -> SearchResult {
    let start = Instant::now();
    let mut result = engine();
    result.statistics.search_time = start.elapsed().as_secs_f64();
    result.statistics.peak_memory_kib = peak_resident_kib();
    result
}
