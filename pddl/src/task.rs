//! The grounded planning task: facts, operators, initial state and goal, by index.
//!
//! This is what heuristics and search engines work on, and a public API: grounding builds it from
//! PDDL, but a task can also be built by hand. States are packed bitsets over facts
//! ([`State`]), one bit per [`FactId`]; every id vector in a task is sorted and free of
//! duplicates (see [`Task::new`]).
//!
//! Derived facts (PDDL axioms, `:derived`) are part of the state too, but no operator sets
//! them: [`Task::initial_state`] and [`Task::apply_into`] recompute them from the basic facts
//! with the task's [`Axiom`]s, layer by layer, so that every state a search sees is complete.
//!
//! ```
//! use apf_pddl::task::{FactId, Operator, Task};
//! // Two facts, `a` and `b`; one operator that turns `a` into `b`.
//! let switch = Operator::new("(switch)", vec![FactId(0)], vec![FactId(1)], vec![FactId(0)], 1);
//! let task = Task::new(vec!["a".into(), "b".into()], vec![switch], vec![FactId(0)], vec![FactId(1)]).unwrap();
//! let start = task.initial_state();
//! assert!(task.is_applicable(&task.operators[0], &start));
//! let next = task.successor(&task.operators[0], &start);
//! assert!(task.is_goal(&next));
//! ```

mod axioms;

pub use axioms::Axiom;
use axioms::AxiomEvaluator;
use serde::Serialize;
use std::fmt;

/// A ground fact, by index into [`Task::facts`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize)]
pub struct FactId(pub u32);

/// A ground operator, by index into [`Task::operators`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize)]
pub struct OperatorId(pub u32);

/// A state registered by a search, by the order it was first reached.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct StateId(pub u32);

impl StateId {
    /// The index as `usize`.
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

impl FactId {
    /// The index as `usize`.
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

impl OperatorId {
    /// The index as `usize`.
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

/// An effect that happens only when its condition holds in the state the operator is applied in.
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize)]
pub struct ConditionalEffect {
    /// Facts that must be true.
    pub condition: Vec<FactId>,
    /// Facts that must be false.
    pub negative_condition: Vec<FactId>,
    /// Facts made true.
    pub add: Vec<FactId>,
    /// Facts made false.
    pub delete: Vec<FactId>,
}

/// A ground operator.
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
pub struct Operator {
    /// The action as a plan prints it: `(stack a b)`.
    pub name: String,
    /// Facts that must be true.
    pub precondition: Vec<FactId>,
    /// Facts that must be false.
    pub negative_precondition: Vec<FactId>,
    /// Facts made true.
    pub add: Vec<FactId>,
    /// Facts made false (adds win over deletes of the same fact).
    pub delete: Vec<FactId>,
    /// Effects under conditions.
    pub conditional: Vec<ConditionalEffect>,
    /// The cost of applying it.
    pub cost: u64,
    /// Whether grounding added it to reach a disjunctive goal: it belongs to no plan.
    pub artificial: bool,
}

impl Operator {
    /// A STRIPS operator: precondition, add and delete lists, cost.
    pub fn new(
        name: impl Into<String>,
        precondition: Vec<FactId>,
        add: Vec<FactId>,
        delete: Vec<FactId>,
        cost: u64,
    ) -> Self {
        Operator {
            name: name.into(),
            precondition,
            negative_precondition: Vec::new(),
            add,
            delete,
            conditional: Vec::new(),
            cost,
            artificial: false,
        }
    }
}

/// Why a hand-built task is malformed.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum TaskError {
    /// An id refers to no fact.
    #[error("{context} refers to fact {fact}, but the task has {facts} facts")]
    UnknownFact {
        /// Where the id appears.
        context: String,
        /// The id.
        fact: u32,
        /// How many facts there are.
        facts: usize,
    },
    /// A derived fact depends on its own falsity through a cycle of axioms.
    #[error("the axioms are not stratified: fact {fact} is derived from its own negation through a cycle")]
    NotStratified {
        /// A fact on the cycle.
        fact: u32,
    },
    /// An operator sets a fact that axioms derive.
    #[error("operator {operator} changes fact {fact}, which axioms derive")]
    DerivedEffect {
        /// The operator's name.
        operator: String,
        /// The fact.
        fact: u32,
    },
}

/// A state: one bit per fact, packed into 64-bit words.
pub type State = Vec<u64>;

/// Whether `fact` holds in `state`.
#[inline]
pub fn holds(state: &[u64], fact: FactId) -> bool {
    state[fact.index() / 64] >> (fact.index() % 64) & 1 == 1
}

