//! Which operators apply in a state, without testing every operator: Fast Downward's successor
//! generator, a decision tree over the task's finite-domain variables ([`FiniteDomain`]).
//!
//! Each operator's precondition becomes a list of `variable = value` tests, sorted by variable.
//! The operators, sorted by those lists, are split by the variable of their first test (a
//! *switch* on it, one child per value), the operators of each value by their second test, and
//! so on; operators whose tests are used up sit in a *leaf*, and a *fork* joins a leaf and the
//! switches on different variables below one prefix. A state walks down only the children of
//! its own values, so it meets an operator only when every test of it holds.
//!
//! A condition that is no `variable = value` test — a complement `(not f)` or a fact needed
//! false where its variable has more than two values — is checked at the leaf, with the whole
//! precondition. A state that breaks a mutex group (two facts of one variable true) is no
//! assignment of values; then every operator is tested.

use crate::task::{holds, OperatorId, Task};
use crate::translate::FiniteDomain;
use std::ops::ControlFlow;

/// Buffers reused from one expansion to the next, so expanding allocates nothing.
#[derive(Default)]
pub struct Expansion {
    applicable: Vec<OperatorId>,
    next: Vec<u64>,
    values: Vec<u32>,
    stack: Vec<u32>,
}

/// A node of the tree; children and operators are ranges of [`Successors`]' arrays.
#[derive(Clone, Copy, Debug)]
enum Node {
    /// Operators whose tests all passed: `leaf_ops[start..end]`; `check` if some need their
    /// whole precondition checked.
    Leaf { start: u32, end: u32, check: bool },
    /// Every child applies: `fork_children[start..end]`.
    Fork { start: u32, end: u32 },
    /// The child for the variable's value: `switch_children[start + value]` (or [`NO_NODE`]).
    Dense { variable: u32, start: u32, end: u32 },
    /// The same where few values have a child: `(value, child)` pairs sorted by value.
    Sparse { variable: u32, start: u32, end: u32 },
}

const NO_NODE: u32 = u32::MAX;
/// Marks a leaf's operator whose precondition the tree does not test in full.
const CHECK: u32 = 1 << 31;

/// See the [module](self).
pub struct Successors {
    nodes: Vec<Node>,
    root: u32,
    leaf_ops: Vec<u32>,
    fork_children: Vec<u32>,
    switch_children: Vec<u32>,
    sparse_children: Vec<(u32, u32)>,
    /// Each fact's variable and value (`u32::MAX` for a complement: no value).
    value_of: Vec<(u32, u32)>,
    /// Each variable's value when none of its facts holds.
    none: Vec<u32>,
}

/// An operator's tests, in variable order, and whether the tree leaves part of it to a check.
struct Tests {
    op: u32,
    tests: Vec<(u32, u32)>,
    check: bool,
}

impl Successors {
    /// The tree for `task`, over the variables of `domain` (its finite-domain view).
    pub fn new(task: &Task, domain: &FiniteDomain) -> Self {
        let none: Vec<u32> = domain
            .variables
            .iter()
            .map(|v| v.facts.len() as u32)
            .collect();
        let mut infos: Vec<Tests> = (0..task.operators.len() as u32)
            .filter_map(|op| tests(task, domain, &none, op))
            .collect();
        infos.sort_by(|a, b| a.tests.cmp(&b.tests).then(a.op.cmp(&b.op)));
        let mut tree = Successors {
            nodes: Vec::new(),
            root: NO_NODE,
            leaf_ops: Vec::new(),
            fork_children: Vec::new(),
            switch_children: Vec::new(),
            sparse_children: Vec::new(),
            value_of: domain.value_of.clone(),
            none,
        };
        tree.root = tree.build(&infos, 0);
        tree
    }

    /// The subtree for `infos` (sorted, sharing their first `depth` tests).
    fn build(&mut self, infos: &[Tests], depth: usize) -> u32 {
        let done = infos.partition_point(|info| info.tests.len() == depth);
        let mut children = Vec::new();
        if done > 0 {
            let start = self.leaf_ops.len() as u32;
            self.leaf_ops.extend(
                infos[..done]
                    .iter()
                    .map(|info| info.op | if info.check { CHECK } else { 0 }),
            );
            children.push(self.push(Node::Leaf {
                start,
                end: self.leaf_ops.len() as u32,
                check: infos[..done].iter().any(|info| info.check),
            }));
        }
        let mut rest = &infos[done..];
        while let Some(first) = rest.first() {
            let variable = first.tests[depth].0;
            let split = rest.partition_point(|info| info.tests[depth].0 == variable);
            let (group, after) = rest.split_at(split);
            children.push(self.build_switch(group, depth, variable));
            rest = after;
        }
        match children.as_slice() {
            [] => NO_NODE,
            [only] => *only,
            _ => {
                let start = self.fork_children.len() as u32;
                self.fork_children.extend_from_slice(&children);
                self.push(Node::Fork {
                    start,
                    end: self.fork_children.len() as u32,
                })
            }
        }
    }

