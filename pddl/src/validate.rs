//! Plan validation on the lifted PDDL, written independently of the planner.
//!
//! The validator executes a plan on the problem's initial state with the full semantics the
//! parser supports: typing (with `either`), negative and disjunctive preconditions, quantifiers
//! over the objects of a type, equality, conditional effects (every condition evaluated in the
//! state before the action; deletes applied before adds, as the standard says), action costs and
//! the metric, and derived predicates evaluated to a fixpoint, stratum by stratum, in every state.
//! It grounds nothing ahead: each step binds its own action, so it can check plans from any
//! planner, including plans against estimated states.
//!
//! Quantifiers are searches for a witness that judge each conjunct of the body as soon as its
//! variables are bound, so a false conjunct prunes every binding of the variables after it; and
//! after a stratum's first round only the rules that read a predicate that has just grown are
//! evaluated again. On philosophers p30's 279-step lama-first plan that took validation from
//! 29 s to 0.12 s.
//!
//! The verdict is VAL's and more precise: the first failing step, its action, and exactly which
//! literal of the precondition is false under which binding; or which goals are unmet.
//!
//! ```
//! use apf_pddl::{parse_domain, parse_problem, plan::parse_plan, validate::{validate, Verdict}};
//! let domain = parse_domain("(define (domain d) (:predicates (on ?x) (off ?x))
//!     (:action switch :parameters (?x) :precondition (off ?x) :effect (and (on ?x) (not (off ?x)))))").unwrap();
//! let problem = parse_problem("(define (problem p) (:domain d) (:objects a)
//!     (:init (off a)) (:goal (on a)))").unwrap();
//! let verdict = validate(&domain, &problem, &parse_plan("(switch a)").unwrap());
//! assert!(matches!(verdict, Verdict::Valid { steps: 1, .. }));
//! let twice = validate(&domain, &problem, &parse_plan("(switch a)\n(switch a)").unwrap());
//! assert_eq!(twice.to_string(), "step 2 `(switch a)`: precondition `(off a)` is false");
//! ```

use crate::ast::*;
use crate::plan::{Cost, Plan};
use rustc_hash::{FxHashMap as HashMap, FxHashSet as HashSet};
use serde::Serialize;
use std::fmt;

/// What validation concluded.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub enum Verdict {
    /// Every step applies and the goal holds at the end.
    Valid {
        /// The plan's cost: the metric's value, or the number of steps for unit-cost tasks.
        cost: Cost,
        /// How many steps the plan has.
        steps: usize,
    },
    /// A step cannot be applied, or the goal does not hold at the end.
    Invalid(Fault),
}

impl Verdict {
    /// Whether the plan is valid.
    pub fn is_valid(&self) -> bool {
        matches!(self, Verdict::Valid { .. })
    }
}

/// Why a plan is invalid.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub enum Fault {
    /// A step names an action the domain does not define.
    UnknownAction {
        /// 1-based step number.
        step: usize,
        /// The step as written.
        text: String,
    },
    /// A step gives an action the wrong number of arguments.
    WrongArity {
        /// 1-based step number.
        step: usize,
        /// The step as written.
        text: String,
        /// How many parameters the action has.
        expected: usize,
    },
    /// A step names an object the problem does not declare.
    UnknownObject {
        /// 1-based step number.
        step: usize,
        /// The step as written.
        text: String,
        /// The unknown name.
        object: String,
    },
    /// A step passes an object of the wrong type.
    WrongType {
        /// 1-based step number.
        step: usize,
        /// The step as written.
        text: String,
        /// The parameter, `?name`.
        parameter: String,
        /// The parameter's type.
        expected: String,
        /// The object.
        object: String,
    },
    /// A step's precondition is false in the state it is applied in.
    PreconditionFalse {
        /// 1-based step number.
        step: usize,
        /// The step as written.
        text: String,
        /// Which literal fails, grounded, and why.
        reason: Reason,
    },
    /// A step's cost needs a function value the problem does not give.
    UndefinedValue {
        /// 1-based step number.
        step: usize,
        /// The step as written.
        text: String,
        /// The ground function term without a value.
        term: String,
    },
    /// After the last step, goals are unmet.
    GoalNotReached {
        /// How many steps were executed.
        steps: usize,
        /// The failing goal literals, grounded, each with why.
        unmet: Vec<Reason>,
    },
    /// The derived predicates depend on each other through negation in a cycle.
    UnstratifiedAxioms,
}

impl Fault {
    /// Whether the plan does not even fit the task's vocabulary (an unknown action or object, a
    /// wrong number of arguments), as when a plan for another domain is given.
    pub fn is_foreign(&self) -> bool {
        matches!(
            self,
            Fault::UnknownAction { .. } | Fault::WrongArity { .. } | Fault::UnknownObject { .. }
        )
    }
}

/// A literal that does not have the value it needs.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Reason {
    /// The literal with every variable replaced by its object: `(clear a)`, `(not (holding b))`.
    pub literal: String,
    /// Bindings of quantified variables that lead to it: `?p = p1`.
    pub bindings: Vec<String>,
}

impl fmt::Display for Reason {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let (what, value) = match self.literal.strip_prefix("(not ") {
            Some(inner) => (inner.strip_suffix(')').unwrap_or(inner), "true"),
            None => (self.literal.as_str(), "false"),
        };
        write!(f, "`{}` is {value}", cut(what))?;
        if !self.bindings.is_empty() {
            write!(f, " (for {})", cut(&self.bindings.join(", ")))?;
        }
        Ok(())
    }
}

/// A quoted piece of the plan or task cut for a message: a step may name an object of a megabyte.
fn cut(text: &str) -> std::borrow::Cow<'_, str> {
    crate::diagnostic::shorten(text, crate::diagnostic::MAX_MESSAGE_CHARS)
}

