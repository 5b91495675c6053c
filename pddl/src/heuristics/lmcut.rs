//! LM-cut (Helmert & Domshlak 2009): admissible, and the standard heuristic for optimal planning.
//!
//! Repeat until the goal's h_max is 0: compute h_max under the current operator costs; let each
//! operator's precondition choice function pick its costliest precondition; the goal zone is
//! what reaches the goal through zero-cost operators; the cut is the operators leading into the
//! zone from what the state reaches without entering it. The cut is a disjunctive action
//! landmark: add its cheapest cost to h and subtract that from every operator in it.
//! An artificial goal operator (precondition: the goal) and an artificial initial fact (a
//! precondition of every operator) make the goal and precondition-free operators uniform.
//! Like Fast Downward's, it refuses conditional effects and axioms.

use super::queue::MonotoneQueue;
use super::{Heuristic, HeuristicError};
use crate::task::{holds, FactId, Task};

struct RelaxedOperator {
    precondition: Vec<u32>,
    effect: Vec<u32>,
    base_cost: u64,
}

/// See the [module](self).
pub struct LmCut {
    operators: Vec<RelaxedOperator>,
    /// For each fact, the operators it is a precondition of.
    precondition_of: Vec<Vec<u32>>,
    /// For each fact, the operators that add it.
    achievers: Vec<Vec<u32>>,
    init_fact: u32,
    goal_fact: u32,
    task_facts: usize,
    // Scratch space.
    cost: Vec<u64>,
    hmax: Vec<u64>,
    unsatisfied: Vec<u32>,
    supporter: Vec<u32>,
    in_goal_zone: Vec<bool>,
    reached: Vec<bool>,
    in_cut: Vec<bool>,
    queue: MonotoneQueue,
}

const INFINITE: u64 = u64::MAX;

