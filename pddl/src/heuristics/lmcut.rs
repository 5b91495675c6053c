//! LM-cut (Helmert & Domshlak 2009): admissible, and the standard heuristic for optimal planning.
//!
//! Repeat until the goal's h_max is 0: compute h_max under the current operator costs; let each
//! operator's precondition choice function pick its costliest precondition; the goal zone is
//! what reaches the goal through zero-cost operators; the cut is the operators leading into the
//! zone from what the state reaches without entering it. The cut is a disjunctive action
//! landmark: add its cheapest cost to h and subtract that from every operator in it.
//! An artificial goal operator (precondition: the goal) and an artificial initial fact (the
//! precondition of operators that have none, as in Fast Downward) make the goal and
//! precondition-free operators uniform.
//! Like Fast Downward's, it refuses conditional effects and axioms.
//!
//! As in Fast Downward's `lm_cut_landmarks.cc`, h_max is computed once per state and then
//! updated incrementally after each cut: only the cut's effects and what they support get
//! cheaper, so a Dijkstra run from them alone restores h_max. The cut is also Fast Downward's:
//! an operator with an effect in the goal zone is in the cut and its other effects are not
//! explored further. When the goal zone is marked, a zero-cost operator whose costliest
//! preconditions include one already in the zone is followed to that one (Fast Downward's
//! `goal_zone_detection`): the zone stays small, and on depot and elevators A* expands a third
//! to two thirds of the states it did without.
//!
//! The cut's operators are those entering the zone whose supporter the state reaches outside
//! it. Fast Downward searches forward from the state for them every round, and on logistics
//! and gripper that search was most of LM-cut's time. Here each such supporter is first
//! followed back along the operators that gave it its h_max to a fact known reached; where
//! that chain is blocked, a search back over its achievers decides it (an unreachable fact has
//! only unreachable ancestors, so the search back stays among them). Only where that runs
//! past a budget of one look per operator is the forward search made. The cut is the same set:
//! the recomputing oracle always searches forward.
//!
//! LM-cut's value depends on how ties between equally costly preconditions are broken. Here
//! the choice function is canonical — the costliest precondition, the highest fact id (the
//! last in the operator's sorted list) among equals — so the incremental update and
//! [`LmCut::evaluate_recomputing`] (h_max recomputed from scratch after every cut, kept as the
//! tests' oracle) give equal values. Evaluating allocates nothing; the first exploration of a
//! state tracks supporters as preconditions are reached instead of reading every operator's
//! preconditions again.

use super::lists::{for_each_true, Lists};
use super::queue::MonotoneQueue;
use super::{Heuristic, HeuristicError};
use crate::task::Task;

const INFINITE: u64 = u64::MAX;
const NONE: u32 = u32::MAX;

/// Where a fact lies relative to the current round's cut.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Zone {
    Unmarked,
    /// Reaches the goal through zero-cost operators.
    Goal,
    /// Reached from the state without entering the goal zone.
    BeforeGoal,
}

/// The relaxed task, fixed once built.
struct Relaxed {
    precondition: Lists,
    effect: Lists,
    /// For each fact, the operators it is a precondition of.
    precondition_of: Lists,
    /// For each fact, the operators that add it.
    achievers: Lists,
    base_cost: Vec<u64>,
    /// Each operator's number of preconditions.
    precondition_count: Vec<u32>,
    init_fact: u32,
    goal_fact: u32,
    task_facts: usize,
}

/// One operator's state in the current evaluation.
#[derive(Clone, Copy, Default)]
struct OpScratch {
    /// The cost left after this evaluation's cuts.
    cost: u64,
    /// The h_max of `supporter`.
    supporter_cost: u64,
    /// The costliest precondition (`NONE` where the state does not reach the operator).
    supporter: u32,
    /// Preconditions not yet reached, in the first exploration.
    unsatisfied: u32,
}

