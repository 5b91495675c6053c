//! Admissible landmark heuristics by cost partitioning (Karpas & Domshlak 2009; Fast Downward's
//! `landmark_cost_partitioning`): each operator's cost is split among the landmarks it
//! achieves, a landmark is worth the least share any of its achievers gives it, and h is the
//! sum over the landmarks every plan from the state must still achieve.
//!
//! The landmarks are the RHW ones with the h^1 landmarks merged in
//! ([`LandmarkGraph::rhw_h1`], Fast Downward's `lm_merged([lm_rhw(), lm_hm(m=1)])`); which are still to be
//! achieved is the *future* set that [`lmstatus`](super::lmstatus) progresses along the
//! search's transitions, with goals and greedy-necessary orderings but without reasonable
//! orderings (they are not sound). A future landmark never holds in its state, so every plan
//! from it applies one of the landmark's achievers: its *first achievers* where the landmark is
//! not past (no path has reached it yet, so the plan reaches it for the first time), any
//! achiever where it is past and needed again. A future landmark without such achievers makes
//! the state a dead end. A landmark with a derived fact costs nothing (an axiom achieves it).
//!
//! - [`Partitioning::Uniform`]: each operator's cost split evenly among the future landmarks
//!   it achieves; an operator that is a future landmark's only achiever (an *action landmark*)
//!   counts its whole cost once and the landmarks it achieves drop out (Fast Downward's
//!   `cost_partitioning=uniform, alm=true`).
//! - [`Partitioning::Optimal`]: the best split, by linear programming: maximise the sum of the
//!   landmarks' costs `x_L ≥ 0` with, for each operator `o`, the sum of `x_L` over the future
//!   landmarks `o` achieves at most `cost(o)` (`cost_partitioning=optimal`). Solved with
//!   `microlp` (pure Rust); each `x_L` is bounded by its cheapest achiever's cost, so only
//!   operators achieving two or more future landmarks make rows. Never below the uniform value.
//!
//! Either partition's value depends only on which landmarks are future and which of those past,
//! so it is kept by that key, which many states of a search share.
//!
//! h is the partition's sum rounded up after taking off 0.01 (Fast Downward's epsilon), so
//! floating-point error cannot lift it past an integer h*. Without path information
//! ([`Heuristic::evaluate`]) the initial state gets its own sets, and any other state only the
//! goals that do not hold (what every path to it leaves to do).
//!
//! ```
//! use apf_pddl::heuristics::lmcp::{LmCostPartitioning, Partitioning};
//! use apf_pddl::heuristics::Heuristic;
//! use apf_pddl::task::{FactId, Operator, Task};
//! // From a, two goals b and c: `ab` (cost 2) and `ac` (cost 2) each add one, `abc`
//! // (cost 3) adds both. Uniform: b and c are worth min(2, 3/2) each, 3 in all; optimal: 3.
//! let ab = Operator::new("(ab)", vec![FactId(0)], vec![FactId(1)], vec![], 2);
//! let ac = Operator::new("(ac)", vec![FactId(0)], vec![FactId(2)], vec![], 2);
//! let abc = Operator::new("(abc)", vec![FactId(0)], vec![FactId(1), FactId(2)], vec![], 3);
//! let names = vec!["(a)".into(), "(b)".into(), "(c)".into()];
//! let goal = vec![FactId(1), FactId(2)];
//! let task = Task::new(names, vec![ab, ac, abc], vec![FactId(0)], goal).unwrap();
//! for partitioning in [Partitioning::Uniform, Partitioning::Optimal] {
//!     let mut h = LmCostPartitioning::new(&task, partitioning);
//!     assert_eq!(h.evaluate(&task.initial_state()), Some(3));
//! }
//! ```

use super::landmarks::LandmarkGraph;
use super::lmstatus::{bit, LandmarkStatus};
use super::Heuristic;
use crate::task::{Operator, OperatorId, State, StateId, Task};
use microlp::{ComparisonOp, OptimizationDirection, Problem};
use rustc_hash::FxHashMap;

/// Fast Downward's tolerance when it rounds a cost partition's sum up.
const EPSILON: f64 = 0.01;

/// Partition values kept before the table starts afresh (each a few hundred bytes).
const MAX_SOLVED: usize = 1 << 18;

/// How operator costs are split among landmarks (see the [module](self)).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Partitioning {
    /// Evenly, with action landmarks.
    Uniform,
    /// Optimally, by a linear program.
    Optimal,
}

