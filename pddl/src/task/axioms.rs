//! Derived facts: ground axioms, their stratification into layers, and the evaluator that
//! recomputes every derived fact of a state, as Fast Downward's `AxiomEvaluator` does.
//!
//! A derived fact is never set by an operator: in each state it holds exactly when some chain
//! of axioms derives it from the basic facts. Negative conditions use negation by failure: a
//! derived fact is false unless derived, and an axiom may test a derived fact for falsity only
//! if that fact sits in a lower layer, so that its value is final when the test is made. Each
//! layer is then the least fixpoint of its (positive) rules over what the layers below fixed.

use super::{holds, set, FactId, TaskError};
use serde::Serialize;
use std::cell::RefCell;

/// A ground axiom: `head` is derived whenever every `condition` holds and no
/// `negative_condition` does.
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
pub struct Axiom {
    /// Facts that must be true.
    pub condition: Vec<FactId>,
    /// Facts that must be false.
    pub negative_condition: Vec<FactId>,
    /// The derived fact.
    pub head: FactId,
}

/// The axioms of a task indexed for evaluation: layers and, per derived fact, the same-layer
/// rules it is a condition of.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub(crate) struct AxiomEvaluator {
    /// Every derived fact (the heads of axioms), to be cleared before evaluation.
    derived: Vec<FactId>,
    /// Axiom ids grouped by layer, lowest layer first.
    layers: Vec<Vec<u32>>,
    /// Per fact: the axioms of the fact's own layer with it as a positive condition.
    triggers: Vec<Vec<u32>>,
}

thread_local! {
    /// Per-thread scratch (unsatisfied counters, queue) so that evaluating allocates nothing.
    static SCRATCH: RefCell<(Vec<u32>, Vec<FactId>)> = const { RefCell::new((Vec::new(), Vec::new())) };
}

impl AxiomEvaluator {
    /// Stratifies `axioms` over `facts` facts; fails when negation runs through a cycle of
    /// derived facts, for which no layering (and no unique meaning) exists.
    pub fn new(axioms: &[Axiom], facts: usize) -> Result<Self, TaskError> {
        let mut is_derived = vec![false; facts];
        for axiom in axioms {
            is_derived[axiom.head.index()] = true;
        }
        let layer = layers(axioms, &is_derived)?;
        let top = axioms.iter().map(|a| layer[a.head.index()]).max();
        let mut layers = vec![Vec::new(); top.map_or(0, |t| t as usize + 1)];
        let mut triggers = vec![Vec::new(); facts];
        for (index, axiom) in axioms.iter().enumerate() {
            let own = layer[axiom.head.index()];
            layers[own as usize].push(index as u32);
            for condition in &axiom.condition {
                if is_derived[condition.index()] && layer[condition.index()] == own {
                    triggers[condition.index()].push(index as u32);
                }
            }
        }
        let derived = (0..facts as u32)
            .map(FactId)
            .filter(|f| is_derived[f.index()])
            .collect();
        Ok(AxiomEvaluator {
            derived,
            layers,
            triggers,
        })
    }

    /// The derived facts.
    pub fn derived(&self) -> &[FactId] {
        &self.derived
    }

    /// Recomputes every derived fact of `state` from its basic facts.
    pub fn evaluate(&self, axioms: &[Axiom], state: &mut [u64]) {
        if self.layers.is_empty() {
            return;
        }
        for &fact in &self.derived {
            set(state, fact, false);
        }
        SCRATCH.with(|scratch| {
            let (unsatisfied, queue) = &mut *scratch.borrow_mut();
            unsatisfied.resize(axioms.len(), 0);
            for layer in &self.layers {
                queue.clear();
                // Count first, fire after: this layer's derived facts are all false until
                // then, so each is counted as missing once and decremented once when derived.
                for &index in layer {
                    let axiom = &axioms[index as usize];
                    // Negative conditions are basic or from lower layers: final already.
                    unsatisfied[index as usize] =
                        if axiom.negative_condition.iter().any(|&f| holds(state, f)) {
                            // Never fires in this state: a counter that cannot reach zero.
                            u32::MAX
                        } else {
                            axiom
                                .condition
                                .iter()
                                .filter(|&&f| !holds(state, f))
                                .count() as u32
                        };
                }
                for &index in layer {
                    let head = axioms[index as usize].head;
                    if unsatisfied[index as usize] == 0 && !holds(state, head) {
                        set(state, head, true);
                        queue.push(head);
                    }
                }
                while let Some(fact) = queue.pop() {
                    for &index in &self.triggers[fact.index()] {
                        let counter = &mut unsatisfied[index as usize];
                        if *counter == u32::MAX || *counter == 0 {
                            continue;
                        }
                        *counter -= 1;
                        let head = axioms[index as usize].head;
                        if *counter == 0 && !holds(state, head) {
                            set(state, head, true);
                            queue.push(head);
                        }
                    }
                }
            }
        });
    }
}