/// See the [module](self).
pub struct LmCut {
    relaxed: Relaxed,
    /// Scratch space, per operator: what the explorations read together, side by side.
    ops: Vec<OpScratch>,
    /// The supporters the goal zone's marking replaced this round, to put back after the cut.
    replaced: Vec<(u32, u32)>,
    /// Per operator, the last round in which it had an effect in the goal zone.
    into_zone: Vec<u32>,
    /// This evaluation round's number, for `into_zone`.
    round: u32,
    /// The operators with an effect in the goal zone, this round.
    entering: Vec<u32>,
    /// Per fact, the operators it supports: the cut's search and the incremental update walk
    /// these instead of every operator a fact is a precondition of.
    supported: SupportLists,
    // Per fact.
    hmax: Vec<u64>,
    /// The operator that gave the fact its h_max (`NONE` for the state's facts).
    reached_by: Vec<u32>,
    /// What the cut's search knows of the fact this round: reachable from the state outside the
    /// goal zone (`proven`), not shown so by following h_max back (`proven + 1`), unreachable
    /// (`proven + 2`), seen by the search back now under way (`proven + 3`); anything else is
    /// unknown.
    proof: Vec<u32>,
    proven: u32,
    zone: Vec<Zone>,
    queue: MonotoneQueue,
    stack: Vec<u32>,
    /// The facts [`Self::prove_reachable`] follows.
    chain: Vec<u32>,
    cut: Vec<u32>,
}

impl LmCut {
    /// The heuristic for `task`; refuses conditional effects and axioms.
    pub fn new(task: &Task) -> Result<Self, HeuristicError> {
        if task.has_conditional_effects() {
            return Err(HeuristicError::ConditionalEffects);
        }
        if task.has_axioms() {
            return Err(HeuristicError::Axioms);
        }
        let facts = task.facts.len();
        let init_fact = facts as u32;
        let goal_fact = facts as u32 + 1;
        let mut preconditions: Vec<Vec<u32>> = Vec::with_capacity(task.operators.len() + 1);
        let mut effects: Vec<Vec<u32>> = Vec::with_capacity(task.operators.len() + 1);
        let mut base_cost = Vec::with_capacity(task.operators.len() + 1);
        for op in &task.operators {
            preconditions.push(with_init_fact(
                op.precondition.iter().map(|f| f.0),
                init_fact,
            ));
            effects.push(op.add.iter().map(|f| f.0).collect());
            base_cost.push(op.cost);
        }
        preconditions.push(with_init_fact(task.goal.iter().map(|f| f.0), init_fact));
        effects.push(vec![goal_fact]);
        base_cost.push(0);
        let precondition = Lists::from_rows(preconditions.iter().map(Vec::as_slice));
        let effect = Lists::from_rows(effects.iter().map(Vec::as_slice));
        let all_facts = facts + 2;
        let count = base_cost.len();
        Ok(LmCut {
            relaxed: Relaxed {
                precondition_of: precondition.inverse(all_facts),
                precondition_count: preconditions.iter().map(|p| p.len() as u32).collect(),
                achievers: effect.inverse(all_facts),
                precondition,
                effect,
                base_cost,
                init_fact,
                goal_fact,
                task_facts: facts,
            },
            ops: vec![OpScratch::default(); count],
            replaced: Vec::new(),
            into_zone: vec![0; count],
            round: 0,
            entering: Vec::new(),
            supported: SupportLists::new(all_facts, count),
            hmax: vec![INFINITE; all_facts],
            reached_by: vec![NONE; all_facts],
            proof: vec![0; all_facts],
            proven: 0,
            zone: vec![Zone::Unmarked; all_facts],
            queue: MonotoneQueue::default(),
            stack: Vec::new(),
            chain: Vec::new(),
            cut: Vec::new(),
        })
    }

    /// LM-cut with h_max recomputed from scratch after every cut and each cut found by a search
    /// from the state: slower, and the oracle the tests hold [`Heuristic::evaluate`] to.
    pub fn evaluate_recomputing(&mut self, state: &[u64]) -> Option<u64> {
        self.run(state, false)
    }

    fn run(&mut self, state: &[u64], incremental: bool) -> Option<u64> {
        for (op, &cost) in self.ops.iter_mut().zip(&self.relaxed.base_cost) {
            op.cost = cost;
        }
        self.first_exploration(state);
        let goal = self.relaxed.goal_fact as usize;
        if self.hmax[goal] == INFINITE {
            return None;
        }
        let mut total = 0u64;
        while self.hmax[goal] != 0 {
            self.mark_goal_zone();
            self.find_cut(state, incremental);
            for index in (0..self.replaced.len()).rev() {
                let (op, supporter) = self.replaced[index];
                self.set_supporter(op as usize, supporter);
            }
            let landmark = self
                .cut
                .iter()
                .map(|&op| self.ops[op as usize].cost)
                .min()
                .unwrap_or(0);
            self.zone.fill(Zone::Unmarked);
            if landmark == 0 {
                // Cannot happen with h_max > 0; refuse to loop forever if it does.
                debug_assert!(false, "an LM-cut cut of cost 0");
                break;
            }
            total += landmark;
            for &op in &self.cut {
                self.ops[op as usize].cost -= landmark;
            }
            if incremental {
                self.incremental_exploration();
            } else {
                self.first_exploration(state);
            }
        }
        Some(total)
    }