/// See the [module](self).
pub struct LmCostPartitioning<'t> {
    landmarks: Landmarks<'t>,
    status: LandmarkStatus,
    initial: State,
    scratch: Scratch,
}

/// What a partition is computed from.
struct Landmarks<'t> {
    graph: LandmarkGraph,
    /// Landmarks with a derived fact: an axiom achieves them for free.
    free: Vec<bool>,
    operators: &'t [Operator],
    partitioning: Partitioning,
}

/// Per-evaluation space, kept between evaluations.
#[derive(Default)]
struct Scratch {
    /// The future landmarks that cost something, each with its relevant achievers.
    relevant: Vec<(u32, bool)>,
    /// Per operator, the relevant landmarks it achieves (uniform: how many).
    achieved: Vec<u32>,
    /// Per operator, whether it is an action landmark.
    action: Vec<bool>,
    /// Operators whose counters are set, to reset them.
    touched: Vec<u32>,
    /// Per operator, the LP columns of the landmarks it achieves.
    rows: Vec<Vec<usize>>,
    /// The relevant landmarks as a key: each landmark's id, doubled, plus 1 when past.
    key: Vec<u32>,
    /// Partition values by key.
    solved: FxHashMap<Box<[u32]>, f64>,
}

impl<'t> LmCostPartitioning<'t> {
    /// The heuristic over `task`'s RHW and h^1 landmarks ([`LandmarkGraph::rhw_h1`]), split
    /// by `partitioning`.
    pub fn new(task: &'t Task, partitioning: Partitioning) -> Self {
        Self::with_graph(task, LandmarkGraph::rhw_h1(task), partitioning)
    }

    /// The heuristic over the landmarks of `graph` (of `task`), split by `partitioning`.
    pub fn with_graph(task: &'t Task, graph: LandmarkGraph, partitioning: Partitioning) -> Self {
        let mut derived = vec![false; task.facts.len()];
        task.derived_facts()
            .iter()
            .for_each(|f| derived[f.index()] = true);
        let free = graph
            .landmarks
            .iter()
            .map(|l| l.facts.iter().any(|f| derived[f.index()]))
            .collect();
        let operators = task.operators.len();
        LmCostPartitioning {
            status: LandmarkStatus::new(&graph, false),
            landmarks: Landmarks {
                graph,
                free,
                operators: &task.operators,
                partitioning,
            },
            initial: task.initial_state(),
            scratch: Scratch {
                achieved: vec![0; operators],
                action: vec![false; operators],
                rows: vec![Vec::new(); operators],
                ..Scratch::default()
            },
        }
    }

    /// The landmarks it partitions costs among.
    pub fn graph(&self) -> &LandmarkGraph {
        &self.landmarks.graph
    }

    /// The operators to partition `landmark`'s cost over: its first achievers unless `past`.
    fn achievers(graph: &LandmarkGraph, landmark: u32, past: bool) -> &[OperatorId] {
        if past {
            &graph.achievers[landmark as usize]
        } else {
            &graph.first_achievers[landmark as usize]
        }
    }
}

/// h for a state with landmark sets `(past, future)`; `None` for a dead end.
fn value(
    landmarks: &Landmarks<'_>,
    scratch: &mut Scratch,
    (past, future): (&[u64], &[u64]),
) -> Option<u64> {
    let Landmarks {
        graph,
        free,
        operators,
        partitioning,
    } = landmarks;
    scratch.relevant.clear();
    for (landmark, &free) in free.iter().enumerate() {
        if free || !bit(future, landmark) {
            continue;
        }
        let past = bit(past, landmark);
        if LmCostPartitioning::achievers(graph, landmark as u32, past).is_empty() {
            return None;
        }
        scratch.relevant.push((landmark as u32, past));
    }
    // The partition depends on nothing but which landmarks are future and past.
    scratch.key.clear();
    let entries = scratch.relevant.iter();
    scratch
        .key
        .extend(entries.map(|&(l, past)| l << 1 | past as u32));
    let h = match scratch.solved.get(scratch.key.as_slice()) {
        Some(&h) => h,
        None => {
            let h = match partitioning {
                Partitioning::Uniform => uniform(graph, operators, scratch),
                Partitioning::Optimal => match optimal(graph, operators, scratch) {
                    Some(h) => h,
                    None => uniform(graph, operators, scratch),
                },
            };
            if scratch.solved.len() >= MAX_SOLVED {
                scratch.solved.clear();
            }
            scratch.solved.insert(scratch.key.as_slice().into(), h);
            h
        }
    };
    Some((h - EPSILON).ceil().max(0.0) as u64)
}