impl LmCut {
    /// The heuristic for `task`; refuses conditional effects.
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
        let mut operators: Vec<RelaxedOperator> = task
            .operators
            .iter()
            .map(|op| {
                let mut precondition: Vec<u32> = op.precondition.iter().map(|f| f.0).collect();
                precondition.push(init_fact);
                RelaxedOperator {
                    precondition,
                    effect: op.add.iter().map(|f| f.0).collect(),
                    base_cost: op.cost,
                }
            })
            .collect();
        let mut goal: Vec<u32> = task.goal.iter().map(|f| f.0).collect();
        goal.push(init_fact);
        operators.push(RelaxedOperator {
            precondition: goal,
            effect: vec![goal_fact],
            base_cost: 0,
        });
        let all_facts = facts + 2;
        let mut precondition_of = vec![Vec::new(); all_facts];
        let mut achievers = vec![Vec::new(); all_facts];
        for (index, op) in operators.iter().enumerate() {
            for &fact in &op.precondition {
                precondition_of[fact as usize].push(index as u32);
            }
            for &fact in &op.effect {
                achievers[fact as usize].push(index as u32);
            }
        }
        let count = operators.len();
        Ok(LmCut {
            cost: vec![0; count],
            unsatisfied: vec![0; count],
            supporter: vec![0; count],
            in_cut: vec![false; count],
            hmax: vec![INFINITE; all_facts],
            in_goal_zone: vec![false; all_facts],
            reached: vec![false; all_facts],
            operators,
            precondition_of,
            achievers,
            init_fact,
            goal_fact,
            task_facts: facts,
            queue: MonotoneQueue::default(),
        })
    }

    /// h_max under the current costs; records each operator's costliest precondition.
    fn compute_hmax(&mut self, state: &[u64]) {
        self.hmax.iter_mut().for_each(|h| *h = INFINITE);
        self.queue.clear();
        for (index, op) in self.operators.iter().enumerate() {
            self.unsatisfied[index] = op.precondition.len() as u32;
        }
        for fact in 0..self.task_facts as u32 {
            if holds(state, FactId(fact)) {
                self.hmax[fact as usize] = 0;
                self.queue.push(0, fact);
            }
        }
        self.hmax[self.init_fact as usize] = 0;
        self.queue.push(0, self.init_fact);
        while let Some((cost, fact)) = self.queue.pop() {
            if cost > self.hmax[fact as usize] {
                continue;
            }
            for slot in 0..self.precondition_of[fact as usize].len() {
                let index = self.precondition_of[fact as usize][slot] as usize;
                self.unsatisfied[index] -= 1;
                if self.unsatisfied[index] == 0 {
                    // The last precondition reached is the costliest: the choice function.
                    self.supporter[index] = fact;
                    let reached = cost.saturating_add(self.cost[index]);
                    for e in 0..self.operators[index].effect.len() {
                        let effect = self.operators[index].effect[e] as usize;
                        if reached < self.hmax[effect] {
                            self.hmax[effect] = reached;
                            self.queue.push(reached, effect as u32);
                        }
                    }
                }
            }
        }
    }

    /// Marks the facts that reach the goal through zero-cost operators.
    fn mark_goal_zone(&mut self) {
        self.in_goal_zone.iter_mut().for_each(|z| *z = false);
        let mut pending = vec![self.goal_fact];
        self.in_goal_zone[self.goal_fact as usize] = true;
        while let Some(fact) = pending.pop() {
            for slot in 0..self.achievers[fact as usize].len() {
                let index = self.achievers[fact as usize][slot] as usize;
                if self.cost[index] == 0 && self.unsatisfied[index] == 0 {
                    let chosen = self.supporter[index];
                    if !self.in_goal_zone[chosen as usize] {
                        self.in_goal_zone[chosen as usize] = true;
                        pending.push(chosen);
                    }
                }
            }
        }
    }

    /// The operators that lead into the goal zone from what the state reaches outside it.
    fn find_cut(&mut self, state: &[u64]) -> Vec<u32> {
        self.reached.iter_mut().for_each(|r| *r = false);
        let mut pending = Vec::new();
        for fact in 0..self.task_facts as u32 {
            if holds(state, FactId(fact)) && !self.in_goal_zone[fact as usize] {
                self.reached[fact as usize] = true;
                pending.push(fact);
            }
        }
        self.reached[self.init_fact as usize] = true;
        pending.push(self.init_fact);
        let mut cut = Vec::new();
        while let Some(fact) = pending.pop() {
            for slot in 0..self.precondition_of[fact as usize].len() {
                let index = self.precondition_of[fact as usize][slot] as usize;
                if self.unsatisfied[index] != 0 || self.supporter[index] != fact {
                    continue;
                }
                for e in 0..self.operators[index].effect.len() {
                    let effect = self.operators[index].effect[e];
                    if self.in_goal_zone[effect as usize] {
                        if !self.in_cut[index] {
                            self.in_cut[index] = true;
                            cut.push(index as u32);
                        }
                    } else if !self.reached[effect as usize] {
                        self.reached[effect as usize] = true;
                        pending.push(effect);
                    }
                }
            }
        }
        for &index in &cut {
            self.in_cut[index as usize] = false;
        }
        cut
    }
}

impl Heuristic for LmCut {
    fn evaluate(&mut self, state: &[u64]) -> Option<u64> {
        for (index, op) in self.operators.iter().enumerate() {
            self.cost[index] = op.base_cost;
        }
        let mut total = 0u64;
        loop {
            self.compute_hmax(state);
            match self.hmax[self.goal_fact as usize] {
                INFINITE => return None,
                0 => return Some(total),
                _ => {}
            }
            self.mark_goal_zone();
            let cut = self.find_cut(state);
            let landmark = cut
                .iter()
                .map(|&index| self.cost[index as usize])
                .min()
                .unwrap_or(0);
            if landmark == 0 {
                // Cannot happen with h_max > 0; refuse to loop forever if it does.
                return Some(total);
            }
            total += landmark;
            for &index in &cut {
                self.cost[index as usize] -= landmark;
            }
        }
    }

    fn is_admissible(&self) -> bool {
        true
    }
}