/// The most unmet goals a verdict lists; the rest are counted.
const MAX_REASONS_SHOWN: usize = 10;

impl fmt::Display for Verdict {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Verdict::Valid { cost, steps } => write!(f, "plan valid: {steps} steps, cost {cost}"),
            Verdict::Invalid(fault) => fault.fmt(f),
        }
    }
}

impl fmt::Display for Fault {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Fault::UnknownAction { step, text } => {
                write!(f, "step {step} `{}`: the domain has no such action", cut(text))
            }
            Fault::WrongArity {
                step,
                text,
                expected,
            } => write!(
                f,
                "step {step} `{}`: the action takes {expected} arguments",
                cut(text)
            ),
            Fault::UnknownObject { step, text, object } => write!(
                f,
                "step {step} `{}`: `{}` is not an object of the problem",
                cut(text),
                cut(object)
            ),
            Fault::WrongType {
                step,
                text,
                parameter,
                expected,
                object,
            } => write!(
                f,
                "step {step} `{}`: `{}` is not a `{}`, as parameter `{}` needs",
                cut(text),
                cut(object),
                cut(expected),
                cut(parameter)
            ),
            Fault::PreconditionFalse { step, text, reason } => {
                write!(f, "step {step} `{}`: precondition {reason}", cut(text))
            }
            Fault::UndefinedValue { step, text, term } => write!(
                f,
                "step {step} `{}`: `{}` has no value in `:init`",
                cut(text),
                cut(term)
            ),
            Fault::GoalNotReached { steps, unmet } => {
                let plural = if *steps == 1 { "" } else { "s" };
                write!(f, "after {steps} step{plural} the goal is not reached: ")?;
                let reasons: Vec<String> = unmet
                    .iter()
                    .take(MAX_REASONS_SHOWN)
                    .map(Reason::to_string)
                    .collect();
                f.write_str(&reasons.join("; "))?;
                if unmet.len() > MAX_REASONS_SHOWN {
                    write!(f, "; and {} more", unmet.len() - MAX_REASONS_SHOWN)?;
                }
                Ok(())
            }
            Fault::UnstratifiedAxioms => f.write_str(
                "the derived predicates depend on each other negatively in a cycle (not stratified)",
            ),
        }
    }
}

/// What one step changed, for `--verbose` traces.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct StepChanges {
    /// The step as written.
    pub text: String,
    /// Facts made true (that were false).
    pub added: Vec<String>,
    /// Facts made false (that were true).
    pub deleted: Vec<String>,
    /// What the step cost.
    pub cost: f64,
}

/// Validates `plan` for `problem` of `domain`. Run [`check_domain`](crate::check_domain) and
/// [`check_problem`](crate::check_problem) first: names they would reject count as false here.
pub fn validate(domain: &Domain, problem: &Problem, plan: &Plan) -> Verdict {
    Validator::new(domain, problem).run(plan, None)
}

/// [`validate`], also returning the changes of every step executed.
pub fn validate_with_trace(
    domain: &Domain,
    problem: &Problem,
    plan: &Plan,
) -> (Verdict, Vec<StepChanges>) {
    let mut trace = Vec::new();
    let verdict = Validator::new(domain, problem).run(plan, Some(&mut trace));
    (verdict, trace)
}

type ObjectId = u32;
/// A ground atom: predicate id, then argument object ids.
type Fact = Box<[u32]>;

/// Variable bindings, innermost last.
type Bindings<'a> = Vec<(&'a str, ObjectId)>;

struct Validator<'a> {
    problem: &'a Problem,
    object_names: Vec<&'a str>,
    object_ids: HashMap<&'a str, ObjectId>,
    /// Every named type each object belongs to, ancestors included.
    object_types: Vec<HashSet<&'a str>>,
    predicate_ids: HashMap<&'a str, u32>,
    predicate_names: Vec<&'a str>,
    actions: HashMap<&'a str, &'a Action>,
    /// Initial values of numeric fluents.
    values: HashMap<FluentKey<'a>, f64>,
    /// The objects of each named type, ancestors included, in id order.
    objects_by_type: HashMap<&'a str, Vec<ObjectId>>,
    /// The derived predicates' rules, grouped by stratum, lowest first.
    strata: Option<Vec<Vec<&'a DerivedPredicate>>>,
    derived: HashSet<&'a str>,
    /// Per predicate id, whether it is derived.
    is_derived: Vec<bool>,
    /// Whether costs come from `(increase (total-cost) ...)` rather than counting steps.
    general_cost: bool,
    /// Evaluate quantifiers and derived predicates as before they were made fast: the tests'
    /// oracle.
    #[cfg(test)]
    naively: bool,
}

/// A numeric fluent: function name and argument objects.
type FluentKey<'a> = (&'a str, Vec<ObjectId>);

/// A state: the basic facts that hold, the derived facts they imply, and the numeric fluents.
struct State<'a> {
    facts: HashSet<Fact>,
    derived: HashSet<Fact>,
    values: HashMap<FluentKey<'a>, f64>,
}