    /// Makes `fact` the supporter of reached operator `op`, in the support lists too.
    #[inline]
    fn set_supporter(&mut self, op: usize, fact: u32) {
        set_supporter(&mut self.ops[op], &mut self.supported, op, fact);
    }

    /// h_max from scratch under the current costs, with each reached operator's supporter.
    ///
    /// The supporter is tracked as preconditions are reached, as in Fast Downward, so no
    /// operator's preconditions are read twice: facts come out of the queue cheapest first, so
    /// the last precondition reached is a costliest one, and among those reached at that cost
    /// the highest id (the last in the sorted list) is kept — the choice function's rule.
    fn first_exploration(&mut self, state: &[u64]) {
        self.hmax.fill(INFINITE);
        self.queue.clear();
        for (op, &count) in self.ops.iter_mut().zip(&self.relaxed.precondition_count) {
            op.supporter = 0;
            op.supporter_cost = 0;
            op.unsatisfied = count;
        }
        let relaxed = &self.relaxed;
        let ops = &mut self.ops[..];
        let mut frontier = Frontier {
            hmax: &mut self.hmax,
            reached_by: &mut self.reached_by,
            queue: &mut self.queue,
        };
        for_each_true(state, relaxed.task_facts, |fact| {
            frontier.reach(fact, 0, NONE)
        });
        frontier.reach(relaxed.init_fact, 0, NONE);
        while let Some((cost, fact)) = frontier.queue.pop() {
            if cost > frontier.hmax[fact as usize] {
                continue;
            }
            for &op in relaxed.precondition_of.get(fact as usize) {
                let scratch = &mut ops[op as usize];
                // `cost` never falls below an earlier precondition's: it is a new maximum,
                // or ties it (then the higher id is kept). Written as selects: which
                // precondition comes out last is data the branch predictor cannot guess.
                let take = (cost > scratch.supporter_cost) | (fact > scratch.supporter);
                scratch.supporter = if take { fact } else { scratch.supporter };
                scratch.supporter_cost = cost;
                scratch.unsatisfied -= 1;
                if scratch.unsatisfied == 0 {
                    let reached = cost + scratch.cost;
                    for &effect in relaxed.effect.get(op as usize) {
                        frontier.reach(effect, reached, op);
                    }
                }
            }
        }
        // Operators the state does not reach have no supporter (their partial one is stale).
        self.supported.clear();
        for (op, scratch) in self.ops.iter_mut().enumerate() {
            if scratch.unsatisfied == 0 {
                self.supported.link(op as u32, scratch.supporter);
            } else {
                scratch.supporter = NONE;
            }
        }
    }

    /// Restores h_max after the cut's operators got cheaper: a Dijkstra run from their
    /// effects, re-choosing the supporter of each operator whose supporter got cheaper.
    fn incremental_exploration(&mut self) {
        self.queue.clear();
        let relaxed = &self.relaxed;
        let ops = &mut self.ops[..];
        let supported = &mut self.supported;
        let mut frontier = Frontier {
            hmax: &mut self.hmax,
            reached_by: &mut self.reached_by,
            queue: &mut self.queue,
        };
        for &op in &self.cut {
            let scratch = &ops[op as usize];
            let reached = scratch.supporter_cost + scratch.cost;
            for &effect in relaxed.effect.get(op as usize) {
                frontier.reach(effect, reached, op);
            }
        }
        while let Some((cost, fact)) = frontier.queue.pop() {
            if cost > frontier.hmax[fact as usize] {
                continue;
            }
            // Re-choosing moves `op` to another fact's list; `next` is read before that.
            let mut next = supported.first(fact);
            while next != NONE {
                let op = next as usize;
                next = supported.next(next);
                let before = ops[op].supporter_cost;
                if before <= cost {
                    continue;
                }
                let after = if relaxed.precondition_count[op] == 1 {
                    // Its one precondition stays its supporter, at the new cost.
                    cost
                } else {
                    let (best, best_cost) = costliest(relaxed.precondition.get(op), frontier.hmax);
                    set_supporter(&mut ops[op], supported, op, best);
                    best_cost
                };
                ops[op].supporter_cost = after;
                if after < before {
                    let reached = after + ops[op].cost;
                    for &effect in relaxed.effect.get(op) {
                        frontier.reach(effect, reached, op as u32);
                    }
                }
            }
        }
    }