/// Each derived fact's layer: at least that of every derived fact in a positive condition of
/// one of its axioms, above that of every one in a negative condition. Computed over the
/// strongly connected components of the dependency graph (Tarjan's algorithm, iteratively, so
/// that long chains of axioms cannot overflow the stack); a component with a negative edge
/// inside it is not stratifiable.
fn layers(axioms: &[Axiom], is_derived: &[bool]) -> Result<Vec<u32>, TaskError> {
    let facts = is_derived.len();
    // Edges head -> condition, with the polarity of the condition.
    let mut edges: Vec<Vec<(u32, bool)>> = vec![Vec::new(); facts];
    for axiom in axioms {
        let head = axiom.head.index();
        for c in &axiom.condition {
            if is_derived[c.index()] {
                edges[head].push((c.0, true));
            }
        }
        for c in &axiom.negative_condition {
            if is_derived[c.index()] {
                edges[head].push((c.0, false));
            }
        }
    }
    const NONE: u32 = u32::MAX;
    let mut index = vec![NONE; facts];
    let mut lowlink = vec![0u32; facts];
    let mut on_stack = vec![false; facts];
    let mut component = vec![NONE; facts];
    let mut stack: Vec<u32> = Vec::new();
    let mut components: Vec<Vec<u32>> = Vec::new();
    let mut counter = 0u32;
    for root in (0..facts).filter(|&f| is_derived[f]) {
        if index[root] != NONE {
            continue;
        }
        // Frames of (node, next edge to look at).
        let mut frames: Vec<(u32, usize)> = vec![(root as u32, 0)];
        index[root] = counter;
        lowlink[root] = counter;
        counter += 1;
        stack.push(root as u32);
        on_stack[root] = true;
        while let Some(&mut (node, ref mut next)) = frames.last_mut() {
            let node_index = node as usize;
            if let Some(&(target, _)) = edges[node_index].get(*next) {
                *next += 1;
                let t = target as usize;
                if index[t] == NONE {
                    index[t] = counter;
                    lowlink[t] = counter;
                    counter += 1;
                    stack.push(target);
                    on_stack[t] = true;
                    frames.push((target, 0));
                } else if on_stack[t] {
                    lowlink[node_index] = lowlink[node_index].min(index[t]);
                }
                continue;
            }
            frames.pop();
            if let Some(&(parent, _)) = frames.last() {
                let p = parent as usize;
                lowlink[p] = lowlink[p].min(lowlink[node_index]);
            }
            if lowlink[node_index] == index[node_index] {
                let id = components.len() as u32;
                let mut members = Vec::new();
                while let Some(member) = stack.pop() {
                    on_stack[member as usize] = false;
                    component[member as usize] = id;
                    members.push(member);
                    if member == node {
                        break;
                    }
                }
                components.push(members);
            }
        }
    }
    // Tarjan emits components in reverse topological order of the edges head -> condition:
    // every component a member depends on comes earlier, so one pass fixes the layers.
    let mut component_layer = vec![0u32; components.len()];
    for (id, members) in components.iter().enumerate() {
        let mut layer = 0;
        for &member in members {
            for &(target, positive) in &edges[member as usize] {
                let other = component[target as usize] as usize;
                if other == id {
                    if !positive {
                        return Err(TaskError::NotStratified { fact: target });
                    }
                    continue;
                }
                layer = layer.max(component_layer[other] + u32::from(!positive));
            }
        }
        component_layer[id] = layer;
    }
    let mut layer = vec![0u32; facts];
    for fact in 0..facts {
        if component[fact] != NONE {
            layer[fact] = component_layer[component[fact] as usize];
        }
    }
    Ok(layer)
}