impl<'a> Validator<'a> {
    fn new(domain: &'a Domain, problem: &'a Problem) -> Self {
        let parents = domain.type_parents();
        let ancestors = |ty: &'a str| {
            let mut all = HashSet::default();
            let mut pending = vec![ty];
            while let Some(ty) = pending.pop() {
                if all.insert(ty) {
                    pending.extend(parents.get(ty).into_iter().flatten().copied());
                }
            }
            all.insert("object");
            all
        };
        let mut validator = Validator {
            problem,
            object_names: Vec::new(),
            object_ids: HashMap::default(),
            object_types: Vec::new(),
            predicate_ids: HashMap::default(),
            predicate_names: Vec::new(),
            actions: domain
                .actions
                .iter()
                .map(|a| (a.name.as_str(), a))
                .collect(),
            values: HashMap::default(),
            objects_by_type: HashMap::default(),
            strata: None,
            derived: domain
                .derived
                .iter()
                .map(|d| d.predicate.as_str())
                .collect(),
            is_derived: Vec::new(),
            general_cost: problem.metric.is_some() || effects_increase_cost(domain),
            #[cfg(test)]
            naively: false,
        };
        for object in domain.constants.iter().chain(&problem.objects) {
            let name = object.item.as_str();
            let id = match validator.object_ids.get(name) {
                Some(&id) => id,
                None => {
                    let id = validator.object_names.len() as ObjectId;
                    validator.object_names.push(name);
                    validator.object_ids.insert(name, id);
                    validator.object_types.push(HashSet::default());
                    id
                }
            };
            for ty in object.ty.names() {
                validator.object_types[id as usize].extend(ancestors(ty.as_str()));
            }
        }
        for predicate in &domain.predicates {
            let id = validator.predicate_names.len() as u32;
            validator
                .predicate_ids
                .entry(predicate.name.as_str())
                .or_insert(id);
            validator.predicate_names.push(predicate.name.as_str());
        }
        for element in &problem.init {
            if let InitElement::Assign {
                function, value, ..
            } = element
            {
                if let Some(args) = validator.ground_names(&function.args) {
                    validator
                        .values
                        .insert((function.function.as_str(), args), *value);
                }
            }
        }
        for (id, types) in validator.object_types.iter().enumerate() {
            for &ty in types {
                let objects = validator.objects_by_type.entry(ty).or_default();
                objects.push(id as ObjectId);
            }
        }
        validator.is_derived = validator
            .predicate_names
            .iter()
            .map(|name| validator.derived.contains(name))
            .collect();
        validator.strata = stratify(domain, &validator.derived);
        validator
    }

    fn ground_names(&self, names: &[Name]) -> Option<Vec<ObjectId>> {
        names
            .iter()
            .map(|name| self.object_ids.get(name.as_str()).copied())
            .collect()
    }

    fn run(&self, plan: &Plan, mut trace: Option<&mut Vec<StepChanges>>) -> Verdict {
        if self.strata.is_none() {
            return Verdict::Invalid(Fault::UnstratifiedAxioms);
        }
        let mut state = self.initial_state();
        for (index, step) in plan.steps.iter().enumerate() {
            let number = index + 1;
            let text = step.to_string();
            let bindings = match self.bind_step(number, &text, step) {
                Ok(bindings) => bindings,
                Err(fault) => return Verdict::Invalid(fault),
            };
            let action = self.actions[step.action.as_str()];
            if let Some(precondition) = &action.precondition {
                if !self.holds(precondition, &bindings, &state) {
                    let reason = self
                        .explain(precondition, &bindings, &state, &mut Vec::new())
                        .unwrap_or_else(|| Reason {
                            literal: substitute(precondition, &bindings, self).to_string(),
                            bindings: Vec::new(),
                        });
                    return Verdict::Invalid(Fault::PreconditionFalse {
                        step: number,
                        text,
                        reason,
                    });
                }
            }
            let mut changes = Changes::default();
            if let Some(effect) = &action.effect {
                if let Err(term) = self.collect(effect, &mut bindings.clone(), &state, &mut changes)
                {
                    return Verdict::Invalid(Fault::UndefinedValue {
                        step: number,
                        text,
                        term,
                    });
                }
            }
            let step_cost = if self.general_cost { changes.cost } else { 1.0 };
            for (key, amount) in changes.increases {
                *state.values.entry(key).or_insert(0.0) += amount;
            }
            let (added, deleted) = self.apply(&mut state, changes.adds, changes.deletes);
            if let Some(trace) = trace.as_deref_mut() {
                trace.push(StepChanges {
                    text,
                    added,
                    deleted,
                    cost: step_cost,
                });
            }
        }
        let goal = &self.problem.goal;
        if !self.holds(goal, &Vec::new(), &state) {
            return Verdict::Invalid(Fault::GoalNotReached {
                steps: plan.steps.len(),
                unmet: self.unmet_goals(goal, &state),
            });
        }
        let cost = if self.general_cost {
            Cost::General(self.metric_value(&state))
        } else {
            Cost::Unit(plan.steps.len())
        };
        Verdict::Valid {
            cost,
            steps: plan.steps.len(),
        }
    }

    /// The problem's initial state, derived facts included.
    fn initial_state(&self) -> State<'a> {
        let mut state = State {
            facts: HashSet::default(),
            derived: HashSet::default(),
            values: self.values.clone(),
        };
        // Fast Downward's convention: `(total-cost)` starts at 0 unless `:init` says otherwise.
        state
            .values
            .entry(("total-cost", Vec::new()))
            .or_insert(0.0);
        for element in &self.problem.init {
            if let InitElement::Atom(atom) = element {
                if let Some(fact) = self.ground_fact(&atom.predicate, &atom.args) {
                    state.facts.insert(fact);
                }
            }
        }
        self.derive(&mut state);
        state
    }

    /// The metric's value in the final state (the total cost when there is no metric).
    fn metric_value(&self, state: &State<'a>) -> f64 {
        let total_cost = state.values[&("total-cost", Vec::new())];
        match &self.problem.metric {
            Some(metric) => self
                .numeric_value(&metric.expression, &Vec::new(), state)
                .unwrap_or(total_cost),
            None => total_cost,
        }
    }

    /// Matches a step to its action: the action exists, the arity fits, every argument is an
    /// object of the parameter's type.
    fn bind_step(
        &self,
        number: usize,
        text: &str,
        step: &crate::plan::PlanStep,
    ) -> Result<Bindings<'a>, Fault> {
        let Some(action) = self.actions.get(step.action.as_str()) else {
            return Err(Fault::UnknownAction {
                step: number,
                text: text.into(),
            });
        };
        if action.parameters.len() != step.args.len() {
            return Err(Fault::WrongArity {
                step: number,
                text: text.into(),
                expected: action.parameters.len(),
            });
        }
        let mut bindings = Vec::with_capacity(step.args.len());
        for (parameter, arg) in action.parameters.iter().zip(&step.args) {
            let Some(&id) = self.object_ids.get(arg.as_str()) else {
                return Err(Fault::UnknownObject {
                    step: number,
                    text: text.into(),
                    object: arg.text.clone(),
                });
            };
            if !self.is_of_type(id, &parameter.ty) {
                return Err(Fault::WrongType {
                    step: number,
                    text: text.into(),
                    parameter: parameter.item.to_string(),
                    expected: parameter.ty.to_string(),
                    object: arg.text.clone(),
                });
            }
            bindings.push((parameter.item.name.as_str(), id));
        }
        Ok(bindings)
    }

    fn is_of_type(&self, object: ObjectId, ty: &Type) -> bool {
        let types = &self.object_types[object as usize];
        ty.names().iter().any(|name| types.contains(name.as_str()))
    }

    /// The objects of `ty`, in id order.
    fn objects_of(&self, ty: &Type) -> std::borrow::Cow<'_, [ObjectId]> {
        let list = |name: &Name| {
            self.objects_by_type
                .get(name.as_str())
                .map_or(&[][..], Vec::as_slice)
        };
        match ty.names() {
            [name] => std::borrow::Cow::Borrowed(list(name)),
            names => {
                let mut objects: Vec<ObjectId> = names.iter().flat_map(list).copied().collect();
                objects.sort_unstable();
                objects.dedup();
                std::borrow::Cow::Owned(objects)
            }
        }
    }

    fn ground_fact(&self, predicate: &Name, args: &[Name]) -> Option<Fact> {
        let id = *self.predicate_ids.get(predicate.as_str())?;
        let mut fact = Vec::with_capacity(args.len() + 1);
        fact.push(id);
        fact.extend(self.ground_names(args)?);
        Some(fact.into_boxed_slice())
    }

    fn term_object(&self, term: &Term, bindings: &Bindings<'_>) -> Option<ObjectId> {
        match term {
            Term::Variable(variable) => bindings
                .iter()
                .rev()
                .find(|(name, _)| *name == variable.name)
                .map(|(_, id)| *id),
            Term::Constant(name) => self.object_ids.get(name.as_str()).copied(),
        }
    }

    fn ground_atom(&self, atom: &Atom, bindings: &Bindings<'_>) -> Option<Fact> {
        let id = *self.predicate_ids.get(atom.predicate.as_str())?;
        let mut fact = Vec::with_capacity(atom.args.len() + 1);
        fact.push(id);
        for arg in &atom.args {
            fact.push(self.term_object(arg, bindings)?);
        }
        Some(fact.into_boxed_slice())
    }

    fn atom_holds(&self, atom: &Atom, bindings: &Bindings<'_>, state: &State) -> bool {
        let Some(&id) = self.predicate_ids.get(atom.predicate.as_str()) else {
            return false;
        };
        // Grounded on the stack: this is the validator's innermost call.
        let mut buffer = [0u32; 8];
        let owned;
        let fact: &[u32] = if atom.args.len() < buffer.len() {
            buffer[0] = id;
            for (slot, arg) in buffer[1..].iter_mut().zip(&atom.args) {
                let Some(object) = self.term_object(arg, bindings) else {
                    return false;
                };
                *slot = object;
            }
            &buffer[..=atom.args.len()]
        } else {
            let Some(fact) = self.ground_atom(atom, bindings) else {
                return false;
            };
            owned = fact;
            &owned
        };
        if self.is_derived[id as usize] {
            state.derived.contains(fact)
        } else {
            state.facts.contains(fact)
        }
    }

    fn holds(&self, formula: &'a Formula, bindings: &Bindings<'a>, state: &State) -> bool {
        match formula {
            Formula::Atom(atom) => self.atom_holds(atom, bindings, state),
            Formula::Equality { left, right, .. } => {
                match (
                    self.term_object(left, bindings),
                    self.term_object(right, bindings),
                ) {
                    (Some(a), Some(b)) => a == b,
                    _ => false,
                }
            }
            Formula::Not { formula, .. } => !self.holds(formula, bindings, state),
            Formula::And { formulas, .. } => {
                formulas.iter().all(|f| self.holds(f, bindings, state))
            }
            Formula::Or { formulas, .. } => formulas.iter().any(|f| self.holds(f, bindings, state)),
            Formula::Imply {
                condition,
                consequence,
                ..
            } => {
                !self.holds(condition, bindings, state) || self.holds(consequence, bindings, state)
            }
            #[cfg(test)]
            Formula::Exists {
                variables, formula, ..
            } if self.naively => self
                .bindings_of(variables, bindings)
                .any(|inner| self.holds(formula, &inner, state)),
            #[cfg(test)]
            Formula::Forall {
                variables, formula, ..
            } if self.naively => self
                .bindings_of(variables, bindings)
                .all(|inner| self.holds(formula, &inner, state)),
            Formula::Exists { .. } | Formula::Forall { .. } => {
                self.quantified_holds(formula, bindings, state)
            }
        }
    }

    /// An `exists` or a `forall` (with the same quantifiers directly inside it), as a search
    /// for a witness: of the body, for `exists`; of its negation, for `forall`. The body is split
    /// into conjuncts and the variables are bound one at a time; each conjunct is judged as soon
    /// as its variables are bound, so a false one prunes every binding of the variables after
    /// it instead of being judged once per binding of all of them.
    fn quantified_holds(
        &self,
        formula: &'a Formula,
        bindings: &Bindings<'a>,
        state: &State,
    ) -> bool {
        let universal = matches!(formula, Formula::Forall { .. });
        let mut variables: Vec<&'a TypedVariable> = Vec::new();
        let mut body = formula;
        loop {
            match body {
                Formula::Exists {
                    variables: more,
                    formula,
                    ..
                } if !universal => {
                    variables.extend(more);
                    body = formula;
                }
                Formula::Forall {
                    variables: more,
                    formula,
                    ..
                } if universal => {
                    variables.extend(more);
                    body = formula;
                }
                _ => break,
            }
        }
        let mut witness = Vec::new();
        split(body, !universal, &mut witness);
        let conjuncts: Vec<Conjunct<'a>> = witness
            .into_iter()
            .map(|(formula, holds)| Conjunct {
                formula,
                holds,
                bound_after: variables
                    .iter()
                    .rposition(|variable| mentions(formula, &variable.item.name))
                    .map_or(0, |position| position + 1),
            })
            .collect();
        let domains: Vec<std::borrow::Cow<'_, [ObjectId]>> = variables
            .iter()
            .map(|variable| self.objects_of(&variable.ty))
            .collect();
        let mut inner = bindings.clone();
        let search = Witness {
            variables: &variables,
            domains: &domains,
            conjuncts: &conjuncts,
        };
        let found = self.find_witness(&search, 0, &mut inner, state);
        found != universal
    }

    /// Whether `inner`, with the first `depth` variables of `search` bound, extends to a
    /// binding of them all under which every conjunct is as it must be.
    fn find_witness(
        &self,
        search: &Witness<'a, '_>,
        depth: usize,
        inner: &mut Bindings<'a>,
        state: &State,
    ) -> bool {
        for conjunct in search.conjuncts {
            if conjunct.bound_after == depth
                && self.holds(conjunct.formula, inner, state) != conjunct.holds
            {
                return false;
            }
        }
        let Some(variable) = search.variables.get(depth) else {
            return true;
        };
        for &object in search.domains[depth].iter() {
            inner.push((variable.item.name.as_str(), object));
            let found = self.find_witness(search, depth + 1, inner, state);
            inner.pop();
            if found {
                return true;
            }
        }
        false
    }

    /// Whether `test` holds for some extension of `outer` binding `variables` to objects of
    /// their types: [`Self::bindings_of`] without a new vector per binding.
    fn any_binding(
        &self,
        variables: &'a [TypedVariable],
        outer: &Bindings<'a>,
        mut test: impl FnMut(&Bindings<'a>) -> bool,
    ) -> bool {
        let domains: Vec<std::borrow::Cow<'_, [ObjectId]>> = variables
            .iter()
            .map(|variable| self.objects_of(&variable.ty))
            .collect();
        if domains.iter().any(|objects| objects.is_empty()) {
            return false;
        }
        let mut inner = outer.clone();
        inner.extend(
            variables
                .iter()
                .zip(&domains)
                .map(|(variable, objects)| (variable.item.name.as_str(), objects[0])),
        );
        // An odometer over the domains, the first variable turning fastest.
        let mut digits = vec![0usize; variables.len()];
        loop {
            if test(&inner) {
                return true;
            }
            let mut position = 0;
            loop {
                if position == digits.len() {
                    return false;
                }
                digits[position] += 1;
                let objects = &domains[position];
                if digits[position] < objects.len() {
                    inner[outer.len() + position].1 = objects[digits[position]];
                    break;
                }
                digits[position] = 0;
                inner[outer.len() + position].1 = objects[0];
                position += 1;
            }
        }
    }

    /// Every extension of `outer` that binds `variables` to objects of their types.
    fn bindings_of(
        &self,
        variables: &'a [TypedVariable],
        outer: &Bindings<'a>,
    ) -> impl Iterator<Item = Bindings<'a>> + '_ {
        let domains: Vec<std::borrow::Cow<'_, [ObjectId]>> = variables
            .iter()
            .map(|variable| self.objects_of(&variable.ty))
            .collect();
        let total: usize = domains.iter().map(|objects| objects.len()).product();
        let outer = outer.clone();
        (0..total).map(move |mut index| {
            let mut bindings = outer.clone();
            for (variable, objects) in variables.iter().zip(&domains) {
                bindings.push((variable.item.name.as_str(), objects[index % objects.len()]));
                index /= objects.len();
            }
            bindings
        })
    }

    /// The first literal that makes `formula` false, grounded; `None` if it holds.
    fn explain(
        &self,
        formula: &'a Formula,
        bindings: &Bindings<'a>,
        state: &State,
        quantified: &mut Vec<String>,
    ) -> Option<Reason> {
        if self.holds(formula, bindings, state) {
            return None;
        }
        let leaf = |formula: &Formula| Reason {
            literal: substitute(formula, bindings, self).to_string(),
            bindings: quantified.clone(),
        };
        match formula {
            Formula::And { formulas, .. } => formulas
                .iter()
                .find_map(|f| self.explain(f, bindings, state, quantified)),
            Formula::Imply { consequence, .. } => {
                self.explain(consequence, bindings, state, quantified)
            }
            Formula::Forall {
                variables,
                formula: body,
                ..
            } => {
                let failing = self
                    .bindings_of(variables, bindings)
                    .find(|inner| !self.holds(body, inner, state))?;
                for (name, id) in &failing[bindings.len()..] {
                    quantified.push(format!("?{name} = {}", self.object_names[*id as usize]));
                }
                self.explain(body, &failing, state, quantified)
            }
            Formula::Not { formula: inner, .. } if !matches!(**inner, Formula::Atom(_)) => {
                Some(leaf(formula))
            }
            _ => Some(leaf(formula)),
        }
    }

    /// The goal's failing literals: each false conjunct of a top-level `and`.
    fn unmet_goals(&self, goal: &'a Formula, state: &State) -> Vec<Reason> {
        let conjuncts: Vec<&Formula> = match goal {
            Formula::And { formulas, .. } => formulas.iter().collect(),
            other => vec![other],
        };
        conjuncts
            .into_iter()
            .filter_map(|conjunct| self.explain(conjunct, &Vec::new(), state, &mut Vec::new()))
            .collect()
    }

    /// Gathers the effect's adds, deletes and cost, every condition judged in `state`.
    fn collect(
        &self,
        effect: &'a Effect,
        bindings: &mut Bindings<'a>,
        state: &State,
        changes: &mut Changes<'a>,
    ) -> Result<(), String> {
        match effect {
            Effect::And { effects, .. } => {
                for effect in effects {
                    self.collect(effect, bindings, state, changes)?;
                }
            }
            Effect::Add(atom) => changes.adds.extend(self.ground_atom(atom, bindings)),
            Effect::Delete { atom, .. } => changes.deletes.extend(self.ground_atom(atom, bindings)),
            Effect::Forall {
                variables, effect, ..
            } => {
                for mut inner in self.bindings_of(variables, bindings) {
                    self.collect(effect, &mut inner, state, changes)?;
                }
            }
            Effect::When {
                condition, effect, ..
            } => {
                if self.holds(condition, bindings, state) {
                    self.collect(effect, bindings, state, changes)?;
                }
            }
            Effect::Increase {
                function, amount, ..
            } => {
                let amount = self.numeric_value(amount, bindings, state)?;
                let key = self.fluent_key(function, bindings);
                if !state.values.contains_key(&key) {
                    return Err(self.fluent_text(&key));
                }
                if key.0 == "total-cost" {
                    changes.cost += amount;
                }
                changes.increases.push((key, amount));
            }
        }
        Ok(())
    }

    fn fluent_key(&self, term: &'a FunctionTerm, bindings: &Bindings<'_>) -> FluentKey<'a> {
        let args: Option<Vec<ObjectId>> = term
            .args
            .iter()
            .map(|arg| self.term_object(arg, bindings))
            .collect();
        (term.function.as_str(), args.unwrap_or_default())
    }

    fn fluent_text(&self, key: &FluentKey<'_>) -> String {
        let mut text = format!("({}", key.0);
        for &id in &key.1 {
            text.push(' ');
            text.push_str(self.object_names[id as usize]);
        }
        text.push(')');
        text
    }

    /// The value of a numeric expression in `state`; the ground term without a value is the error.
    fn numeric_value(
        &self,
        expression: &'a NumericExpression,
        bindings: &Bindings<'_>,
        state: &State<'a>,
    ) -> Result<f64, String> {
        match expression {
            NumericExpression::Number { value, .. } => Ok(*value),
            NumericExpression::Function(term) => {
                let key = self.fluent_key(term, bindings);
                state
                    .values
                    .get(&key)
                    .copied()
                    .ok_or_else(|| self.fluent_text(&key))
            }
            NumericExpression::Operation {
                operator,
                left,
                right,
                ..
            } => {
                let left = self.numeric_value(left, bindings, state)?;
                let right = self.numeric_value(right, bindings, state)?;
                Ok(match operator {
                    ArithmeticOperator::Add => left + right,
                    ArithmeticOperator::Subtract => left - right,
                    ArithmeticOperator::Multiply => left * right,
                    ArithmeticOperator::Divide => left / right,
                })
            }
        }
    }

    /// Deletes, then adds; re-derives. Returns the facts that changed, as text.
    fn apply(
        &self,
        state: &mut State,
        adds: Vec<Fact>,
        deletes: Vec<Fact>,
    ) -> (Vec<String>, Vec<String>) {
        let mut deleted = Vec::new();
        for fact in &deletes {
            if state.facts.remove(fact) {
                deleted.push(fact.clone());
            }
        }
        let mut added = Vec::new();
        for fact in adds {
            if let Some(position) = deleted.iter().position(|d| *d == fact) {
                deleted.swap_remove(position);
                state.facts.insert(fact);
            } else if state.facts.insert(fact.clone()) {
                added.push(fact);
            }
        }
        if !self.derived.is_empty() {
            self.derive(state);
        }
        (
            added.iter().map(|f| self.fact_text(f)).collect(),
            deleted.iter().map(|f| self.fact_text(f)).collect(),
        )
    }

    fn fact_text(&self, fact: &[u32]) -> String {
        let mut text = format!("({}", self.predicate_names[fact[0] as usize]);
        for &id in &fact[1..] {
            text.push(' ');
            text.push_str(self.object_names[id as usize]);
        }
        text.push(')');
        text
    }

    /// Recomputes the derived facts of `state`: each stratum to its least fixpoint in turn.
    ///
    /// Semi-naive at the level of rules: after a stratum's first round, only the rules whose
    /// body reads a predicate that gained facts in the last round are evaluated again. Lower
    /// strata and basic facts are fixed by then, so no other rule can derive anything new.
    fn derive(&self, state: &mut State) {
        #[cfg(test)]
        if self.naively {
            return self.derive_naively(state);
        }
        state.derived.clear();
        let Some(strata) = &self.strata else { return };
        for stratum in strata {
            let mut grown: Option<HashSet<&str>> = None;
            loop {
                let mut new = Vec::new();
                for rule in stratum {
                    let reads_grown = |grown: &HashSet<&str>| {
                        let mut reads = false;
                        uses(&rule.formula, true, &mut |name, _| {
                            reads |= grown.contains(name);
                        });
                        reads
                    };
                    if grown.as_ref().is_some_and(|grown| !reads_grown(grown)) {
                        continue;
                    }
                    self.derive_rule(rule, state, &mut new);
                }
                if new.is_empty() {
                    break;
                }
                grown = Some(
                    new.iter()
                        .map(|fact: &Fact| self.predicate_names[fact[0] as usize])
                        .collect(),
                );
                state.derived.extend(new);
            }
        }
    }

    /// Pushes onto `new` each fact `rule` derives in `state` that `state` lacks.
    fn derive_rule(&self, rule: &'a DerivedPredicate, state: &State, new: &mut Vec<Fact>) {
        let Some(&id) = self.predicate_ids.get(rule.predicate.as_str()) else {
            return;
        };
        self.any_binding(&rule.parameters, &Vec::new(), |bindings| {
            let mut fact = Vec::with_capacity(bindings.len() + 1);
            fact.push(id);
            fact.extend(bindings.iter().map(|(_, object)| *object));
            if !state.derived.contains(fact.as_slice())
                && self.holds(&rule.formula, bindings, state)
            {
                new.push(fact.into_boxed_slice());
            }
            false
        });
    }

    /// [`Self::derive`] as it was: every rule of a stratum over all its bindings in every
    /// round. The tests' oracle.
    #[cfg(test)]
    fn derive_naively(&self, state: &mut State) {
        state.derived.clear();
        let Some(strata) = &self.strata else { return };
        for stratum in strata {
            loop {
                let mut new = Vec::new();
                for rule in stratum {
                    let Some(&id) = self.predicate_ids.get(rule.predicate.as_str()) else {
                        continue;
                    };
                    for bindings in self.bindings_of(&rule.parameters, &Vec::new()) {
                        let mut fact = vec![id];
                        fact.extend(bindings.iter().map(|(_, object)| *object));
                        let fact = fact.into_boxed_slice();
                        if !state.derived.contains(&fact)
                            && self.holds(&rule.formula, &bindings, state)
                        {
                            new.push(fact);
                        }
                    }
                }
                if new.is_empty() {
                    break;
                }
                state.derived.extend(new);
            }
        }
    }
}