    /// A switch on `variable` over `group`, whose test at `depth` is on it.
    fn build_switch(&mut self, group: &[Tests], depth: usize, variable: u32) -> u32 {
        let mut by_value = Vec::new();
        let mut rest = group;
        while let Some(first) = rest.first() {
            let value = first.tests[depth].1;
            let split = rest.partition_point(|info| info.tests[depth].1 == value);
            let (same, after) = rest.split_at(split);
            by_value.push((value, self.build(same, depth + 1)));
            rest = after;
        }
        let values = self.none[variable as usize] as usize + 1;
        // Dense where a quarter of the values or more have a child, as memory allows.
        if by_value.len() * 4 >= values {
            let start = self.switch_children.len();
            self.switch_children.resize(start + values, NO_NODE);
            for &(value, child) in &by_value {
                self.switch_children[start + value as usize] = child;
            }
            self.push(Node::Dense {
                variable,
                start: start as u32,
                end: self.switch_children.len() as u32,
            })
        } else {
            let start = self.sparse_children.len() as u32;
            self.sparse_children.extend_from_slice(&by_value);
            self.push(Node::Sparse {
                variable,
                start,
                end: self.sparse_children.len() as u32,
            })
        }
    }

    fn push(&mut self, node: Node) -> u32 {
        self.nodes.push(node);
        (self.nodes.len() - 1) as u32
    }

    /// The operators applicable in `state`, in id order (held in `buffers` until the next
    /// call).
    pub fn applicable<'b>(
        &self,
        task: &Task,
        state: &[u64],
        buffers: &'b mut Expansion,
    ) -> &'b [OperatorId] {
        self.applicable_with(task, state, &[], buffers)
    }

    /// [`Successors::applicable`] where `values` are `state`'s variables' values already (as
    /// [`StateRegistry::unpack_values`](super::registry::StateRegistry::unpack_values) gives
    /// them), or empty: then they are read off `state`.
    pub fn applicable_with<'b>(
        &self,
        task: &Task,
        state: &[u64],
        values: &[u32],
        buffers: &'b mut Expansion,
    ) -> &'b [OperatorId] {
        let out = &mut buffers.applicable;
        out.clear();
        let values = if values.is_empty() {
            if !self.read_values(state, &mut buffers.values) {
                out.extend(
                    (0..task.operators.len() as u32)
                        .map(OperatorId)
                        .filter(|op| task.is_applicable(&task.operators[op.index()], state)),
                );
                return out;
            }
            &buffers.values
        } else {
            debug_assert_eq!(values.len(), self.none.len());
            values
        };
        let stack = &mut buffers.stack;
        stack.clear();
        if self.root == NO_NODE {
            return out;
        }
        // Follows one child at a time and keeps the other children of forks for later.
        let mut node = self.root;
        loop {
            if node == NO_NODE {
                match stack.pop() {
                    Some(next) => node = next,
                    None => break,
                }
            }
            node =
                match self.nodes[node as usize] {
                    Node::Leaf { start, end, check } => {
                        let entries = &self.leaf_ops[start as usize..end as usize];
                        if check {
                            out.extend(entries.iter().map(|&e| OperatorId(e & !CHECK)).filter(
                                |op| task.is_applicable(&task.operators[op.index()], state),
                            ));
                        } else {
                            out.extend(entries.iter().map(|&e| OperatorId(e)));
                        }
                        NO_NODE
                    }
                    Node::Fork { start, end } => {
                        let children = &self.fork_children[start as usize..end as usize];
                        stack.extend_from_slice(&children[1..]);
                        children[0]
                    }
                    Node::Dense {
                        variable,
                        start,
                        end,
                    } => {
                        let slot = start as usize + values[variable as usize] as usize;
                        if slot < end as usize {
                            self.switch_children[slot]
                        } else {
                            NO_NODE
                        }
                    }
                    Node::Sparse {
                        variable,
                        start,
                        end,
                    } => {
                        let value = values[variable as usize];
                        let pairs = &self.sparse_children[start as usize..end as usize];
                        match pairs.binary_search_by_key(&value, |&(v, _)| v) {
                            Ok(index) => pairs[index].1,
                            Err(_) => NO_NODE,
                        }
                    }
                };
        }
        out.sort_unstable();
        out
    }

    /// Reads each variable's value off `state`; false if two facts of one variable hold.
    fn read_values(&self, state: &[u64], values: &mut Vec<u32>) -> bool {
        values.clear();
        values.extend_from_slice(&self.none);
        for (word_index, &word) in state.iter().enumerate() {
            let mut bits = word;
            while bits != 0 {
                let fact = word_index * 64 + bits.trailing_zeros() as usize;
                bits &= bits - 1;
                let Some(&(variable, value)) = self.value_of.get(fact) else {
                    break;
                };
                if variable == u32::MAX {
                    continue;
                }
                let slot = &mut values[variable as usize];
                if *slot != self.none[variable as usize] {
                    return false;
                }
                debug_assert!(holds(state, crate::task::FactId(fact as u32)));
                *slot = value;
            }
        }
        true
    }

    /// Calls `visit(successor)` for every operator applicable in `state`, in id order, until
    /// `visit` breaks; `values` as for [`Successors::applicable_with`].
    pub fn expand<B>(
        &self,
        task: &Task,
        state: &[u64],
        values: &[u32],
        buffers: &mut Expansion,
        mut visit: impl FnMut(&mut Successor<'_>) -> ControlFlow<B>,
    ) -> ControlFlow<B> {
        self.applicable_with(task, state, values, buffers);
        let applicable = std::mem::take(&mut buffers.applicable);
        let mut flow = ControlFlow::Continue(());
        for &op in &applicable {
            flow = visit(&mut Successor::new(task, state, op, &mut buffers.next));
            if flow.is_break() {
                break;
            }
        }
        buffers.applicable = applicable;
        flow
    }
}

