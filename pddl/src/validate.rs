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
    /// The derived predicates' rules, grouped by stratum, lowest first.
    strata: Option<Vec<Vec<&'a DerivedPredicate>>>,
    derived: HashSet<&'a str>,
    /// Whether costs come from `(increase (total-cost) ...)` rather than counting steps.
    general_cost: bool,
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
            strata: None,
            derived: domain
                .derived
                .iter()
                .map(|d| d.predicate.as_str())
                .collect(),
            general_cost: problem.metric.is_some() || effects_increase_cost(domain),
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

    fn objects_of(&self, ty: &Type) -> impl Iterator<Item = ObjectId> + '_ {
        let ty = ty.clone();
        (0..self.object_names.len() as ObjectId).filter(move |&id| self.is_of_type(id, &ty))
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
        let Some(fact) = self.ground_atom(atom, bindings) else {
            return false;
        };
        if self.derived.contains(atom.predicate.as_str()) {
            state.derived.contains(&fact)
        } else {
            state.facts.contains(&fact)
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
            Formula::Exists {
                variables, formula, ..
            } => self
                .bindings_of(variables, bindings)
                .any(|inner| self.holds(formula, &inner, state)),
            Formula::Forall {
                variables, formula, ..
            } => self
                .bindings_of(variables, bindings)
                .all(|inner| self.holds(formula, &inner, state)),
        }
    }

    /// Every extension of `outer` that binds `variables` to objects of their types.
    fn bindings_of(
        &self,
        variables: &'a [TypedVariable],
        outer: &Bindings<'a>,
    ) -> impl Iterator<Item = Bindings<'a>> + '_ {
        let domains: Vec<Vec<ObjectId>> = variables
            .iter()
            .map(|variable| self.objects_of(&variable.ty).collect())
            .collect();
        let total: usize = domains.iter().map(Vec::len).product();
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
    fn derive(&self, state: &mut State) {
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