#[derive(Default)]
struct Changes<'a> {
    adds: Vec<Fact>,
    deletes: Vec<Fact>,
    /// Increases of numeric fluents, each computed in the state before the action.
    increases: Vec<(FluentKey<'a>, f64)>,
    /// The part of them that goes to `(total-cost)`.
    cost: f64,
}

fn effects_increase_cost(domain: &Domain) -> bool {
    fn increases(effect: &Effect) -> bool {
        match effect {
            Effect::And { effects, .. } => effects.iter().any(increases),
            Effect::Forall { effect, .. } | Effect::When { effect, .. } => increases(effect),
            Effect::Increase { function, .. } => function.function.as_str() == "total-cost",
            Effect::Add(_) | Effect::Delete { .. } => false,
        }
    }
    domain
        .actions
        .iter()
        .filter_map(|action| action.effect.as_ref())
        .any(increases)
}

/// The formula with bound variables replaced by their objects, for messages.
fn substitute(formula: &Formula, bindings: &Bindings<'_>, validator: &Validator<'_>) -> Formula {
    formula.map_terms(&|term: &Term| match term {
        Term::Variable(variable) => bindings
            .iter()
            .rev()
            .find(|(name, _)| *name == variable.name)
            .map_or_else(
                || term.clone(),
                |(_, id)| Term::Constant(Name::new(validator.object_names[*id as usize])),
            ),
        constant => constant.clone(),
    })
}