/// The successor of a state by an operator, its facts worked out only when asked for: most
/// successors a search generates are duplicates, which the registry finds from the parent's
/// packed bins alone ([`StateRegistry::insert_successor`](super::registry::StateRegistry::insert_successor)).
pub struct Successor<'a> {
    task: &'a Task,
    parent: &'a [u64],
    op: OperatorId,
    next: &'a mut Vec<u64>,
    applied: bool,
}

impl<'a> Successor<'a> {
    /// The successor of `parent` (one bit per fact) by `op`; `next` holds its facts once asked.
    pub fn new(task: &'a Task, parent: &'a [u64], op: OperatorId, next: &'a mut Vec<u64>) -> Self {
        Successor {
            task,
            parent,
            op,
            next,
            applied: false,
        }
    }

    /// The operator.
    pub fn op(&self) -> OperatorId {
        self.op
    }

    /// The successor's facts, one bit per fact.
    pub fn facts(&mut self) -> &[u64] {
        if !self.applied {
            self.next.clear();
            self.next.extend_from_slice(self.parent);
            let operator = &self.task.operators[self.op.index()];
            self.task.apply_into(operator, self.parent, self.next);
            self.applied = true;
        }
        self.next
    }
}

/// Operator `op`'s precondition as `variable = value` tests; `None` if it asks two values of
/// one variable (it never applies in a state that keeps the mutex groups).
fn tests(task: &Task, domain: &FiniteDomain, none: &[u32], op: u32) -> Option<Tests> {
    let operator = &task.operators[op as usize];
    let mut tests = Vec::new();
    let mut check = false;
    for fact in &operator.precondition {
        match domain.value_of.get(fact.index()) {
            Some(&(variable, value)) if variable != u32::MAX => tests.push((variable, value)),
            _ => check = true,
        }
    }
    for fact in &operator.negative_precondition {
        match domain.value_of.get(fact.index()) {
            // A binary variable's fact is false exactly when the variable has no value.
            Some(&(variable, _)) if variable != u32::MAX && none[variable as usize] == 1 => {
                tests.push((variable, 1))
            }
            _ => check = true,
        }
    }
    tests.sort_unstable();
    tests.dedup();
    if tests.windows(2).any(|pair| pair[0].0 == pair[1].0) {
        return None;
    }
    Some(Tests { op, tests, check })
}