#[inline]
pub(crate) fn set(state: &mut [u64], fact: FactId, value: bool) {
    let word = &mut state[fact.index() / 64];
    let bit = 1u64 << (fact.index() % 64);
    if value {
        *word |= bit;
    } else {
        *word &= !bit;
    }
}

/// A grounded planning task.
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize)]
pub struct Task {
    /// Each fact's name, as `(on a b)`.
    pub facts: Vec<String>,
    /// The operators.
    pub operators: Vec<Operator>,
    /// The facts true initially, sorted.
    pub initial: Vec<FactId>,
    /// Facts the goal needs true, sorted.
    pub goal: Vec<FactId>,
    /// Facts the goal needs false, sorted.
    pub negative_goal: Vec<FactId>,
    /// Whether every operator costs 1, as in a task without action costs.
    pub unit_cost: bool,
    /// The axioms deriving the derived facts (empty for most tasks); set with
    /// [`Task::set_axioms`].
    pub axioms: Vec<Axiom>,
    /// Mutex groups: sets of facts of which at most one holds in any reachable state (from
    /// invariant synthesis when grounded; may be empty). Each sorted.
    pub mutex_groups: Vec<Vec<FactId>>,
    /// Complement facts: `(f, not_f)` where `not_f` holds exactly when `f` does not, kept so by
    /// every operator (grounding adds them for facts conditions need false; see
    /// [`crate::translate`]).
    pub negations: Vec<(FactId, FactId)>,
    /// The axioms' layers and index, rebuilt by [`Task::normalize`].
    #[serde(skip)]
    pub(crate) evaluator: AxiomEvaluator,
}

impl Task {
    /// A task from its parts; sorts and deduplicates every id list and checks every id.
    pub fn new(
        facts: Vec<String>,
        operators: Vec<Operator>,
        initial: Vec<FactId>,
        goal: Vec<FactId>,
    ) -> Result<Task, TaskError> {
        let unit_cost = operators.iter().all(|op| op.artificial || op.cost == 1);
        let mut task = Task {
            facts,
            operators,
            initial,
            goal,
            negative_goal: Vec::new(),
            unit_cost,
            axioms: Vec::new(),
            mutex_groups: Vec::new(),
            negations: Vec::new(),
            evaluator: AxiomEvaluator::default(),
        };
        task.normalize()?;
        Ok(task)
    }

    /// Gives the task axioms: their heads become derived facts, recomputed in every state.
    /// Fails if an operator changes a derived fact or the axioms are not stratified.
    ///
    /// ```
    /// use apf_pddl::task::{Axiom, FactId, Operator, Task};
    /// // `lit` is basic; `dark` is derived: it holds while `lit` does not.
    /// let on = Operator::new("(switch-on)", vec![], vec![FactId(0)], vec![], 1);
    /// let mut task = Task::new(vec!["lit".into(), "dark".into()], vec![on], vec![], vec![FactId(0)]).unwrap();
    /// task.set_axioms(vec![Axiom { condition: vec![], negative_condition: vec![FactId(0)], head: FactId(1) }]).unwrap();
    /// let start = task.initial_state();
    /// assert!(apf_pddl::task::holds(&start, FactId(1)));
    /// let next = task.successor(&task.operators[0], &start);
    /// assert!(!apf_pddl::task::holds(&next, FactId(1)));
    /// ```
    pub fn set_axioms(&mut self, axioms: Vec<Axiom>) -> Result<(), TaskError> {
        self.axioms = axioms;
        self.normalize()
    }
    /// Sorts and deduplicates every id list; checks that every id names a fact.
    pub fn normalize(&mut self) -> Result<(), TaskError> {
        let facts = self.facts.len();
        let check = |ids: &mut Vec<FactId>, context: &dyn Fn() -> String| {
            ids.sort_unstable();
            ids.dedup();
            match ids.iter().find(|id| id.index() >= facts) {
                Some(id) => Err(TaskError::UnknownFact {
                    context: context(),
                    fact: id.0,
                    facts,
                }),
                None => Ok(()),
            }
        };
        check(&mut self.initial, &|| "the initial state".into())?;
        check(&mut self.goal, &|| "the goal".into())?;
        check(&mut self.negative_goal, &|| "the goal".into())?;
        for op in &mut self.operators {
            let name = op.name.clone();
            let context = || format!("operator {name}");
            check(&mut op.precondition, &context)?;
            check(&mut op.negative_precondition, &context)?;
            check(&mut op.add, &context)?;
            check(&mut op.delete, &context)?;
            let add = op.add.clone();
            op.delete.retain(|fact| add.binary_search(fact).is_err());
            for effect in &mut op.conditional {
                check(&mut effect.condition, &context)?;
                check(&mut effect.negative_condition, &context)?;
                check(&mut effect.add, &context)?;
                check(&mut effect.delete, &context)?;
            }
        }
        for &(fact, complement) in &self.negations {
            check(&mut vec![fact, complement], &|| "a complement pair".into())?;
        }
        for group in &mut self.mutex_groups {
            check(group, &|| "a mutex group".into())?;
        }
        for axiom in &mut self.axioms {
            check(&mut axiom.condition, &|| "an axiom".into())?;
            check(&mut axiom.negative_condition, &|| "an axiom".into())?;
            check(&mut vec![axiom.head], &|| "an axiom".into())?;
        }
        self.evaluator = AxiomEvaluator::new(&self.axioms, facts)?;
        let derived = self.evaluator.derived();
        for op in &self.operators {
            let changed = op.add.iter().chain(&op.delete).chain(
                op.conditional
                    .iter()
                    .flat_map(|effect| effect.add.iter().chain(&effect.delete)),
            );
            for fact in changed {
                if derived.binary_search(fact).is_ok() {
                    return Err(TaskError::DerivedEffect {
                        operator: op.name.clone(),
                        fact: fact.0,
                    });
                }
            }
        }
        Ok(())
    }

