//! The delete relaxation shared by h_max, h_add and h_FF: unary operators and a generalized
//! Dijkstra over them, as in Fast Downward's relaxation heuristics.

use super::lists::for_each_true;
use super::queue::MonotoneQueue;
use crate::task::{OperatorId, Task};

/// How the costs of an operator's preconditions combine.
#[derive(Clone, Copy, PartialEq, Eq)]
pub enum Combine {
    /// h_max
    Max,
    /// h_add
    Add,
}

/// One effect of an operator with its (relaxed) precondition.
pub struct Unary {
    /// Facts (by index) that must be reached first.
    pub precondition: Vec<usize>,
    /// The fact it reaches.
    pub effect: usize,
    /// The operator's cost (0 for an axiom).
    pub cost: u64,
    /// The operator it comes from; `None` for an axiom, which no plan contains.
    pub operator: Option<OperatorId>,
}

/// The relaxed task and the scratch space of one exploration.
pub struct Relaxation {
    unary: Vec<Unary>,
    /// For each fact, the unary operators it is a precondition of.
    precondition_of: Vec<Vec<u32>>,
    goal: Vec<usize>,
    /// Per fact: whether it is a goal not yet reached in the current exploration.
    goal_pending: Vec<bool>,
    cost: Vec<u64>,
    supporter: Vec<u32>,
    unsatisfied: Vec<u32>,
    accumulated: Vec<u64>,
    queue: MonotoneQueue,
}

const UNREACHED: u64 = u64::MAX;
const NO_SUPPORTER: u32 = u32::MAX;

impl Relaxation {
    pub fn new(task: &Task) -> Self {
        Self::with_costs(task, false)
    }

    /// The relaxation with every operator costing 1 when `unit` (Fast Downward's
    /// `adapt_costs(one)`), else its own cost.
    pub fn with_costs(task: &Task, unit: bool) -> Self {
        let mut unary = Vec::new();
        for (index, op) in task.operators.iter().enumerate() {
            let operator = OperatorId(index as u32);
            let cost = if unit { 1 } else { op.cost };
            let base: Vec<usize> = op.precondition.iter().map(|f| f.index()).collect();
            for &effect in &op.add {
                unary.push(Unary {
                    precondition: base.clone(),
                    effect: effect.index(),
                    cost,
                    operator: Some(operator),
                });
            }
            for conditional in &op.conditional {
                let mut precondition = base.clone();
                precondition.extend(conditional.condition.iter().map(|f| f.index()));
                precondition.sort_unstable();
                precondition.dedup();
                for &effect in &conditional.add {
                    unary.push(Unary {
                        precondition: precondition.clone(),
                        effect: effect.index(),
                        cost,
                        operator: Some(operator),
                    });
                }
            }
        }
        // Axioms are free operators from their positive conditions to their head, as in Fast
        // Downward's relaxation heuristics; negative conditions are ignored like every other.
        for axiom in &task.axioms {
            unary.push(Unary {
                precondition: axiom.condition.iter().map(|f| f.index()).collect(),
                effect: axiom.head.index(),
                cost: 0,
                operator: None,
            });
        }
        let facts = task.facts.len();
        let mut precondition_of = vec![Vec::new(); facts];
        for (index, op) in unary.iter().enumerate() {
            for &fact in &op.precondition {
                precondition_of[fact].push(index as u32);
            }
        }
        Relaxation {
            goal: task.goal.iter().map(|f| f.index()).collect(),
            goal_pending: vec![false; facts],
            cost: vec![UNREACHED; facts],
            supporter: vec![NO_SUPPORTER; facts],
            unsatisfied: vec![0; unary.len()],
            accumulated: vec![0; unary.len()],
            precondition_of,
            unary,
            queue: MonotoneQueue::default(),
        }
    }

    pub fn fact_count(&self) -> usize {
        self.cost.len()
    }

    pub fn goal_facts(&self) -> &[usize] {
        &self.goal
    }

    pub fn unary(&self, index: u32) -> &Unary {
        &self.unary[index as usize]
    }

    /// The fact's cost in the last exploration, `None` when unreached.
    pub fn cost(&self, fact: usize) -> Option<u64> {
        (self.cost[fact] != UNREACHED).then_some(self.cost[fact])
    }

    /// The unary operator that reached `fact` cheapest in the last exploration.
    pub fn supporter(&self, fact: usize) -> Option<u32> {
        (self.supporter[fact] != NO_SUPPORTER).then_some(self.supporter[fact])
    }

    fn reach(&mut self, fact: usize, cost: u64, supporter: u32) {
        if cost < self.cost[fact] {
            self.cost[fact] = cost;
            self.supporter[fact] = supporter;
            self.queue.push(cost, fact as u32);
        }
    }

    /// Explores from `state`; returns the goal's combined cost, `None` if a goal is unreachable.
    pub fn explore(&mut self, state: &[u64], combine: Combine) -> Option<u64> {
        self.cost.iter_mut().for_each(|c| *c = UNREACHED);
        self.supporter.iter_mut().for_each(|s| *s = NO_SUPPORTER);
        self.queue.clear();
        for (index, op) in self.unary.iter().enumerate() {
            self.unsatisfied[index] = op.precondition.len() as u32;
            self.accumulated[index] = 0;
        }
        let facts = self.cost.len();
        for_each_true(state, facts, |fact| {
            let fact = fact as usize;
            if 0 < self.cost[fact] {
                self.cost[fact] = 0;
                self.queue.push(0, fact as u32);
            }
        });
        for index in 0..self.unary.len() {
            if self.unary[index].precondition.is_empty() {
                let (effect, cost) = (self.unary[index].effect, self.unary[index].cost);
                self.reach(effect, cost, index as u32);
            }
        }
        let mut goals_left = self.goal.len();
        for &g in &self.goal {
            self.goal_pending[g] = true;
        }
        while let Some((cost, fact)) = self.queue.pop() {
            let fact = fact as usize;
            if cost > self.cost[fact] {
                continue;
            }
            if goals_left > 0 && self.goal_pending[fact] {
                self.goal_pending[fact] = false;
                goals_left -= 1;
                if goals_left == 0 && combine == Combine::Max {
                    break;
                }
            }
            for slot in 0..self.precondition_of[fact].len() {
                let index = self.precondition_of[fact][slot] as usize;
                self.accumulated[index] = match combine {
                    Combine::Max => self.accumulated[index].max(cost),
                    Combine::Add => self.accumulated[index].saturating_add(cost),
                };
                self.unsatisfied[index] -= 1;
                if self.unsatisfied[index] == 0 {
                    let op = &self.unary[index];
                    let reached = self.accumulated[index].saturating_add(op.cost);
                    let effect = op.effect;
                    self.reach(effect, reached, index as u32);
                }
            }
        }
        // An unreachable goal stays pending: clear them all for the next exploration.
        for &goal in &self.goal {
            self.goal_pending[goal] = false;
        }
        let mut total = 0u64;
        for &goal in &self.goal {
            let cost = self.cost[goal];
            if cost == UNREACHED {
                return None;
            }
            total = match combine {
                Combine::Max => total.max(cost),
                Combine::Add => total.saturating_add(cost),
            };
        }
        Some(total)
    }
}