    /// Marks the facts that reach the goal through zero-cost operators' supporters.
    ///
    /// A zero-cost operator's supporter here is [`zone_supporter`]'s, which keeps the zone
    /// small; the canonical supporters it replaces are put back once the cut is found, so the
    /// incremental update and the recomputation still agree.
    fn mark_goal_zone(&mut self) {
        let goal = self.relaxed.goal_fact;
        self.replaced.clear();
        self.entering.clear();
        self.next_round();
        self.zone[goal as usize] = Zone::Goal;
        self.stack.clear();
        self.stack.push(goal);
        let relaxed = &self.relaxed;
        let (ops, zone, stack) = (&mut self.ops[..], &mut self.zone[..], &mut self.stack);
        let (into_zone, round) = (&mut self.into_zone[..], self.round);
        while let Some(fact) = stack.pop() {
            for &op in relaxed.achievers.get(fact as usize) {
                let op = op as usize;
                if into_zone[op] != round {
                    into_zone[op] = round;
                    self.entering.push(op as u32);
                }
                let scratch = &ops[op];
                if scratch.cost != 0 || scratch.supporter == NONE {
                    continue;
                }
                let chosen =
                    zone_supporter(scratch, relaxed.precondition.get(op), &self.hmax, zone);
                if chosen != scratch.supporter {
                    self.replaced.push((op as u32, scratch.supporter));
                    set_supporter(&mut ops[op], &mut self.supported, op, chosen);
                }
                if zone[chosen as usize] != Zone::Goal {
                    zone[chosen as usize] = Zone::Goal;
                    stack.push(chosen);
                }
            }
        }
    }

    /// Starts a new round of `into_zone` and `proof` marks.
    fn next_round(&mut self) {
        if self.round == u32::MAX {
            self.into_zone.fill(0);
            self.round = 0;
        }
        self.round += 1;
        if self.proven >= u32::MAX - 4 {
            self.proof.fill(0);
            self.proven = 0;
        }
        self.proven += 4;
    }

    /// Whether the cut's search from the state reaches `fact` without entering the goal zone,
    /// decided without that search where it can be: first by following the operators that gave
    /// each fact its h_max back to a fact known reachable, then by a search back over every
    /// achiever's supporter. `None` where `budget` (achievers looked at) runs out first.
    fn reachable(&mut self, fact: u32, budget: &mut usize) -> Option<bool> {
        if self.zone[fact as usize] == Zone::BeforeGoal || self.proof[fact as usize] == self.proven
        {
            return Some(true);
        }
        if self.proof[fact as usize] == self.proven + 2 {
            return Some(false);
        }
        if self.follow_reached_by(fact) {
            return Some(true);
        }
        let reachable = self.search_back(fact, budget);
        // Facts seen on a search that found `fact` reachable, or ran out, are still unknown.
        let mark = if reachable == Some(false) {
            self.proven + 2
        } else {
            0
        };
        for &seen in &self.chain {
            self.proof[seen as usize] = mark;
        }
        if reachable == Some(true) {
            self.proof[fact as usize] = self.proven;
        }
        reachable
    }

    /// Follows `fact`'s h_max back to a fact known reachable, through operators outside the
    /// cut and supporters outside the zone; marks the facts on the way reachable if it gets
    /// there.
    fn follow_reached_by(&mut self, fact: u32) -> bool {
        let given_up = self.proven + 1;
        self.chain.clear();
        let mut at = fact;
        let reachable = loop {
            match self.zone[at as usize] {
                Zone::BeforeGoal => break true,
                Zone::Goal => break false,
                Zone::Unmarked => {}
            }
            let proof = self.proof[at as usize];
            if proof == self.proven {
                break true;
            }
            if proof == given_up || proof == self.proven + 2 {
                break false;
            }
            self.proof[at as usize] = given_up;
            self.chain.push(at);
            let op = self.reached_by[at as usize];
            if op == NONE || self.into_zone[op as usize] == self.round {
                break false;
            }
            at = self.ops[op as usize].supporter;
            if at == NONE {
                break false;
            }
        };
        if reachable {
            for &on_chain in &self.chain {
                self.proof[on_chain as usize] = self.proven;
            }
        }
        reachable
    }