    /// Whether the task has axioms (derived facts).
    pub fn has_axioms(&self) -> bool {
        !self.axioms.is_empty()
    }

    /// The derived facts (heads of axioms), sorted.
    pub fn derived_facts(&self) -> &[FactId] {
        self.evaluator.derived()
    }

    /// Recomputes the derived facts of `state` from its basic facts.
    pub fn evaluate_axioms(&self, state: &mut [u64]) {
        self.evaluator.evaluate(&self.axioms, state);
    }

    /// How many 64-bit words a state takes.
    pub fn state_words(&self) -> usize {
        self.facts.len().div_ceil(64).max(1)
    }

    /// The initial state.
    pub fn initial_state(&self) -> State {
        let mut state = vec![0; self.state_words()];
        for &fact in &self.initial {
            set(&mut state, fact, true);
        }
        self.evaluate_axioms(&mut state);
        state
    }

    /// Whether the goal holds in `state`.
    pub fn is_goal(&self, state: &[u64]) -> bool {
        self.goal.iter().all(|&fact| holds(state, fact))
            && self.negative_goal.iter().all(|&fact| !holds(state, fact))
    }

    /// Whether `op` can be applied in `state`.
    pub fn is_applicable(&self, op: &Operator, state: &[u64]) -> bool {
        op.precondition.iter().all(|&fact| holds(state, fact))
            && op
                .negative_precondition
                .iter()
                .all(|&fact| !holds(state, fact))
    }

    /// The state after applying `op` in `state` (which must be applicable): conditions judged in
    /// `state`, deletes before adds.
    pub fn successor(&self, op: &Operator, state: &[u64]) -> State {
        let mut next = state.to_vec();
        self.apply_into(op, state, &mut next);
        next
    }

    /// Writes the successor into `next`, which must hold a copy of `state`; derived facts are
    /// recomputed.
    pub fn apply_into(&self, op: &Operator, state: &[u64], next: &mut [u64]) {
        for &fact in &op.delete {
            set(next, fact, false);
        }
        let fires = |effect: &ConditionalEffect| {
            effect.condition.iter().all(|&fact| holds(state, fact))
                && effect
                    .negative_condition
                    .iter()
                    .all(|&fact| !holds(state, fact))
        };
        for effect in op.conditional.iter().filter(|effect| fires(effect)) {
            for &fact in &effect.delete {
                set(next, fact, false);
            }
        }
        for &fact in &op.add {
            set(next, fact, true);
        }
        for effect in op.conditional.iter().filter(|effect| fires(effect)) {
            for &fact in &effect.add {
                set(next, fact, true);
            }
        }
        self.evaluate_axioms(next);
    }

    /// Whether any operator has conditional effects.
    pub fn has_conditional_effects(&self) -> bool {
        self.operators.iter().any(|op| !op.conditional.is_empty())
    }

    /// The facts true in `state`, by name.
    pub fn describe(&self, state: &[u64]) -> Vec<&str> {
        (0..self.facts.len() as u32)
            .map(FactId)
            .filter(|&fact| holds(state, fact))
            .map(|fact| self.facts[fact.index()].as_str())
            .collect()
    }
}

impl fmt::Display for Task {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{} facts, {} operators",
            self.facts.len(),
            self.operators.len()
        )
    }
}