/// Orders the derived predicates into strata: a predicate's stratum is at least that of every
/// derived predicate its body uses, and above that of every one it uses under negation.
/// `None` when negation runs through a cycle.
fn stratify<'a>(
    domain: &'a Domain,
    derived: &HashSet<&'a str>,
) -> Option<Vec<Vec<&'a DerivedPredicate>>> {
    let mut dependencies: Vec<(&str, &str, bool)> = Vec::new();
    for rule in &domain.derived {
        uses(&rule.formula, true, &mut |name, positive| {
            if derived.contains(name) {
                dependencies.push((rule.predicate.as_str(), name, positive));
            }
        });
    }
    let mut level: HashMap<&str, usize> = derived.iter().map(|&name| (name, 0)).collect();
    let limit = derived.len() + 1;
    loop {
        let mut changed = false;
        for &(head, body, positive) in &dependencies {
            let needed = level[body] + usize::from(!positive);
            if level[head] < needed {
                if needed > limit {
                    return None;
                }
                level.insert(head, needed);
                changed = true;
            }
        }
        if !changed {
            break;
        }
    }
    let top = level.values().copied().max().unwrap_or(0);
    let mut strata = vec![Vec::new(); top + 1];
    for rule in &domain.derived {
        strata[level[rule.predicate.as_str()]].push(rule);
    }
    Some(strata)
}