/// The uniform partition's sum over `scratch.relevant`.
fn uniform(graph: &LandmarkGraph, operators: &[Operator], scratch: &mut Scratch) -> f64 {
    let mut h = 0.0;
    let achievers = |&(landmark, past): &(u32, bool)| {
        LmCostPartitioning::achievers(graph, landmark, past)
            .iter()
            .map(|op| op.index())
    };
    for entry in &scratch.relevant {
        let mut ops = achievers(entry);
        if let (Some(op), None) = (ops.next(), ops.next()) {
            if !scratch.action[op] {
                scratch.action[op] = true;
                scratch.touched.push(op as u32);
                h += operators[op].cost as f64;
            }
            continue;
        }
        for op in achievers(entry) {
            if scratch.achieved[op] == 0 {
                scratch.touched.push(op as u32);
            }
            scratch.achieved[op] += 1;
        }
    }
    // Landmarks an action landmark achieves are paid for: their shares go back.
    let covered = |entry: &(u32, bool), action: &[bool]| achievers(entry).any(|op| action[op]);
    for entry in &scratch.relevant {
        if covered(entry, &scratch.action) && achievers(entry).nth(1).is_some() {
            achievers(entry).for_each(|op| scratch.achieved[op] -= 1);
        }
    }
    for entry in &scratch.relevant {
        if !covered(entry, &scratch.action) {
            h += achievers(entry)
                .map(|op| operators[op].cost as f64 / scratch.achieved[op] as f64)
                .fold(f64::INFINITY, f64::min);
        }
    }
    for &op in &scratch.touched {
        scratch.achieved[op as usize] = 0;
        scratch.action[op as usize] = false;
    }
    scratch.touched.clear();
    h
}

/// The optimal partition's sum over `scratch.relevant`, `None` when the LP solver fails.
fn optimal(graph: &LandmarkGraph, operators: &[Operator], scratch: &mut Scratch) -> Option<f64> {
    let mut problem = Problem::new(OptimizationDirection::Maximize);
    let mut columns = Vec::with_capacity(scratch.relevant.len());
    let mut bounded = 0.0;
    for (column, &(landmark, past)) in scratch.relevant.iter().enumerate() {
        let achievers = LmCostPartitioning::achievers(graph, landmark, past);
        let cheapest = achievers
            .iter()
            .map(|op| operators[op.index()].cost)
            .min()
            .unwrap_or(0) as f64;
        bounded += cheapest;
        columns.push(problem.add_var(1.0, (0.0, cheapest)));
        for op in achievers {
            let row = &mut scratch.rows[op.index()];
            if row.is_empty() {
                scratch.touched.push(op.0);
            }
            row.push(column);
        }
    }
    let mut constrained = false;
    for &op in &scratch.touched {
        let row = &scratch.rows[op as usize];
        if row.len() >= 2 {
            constrained = true;
            let terms: Vec<_> = row.iter().map(|&c| (columns[c], 1.0)).collect();
            let cost = operators[op as usize].cost as f64;
            problem.add_constraint(terms.as_slice(), ComparisonOp::Le, cost);
        }
    }
    for &op in &scratch.touched {
        scratch.rows[op as usize].clear();
    }
    scratch.touched.clear();
    if !constrained {
        return Some(bounded);
    }
    let solution = problem.solve().ok()?.into_solution().ok()?;
    Some(solution.objective())
}

impl Heuristic for LmCostPartitioning<'_> {
    fn evaluate(&mut self, state: &[u64]) -> Option<u64> {
        let sets = if state == self.initial.as_slice() {
            self.status.as_initial(&self.landmarks.graph, state)
        } else {
            self.status.on_any_path(&self.landmarks.graph, state)
        };
        value(&self.landmarks, &mut self.scratch, sets)
    }

    fn evaluate_state(&mut self, id: StateId, state: &[u64]) -> Option<u64> {
        let Some(sets) = self.status.of(id) else {
            return self.evaluate(state);
        };
        value(&self.landmarks, &mut self.scratch, sets)
    }

    fn notify_initial(&mut self, id: StateId, state: &[u64]) {
        let graph = &self.landmarks.graph;
        self.status.notify_initial(graph, id, state);
    }

    fn follows_transitions(&self) -> bool {
        true
    }

    fn notify_transition(
        &mut self,
        parent: StateId,
        _op: OperatorId,
        child: StateId,
        child_state: &[u64],
    ) {
        self.status
            .notify_transition(&self.landmarks.graph, parent, child, child_state);
    }

    fn is_admissible(&self) -> bool {
        true
    }
}