    /// Searches back from `fact` over the supporters of its achievers outside the cut: true
    /// at a fact known reachable, false once none is left (then every fact seen, left in
    /// `self.chain`, is unreachable too: a reachable one would reach `fact`).
    fn search_back(&mut self, fact: u32, budget: &mut usize) -> Option<bool> {
        let (unreachable, seen) = (self.proven + 2, self.proven + 3);
        self.chain.clear();
        self.chain.push(fact);
        self.proof[fact as usize] = seen;
        let mut index = 0;
        while index < self.chain.len() {
            let at = self.chain[index] as usize;
            index += 1;
            for slot in 0..self.relaxed.achievers.get(at).len() {
                if *budget == 0 {
                    return None;
                }
                *budget -= 1;
                let op = self.relaxed.achievers.get(at)[slot] as usize;
                let supporter = self.ops[op].supporter;
                if supporter == NONE || self.into_zone[op] == self.round {
                    continue;
                }
                let proof = self.proof[supporter as usize];
                match self.zone[supporter as usize] {
                    Zone::BeforeGoal => return Some(true),
                    Zone::Goal => continue,
                    Zone::Unmarked if proof == self.proven => return Some(true),
                    Zone::Unmarked if proof == seen || proof == unreachable => continue,
                    Zone::Unmarked => {
                        self.proof[supporter as usize] = seen;
                        self.chain.push(supporter);
                    }
                }
            }
        }
        Some(false)
    }

    /// The operators whose supporter the state reaches outside the goal zone and that have an
    /// effect inside it, into `self.cut`.
    ///
    /// Only operators entering the zone from a supporter outside it can be in the cut, so
    /// [`Self::reachable`] decides for each of those whether its supporter is reached, without
    /// a search from the state. Only where it runs out of budget does a search from the state
    /// find the cut, and that stops once it has found every such operator. On logistics and
    /// gripper the search from the state was most of LM-cut's time.
    ///
    /// With `shortcut` false (the recomputing oracle) it always searches from the state, so the
    /// tests hold the shortcut to that search too.
    fn find_cut(&mut self, state: &[u64], shortcut: bool) {
        self.cut.clear();
        self.stack.clear();
        let (zone, stack) = (&mut self.zone, &mut self.stack);
        let mut start = |fact: u32| {
            zone[fact as usize] = Zone::BeforeGoal;
            stack.push(fact);
        };
        for_each_true(state, self.relaxed.task_facts, &mut start);
        start(self.relaxed.init_fact);
        let mut budget = self.ops.len();
        let mut candidates = 0;
        let mut decided = shortcut;
        for index in 0..self.entering.len() {
            let op = self.entering[index];
            let supporter = self.ops[op as usize].supporter;
            if supporter == NONE || self.zone[supporter as usize] == Zone::Goal {
                continue;
            }
            candidates += 1;
            if decided {
                match self.reachable(supporter, &mut budget) {
                    Some(true) => self.cut.push(op),
                    Some(false) => {}
                    None => decided = false,
                }
            }
        }
        if decided {
            return;
        }
        self.cut.clear();
        while let Some(fact) = self.stack.pop() {
            let mut next = self.supported.first(fact);
            while next != NONE {
                let op = next;
                next = self.supported.next(op);
                if self.into_zone[op as usize] == self.round {
                    self.cut.push(op);
                    if self.cut.len() == candidates {
                        return;
                    }
                    continue;
                }
                for &effect in self.relaxed.effect.get(op as usize) {
                    if self.zone[effect as usize] != Zone::BeforeGoal {
                        self.zone[effect as usize] = Zone::BeforeGoal;
                        self.stack.push(effect);
                    }
                }
            }
        }
    }
}

/// What an exploration updates as it reaches facts: their h_max, the operator that gave it,
/// the queue. Borrowed apart from the rest of [`LmCut`] so the hot loops keep it in registers.
struct Frontier<'a> {
    hmax: &'a mut [u64],
    reached_by: &'a mut [u32],
    queue: &'a mut MonotoneQueue,
}

impl Frontier<'_> {
    /// Lowers `fact`'s h_max to `cost`, reached by operator `op`, if that is cheaper.
    #[inline(always)]
    fn reach(&mut self, fact: u32, cost: u64, op: u32) {
        if cost < self.hmax[fact as usize] {
            self.hmax[fact as usize] = cost;
            self.reached_by[fact as usize] = op;
            self.queue.push(cost, fact);
        }
    }
}