/// A conjunct of a quantifier's witness: `formula` must be `holds`, and can be judged once the
/// first `bound_after` quantified variables are bound.
struct Conjunct<'a> {
    formula: &'a Formula,
    holds: bool,
    bound_after: usize,
}

/// What [`Validator::find_witness`] searches: a binding of `variables`, each over its domain,
/// that makes every conjunct as it must be.
struct Witness<'a, 'v> {
    variables: &'v [&'a TypedVariable],
    domains: &'v [std::borrow::Cow<'v, [ObjectId]>],
    conjuncts: &'v [Conjunct<'a>],
}

/// Splits "`formula` is `holds`" into conjuncts, each a formula and what it must be: through
/// `and`, and through `or` and `imply` where they must be false, and through `not`.
fn split<'a>(formula: &'a Formula, holds: bool, conjuncts: &mut Vec<(&'a Formula, bool)>) {
    match formula {
        Formula::And { formulas, .. } if holds => {
            for formula in formulas {
                split(formula, true, conjuncts);
            }
        }
        Formula::Or { formulas, .. } if !holds => {
            for formula in formulas {
                split(formula, false, conjuncts);
            }
        }
        Formula::Imply {
            condition,
            consequence,
            ..
        } if !holds => {
            split(condition, true, conjuncts);
            split(consequence, false, conjuncts);
        }
        Formula::Not { formula, .. } => split(formula, !holds, conjuncts),
        _ => conjuncts.push((formula, holds)),
    }
}

/// Whether variable `name` occurs in `formula` (bound inside it or not: erring that way only
/// judges a conjunct later).
fn mentions(formula: &Formula, name: &str) -> bool {
    let is = |term: &Term| matches!(term, Term::Variable(variable) if variable.name == name);
    match formula {
        Formula::Atom(atom) => atom.args.iter().any(is),
        Formula::Equality { left, right, .. } => is(left) || is(right),
        Formula::Not { formula, .. } => mentions(formula, name),
        Formula::And { formulas, .. } | Formula::Or { formulas, .. } => {
            formulas.iter().any(|formula| mentions(formula, name))
        }
        Formula::Imply {
            condition,
            consequence,
            ..
        } => mentions(condition, name) || mentions(consequence, name),
        Formula::Exists { formula, .. } | Formula::Forall { formula, .. } => {
            mentions(formula, name)
        }
    }
}

/// Calls `visit(predicate, positive)` for each atom of `formula`, with its polarity.
fn uses<'f>(formula: &'f Formula, positive: bool, visit: &mut impl FnMut(&'f str, bool)) {
    match formula {
        Formula::Atom(atom) => visit(atom.predicate.as_str(), positive),
        Formula::Equality { .. } => {}
        Formula::Not { formula, .. } => uses(formula, !positive, visit),
        Formula::And { formulas, .. } | Formula::Or { formulas, .. } => {
            for formula in formulas {
                uses(formula, positive, visit);
            }
        }
        Formula::Imply {
            condition,
            consequence,
            ..
        } => {
            uses(condition, !positive, visit);
            uses(consequence, positive, visit);
        }
        Formula::Exists { formula, .. } | Formula::Forall { formula, .. } => {
            uses(formula, positive, visit)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::planner::{solve, Options};
    use crate::search::Outcome;
    use std::path::Path;

    /// On plans for the benchmark domains with derived predicates, the fast evaluation derives
    /// the same facts as the naive one in every state of the plan, and gives the same verdict.
    #[test]
    fn fast_derivation_equals_the_naive_one_on_real_plans() {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../shared/benchmarks");
        if !dir.is_dir() {
            eprintln!("SKIPPED: no benchmarks at {}", dir.display());
            return;
        }
        let read = |path: &Path| std::fs::read_to_string(path).expect("readable");
        let mut states = 0;
        for (folder, problems) in [
            ("philosophers", ["p01-phil2", "p03-phil4", "p06-phil7"]),
            (
                "psr-middle",
                [
                    "p01-s17-n2-l2-f30",
                    "p05-s34-n3-l2-f50",
                    "p09-s42-n3-l4-f50",
                ],
            ),
        ] {
            let domain =
                crate::parse_domain(&read(&dir.join(folder).join("domain.pddl"))).expect("parses");
            for name in problems {
                let path = dir.join(folder).join(format!("{name}.pddl"));
                let Ok(text) = std::fs::read_to_string(&path) else {
                    panic!("{} is missing", path.display());
                };
                let problem = crate::parse_problem(&text).expect("parses");
                let options = Options {
                    alias: Some(crate::planner::Alias::LamaFirst),
                    ..Options::default()
                };
                let solution = solve(&domain, &problem, &options).expect("grounds");
                assert_eq!(solution.outcome, Outcome::Solved, "{name}");
                let fast = Validator::new(&domain, &problem);
                let mut naive = Validator::new(&domain, &problem);
                naive.naively = true;
                assert_eq!(
                    fast.run(&solution.plan, None),
                    naive.run(&solution.plan, None),
                    "{name}"
                );
                let mut state = fast.initial_state();
                for (number, step) in solution.plan.steps.iter().enumerate() {
                    let mut again = State {
                        facts: state.facts.clone(),
                        derived: HashSet::default(),
                        values: state.values.clone(),
                    };
                    naive.derive(&mut again);
                    assert_eq!(state.derived, again.derived, "{name}: before step {number}");
                    states += 1;
                    let mut bindings = fast
                        .bind_step(number, &step.to_string(), step)
                        .expect("the plan binds");
                    let action = fast.actions[step.action.as_str()];
                    let mut changes = Changes::default();
                    if let Some(effect) = &action.effect {
                        fast.collect(effect, &mut bindings, &state, &mut changes)
                            .expect("no numeric fluents");
                    }
                    fast.apply(&mut state, changes.adds, changes.deletes);
                }
            }
        }
        assert!(states > 100, "only {states} states compared");
    }
}