/// The costliest of `preconditions` and its h_max, the last (highest id) among equals: the
/// choice function's rule (on depot p03 the last takes A* from 73,357 expansions with the first
/// to 12,074; Fast Downward's 7,543).
#[inline]
fn costliest(preconditions: &[u32], hmax: &[u64]) -> (u32, u64) {
    // Every list has a precondition (the initial fact where the task gives none) and any cost
    // is >= 0, so the first is taken. Selects, not branches: which of three preconditions is
    // costliest is a coin toss for the branch predictor.
    let mut best = NONE;
    let mut best_cost = 0;
    for &fact in preconditions {
        let cost = hmax[fact as usize];
        let take = cost >= best_cost;
        best = if take { fact } else { best };
        best_cost = if take { cost } else { best_cost };
    }
    (best, best_cost)
}

/// The supporter of zero-cost operator `op` (its `scratch`, its `preconditions`) while the goal
/// zone is marked: among its costliest preconditions, one already in the zone if there is one
/// (its current supporter first), else the canonical one. This is Fast Downward's
/// `goal_zone_detection`; on depot p03 it takes A* from 12,074 expansions to 4,038 (Fast
/// Downward's default: 7,543). Its `border_detection` (prefer a precondition no zero-cost
/// operator achieves) is left out: on elevators p04 it takes Fast Downward from 2,622
/// expansions to 7,107, and apf, with both rules, from 2,873 to 14,855.
#[inline]
fn zone_supporter(scratch: &OpScratch, preconditions: &[u32], hmax: &[u64], zone: &[Zone]) -> u32 {
    let current = scratch.supporter;
    let in_zone = |fact: u32| zone[fact as usize] == Zone::Goal;
    if in_zone(current) {
        return current;
    }
    let cost = scratch.supporter_cost;
    preconditions
        .iter()
        .copied()
        .find(|&fact| hmax[fact as usize] == cost && in_zone(fact))
        .unwrap_or(current)
}

/// Makes `fact` the supporter of reached operator `op` (its `scratch`), in `supported` too.
#[inline]
fn set_supporter(scratch: &mut OpScratch, supported: &mut SupportLists, op: usize, fact: u32) {
    let before = scratch.supporter;
    if before != fact {
        supported.unlink(op as u32, before);
        supported.link(op as u32, fact);
        scratch.supporter = fact;
    }
}

/// Per fact, the operators it supports, as doubly linked lists threaded through per-operator
/// arrays: moving an operator to another supporter is O(1), and nothing is allocated.
struct SupportLists {
    /// Per fact, the first operator it supports, or `NONE`.
    head: Vec<u32>,
    /// Per operator, the next and the previous operator with the same supporter, or `NONE`.
    next: Vec<u32>,
    previous: Vec<u32>,
}

impl SupportLists {
    fn new(facts: usize, operators: usize) -> Self {
        SupportLists {
            head: vec![NONE; facts],
            next: vec![NONE; operators],
            previous: vec![NONE; operators],
        }
    }

    /// Empties every list.
    fn clear(&mut self) {
        self.head.fill(NONE);
    }

    #[inline]
    fn first(&self, fact: u32) -> u32 {
        self.head[fact as usize]
    }

    #[inline]
    fn next(&self, op: u32) -> u32 {
        self.next[op as usize]
    }

    /// Puts `op`, in no list, first in `fact`'s.
    #[inline]
    fn link(&mut self, op: u32, fact: u32) {
        let first = self.head[fact as usize];
        self.next[op as usize] = first;
        self.previous[op as usize] = NONE;
        if first != NONE {
            self.previous[first as usize] = op;
        }
        self.head[fact as usize] = op;
    }

    /// Takes `op` out of `fact`'s list.
    #[inline]
    fn unlink(&mut self, op: u32, fact: u32) {
        let (next, previous) = (self.next[op as usize], self.previous[op as usize]);
        if previous == NONE {
            self.head[fact as usize] = next;
        } else {
            self.next[previous as usize] = next;
        }
        if next != NONE {
            self.previous[next as usize] = previous;
        }
    }
}

/// The precondition list, or the artificial initial fact alone where it is empty (as in Fast
/// Downward: on every operator it would make the initial fact a precondition of all of them,
/// and each exploration and each cut walk the whole operator set from it).
fn with_init_fact(precondition: impl Iterator<Item = u32>, init_fact: u32) -> Vec<u32> {
    let mut list: Vec<u32> = precondition.collect();
    if list.is_empty() {
        list.push(init_fact);
    }
    list
}

impl Heuristic for LmCut {
    fn evaluate(&mut self, state: &[u64]) -> Option<u64> {
        self.run(state, true)
    }

    fn is_admissible(&self) -> bool {
        true
    }
}
