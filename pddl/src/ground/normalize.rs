//! Lifted normal form: every action becomes schemas whose precondition is a conjunction of
//! literals, and whose effects are single literals under a conjunctive condition.
//!
//! Negations are pushed to the literals; `imply` becomes `or`; universal quantifiers are expanded
//! over the finite objects of their type; existential ones on a conjunctive path become extra
//! parameters of the schema (in an effect condition, variables of the effect: `when (exists ?x
//! φ) e` is `forall ?x (when φ e)`), elsewhere a disjunction over the objects. Disjunctions are
//! *kept* in the condition tree: only after grounding, once static facts have decided most of
//! them, does [`instantiate`](super::instantiate) split what is left into one operator per
//! disjunct. Splitting first would blow up: assembly's `forall ?r (imply (requires ?w ?r) ...)`
//! has 2^k disjuncts lifted and one ground. Conditional effects stay conditional.
//! `(increase (total-cost) e)` becomes the schema's cost expression.

use super::objects::{ObjectId, Universe};
use super::GroundError;
use crate::ast::*;
use crate::deadline::Poll;
use rustc_hash::FxHashMap as HashMap;

/// A variable's index in a schema's binding, or an object.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub(crate) enum Arg {
    Var(u32),
    Object(ObjectId),
}

impl Arg {
    /// The object this argument denotes under `binding` (indexed by variable).
    pub fn resolve(self, binding: &[u32]) -> ObjectId {
        match self {
            Arg::Object(object) => object,
            Arg::Var(variable) => binding[variable as usize],
        }
    }
}

/// An atom with variables.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub(crate) struct LiftedAtom {
    pub predicate: u32,
    pub args: Vec<Arg>,
}

/// A literal of a normalized condition.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub(crate) enum Literal {
    Atom {
        atom: LiftedAtom,
        positive: bool,
    },
    Equal {
        left: Arg,
        right: Arg,
        positive: bool,
    },
}

/// The binding slot of a variable not bound yet.
pub(crate) const UNBOUND: u32 = u32::MAX;

impl Literal {
    /// For an (in)equality whose sides are both bound, whether it holds; `None` for an atom or
    /// an (in)equality with an unbound side.
    pub fn equality_under(&self, binding: &[u32]) -> Option<bool> {
        let Literal::Equal {
            left,
            right,
            positive,
        } = self
        else {
            return None;
        };
        let (left, right) = (left.resolve(binding), right.resolve(binding));
        (left != UNBOUND && right != UNBOUND).then_some((left == right) == *positive)
    }
}

/// A condition in negation normal form: literals under `and` and `or`.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub(crate) enum Condition {
    Literal(Literal),
    And(Vec<Condition>),
    Or(Vec<Condition>),
}

impl Condition {
    /// The literals every satisfying binding must make true: those on a path of `and`s.
    pub fn conjunctive_literals(&self) -> Vec<&Literal> {
        let mut literals = Vec::new();
        let mut pending = vec![self];
        while let Some(condition) = pending.pop() {
            match condition {
                Condition::Literal(literal) => literals.push(literal),
                Condition::And(parts) => pending.extend(parts),
                Condition::Or(_) => {}
            }
        }
        literals
    }

    fn and(parts: Vec<Condition>) -> Condition {
        match <[Condition; 1]>::try_from(parts) {
            Ok([only]) => only,
            Err(parts) => Condition::And(parts),
        }
    }
}

/// A variable introduced by a quantifier, with the objects it ranges over.
#[derive(Clone, Debug)]
pub(crate) struct BoundVariable {
    pub index: u32,
    pub domain: Vec<ObjectId>,
}

/// One effect literal: for every binding of `variables` where `condition` holds, `atom` is
/// added (or deleted).
#[derive(Clone, Debug)]
pub(crate) struct LiftedEffect {
    pub variables: Vec<BoundVariable>,
    pub condition: Condition,
    pub atom: LiftedAtom,
    pub add: bool,
}

/// A cost expression over a schema's variables.
#[derive(Clone, Debug)]
pub(crate) enum CostTerm {
    Number(f64),
    Function { name: String, args: Vec<Arg> },
    Operation(ArithmeticOperator, Box<CostTerm>, Box<CostTerm>),
}

/// A normalized action: conjunctive precondition, literal effects.
#[derive(Clone, Debug)]
pub(crate) struct Schema {
    pub name: String,
    /// How many leading parameters the plan prints (the rest come from `exists`).
    pub visible: usize,
    /// Each parameter's objects, in binding order.
    pub parameters: Vec<BoundVariable>,
    pub precondition: Condition,
    pub effects: Vec<LiftedEffect>,
    /// Summed `(increase (total-cost) ...)` amounts; `None` for no cost effect.
    pub cost: Vec<CostTerm>,
    /// Whether this schema is the artificial goal action (not part of any plan).
    pub artificial: bool,
    /// Whether this schema is a derived predicate's rule: its one effect is the head, and it
    /// grounds to axioms, not operators.
    pub axiom: bool,
}

/// How many slots a binding of any of `schemas` needs: one per variable index.
pub(crate) fn binding_width(schemas: &[Schema]) -> usize {
    schemas
        .iter()
        .flat_map(|schema| {
            let effect_variables = schema.effects.iter().flat_map(|e| e.variables.iter());
            schema
                .parameters
                .iter()
                .chain(effect_variables)
                .map(|v| v.index)
        })
        .max()
        .map_or(0, |max| max as usize + 1)
}

/// Disjunctive normal form beyond this many disjuncts is refused, not computed.
pub(crate) const MAX_DISJUNCTS: usize = 4096;

/// Maps variable names to arguments while walking a formula.
#[derive(Clone, Default)]
struct Scope<'a> {
    bindings: Vec<(&'a str, Arg)>,
}

impl<'a> Scope<'a> {
    fn lookup(&self, name: &str) -> Option<Arg> {
        self.bindings
            .iter()
            .rev()
            .find(|(bound, _)| *bound == name)
            .map(|(_, arg)| *arg)
    }

    fn with(&self, name: &'a str, arg: Arg) -> Scope<'a> {
        let mut inner = self.clone();
        inner.bindings.push((name, arg));
        inner
    }
}

pub(crate) struct Normalizer<'a> {
    pub universe: &'a Universe,
    pub predicates: &'a HashMap<String, u32>,
    next_variable: u32,
    /// Quantifier expansion can blow up (a `forall` over thousands of objects, nested):
    /// it polls the time limit.
    poll: &'a Poll,
}

impl<'a> Normalizer<'a> {
    pub fn new(
        universe: &'a Universe,
        predicates: &'a HashMap<String, u32>,
        poll: &'a Poll,
    ) -> Self {
        Normalizer {
            universe,
            predicates,
            poll,
            next_variable: 0,
        }
    }

    fn fresh(&mut self, ty: &Type) -> BoundVariable {
        let index = self.next_variable;
        self.next_variable += 1;
        BoundVariable {
            index,
            domain: self.universe.objects_of(ty),
        }
    }

    fn arg(&self, term: &Term, scope: &Scope<'_>) -> Result<Arg, GroundError> {
        match term {
            Term::Variable(variable) => scope
                .lookup(&variable.name)
                .ok_or_else(|| GroundError::Unbound(format!("?{}", variable.name))),
            Term::Constant(name) => self
                .universe
                .id(name.as_str())
                .map(Arg::Object)
                .ok_or_else(|| GroundError::Unbound(name.text.clone())),
        }
    }

    fn atom(&self, atom: &Atom, scope: &Scope<'_>) -> Result<LiftedAtom, GroundError> {
        let predicate = *self
            .predicates
            .get(atom.predicate.as_str())
            .ok_or_else(|| GroundError::Unbound(atom.predicate.text.clone()))?;
        let args = atom
            .args
            .iter()
            .map(|arg| self.arg(arg, scope))
            .collect::<Result<_, _>>()?;
        Ok(LiftedAtom { predicate, args })
    }

    /// The formula (negated when `!positive`) in negation normal form. `witnesses` collects the
    /// variables of existentials on a conjunctive path; `None` below a disjunction, where an
    /// existential becomes a disjunction over the objects instead.
    fn condition(
        &mut self,
        formula: &'a Formula,
        scope: &Scope<'a>,
        positive: bool,
        mut witnesses: Option<&mut Vec<BoundVariable>>,
    ) -> Result<Condition, GroundError> {
        Ok(match formula {
            Formula::Atom(atom) => Condition::Literal(Literal::Atom {
                atom: self.atom(atom, scope)?,
                positive,
            }),
            Formula::Equality { left, right, .. } => Condition::Literal(Literal::Equal {
                left: self.arg(left, scope)?,
                right: self.arg(right, scope)?,
                positive,
            }),
            Formula::Not { formula, .. } => self.condition(formula, scope, !positive, witnesses)?,
            Formula::And { formulas, .. } | Formula::Or { formulas, .. } => {
                let conjunctive = matches!(formula, Formula::And { .. }) == positive;
                let mut parts = Vec::with_capacity(formulas.len());
                for part in formulas {
                    let inner = if conjunctive {
                        witnesses.as_deref_mut()
                    } else {
                        None
                    };
                    parts.push(self.condition(part, scope, positive, inner)?);
                }
                if conjunctive {
                    Condition::and(parts)
                } else {
                    Condition::Or(parts)
                }
            }
            Formula::Imply {
                condition,
                consequence,
                ..
            } => {
                // a → b is ¬a ∨ b; negated, a ∧ ¬b.
                if positive {
                    Condition::Or(vec![
                        self.condition(condition, scope, false, None)?,
                        self.condition(consequence, scope, true, None)?,
                    ])
                } else {
                    let left = self.condition(condition, scope, true, witnesses.as_deref_mut())?;
                    let right = self.condition(consequence, scope, false, witnesses)?;
                    Condition::and(vec![left, right])
                }
            }
            Formula::Exists {
                variables,
                formula: body,
                ..
            }
            | Formula::Forall {
                variables,
                formula: body,
                ..
            } => {
                let existential = matches!(formula, Formula::Exists { .. }) == positive;
                match (existential, witnesses) {
                    (true, Some(witnesses)) => {
                        // A witness becomes a variable: a schema parameter or effect variable.
                        let mut inner = scope.clone();
                        for variable in variables {
                            let fresh = self.fresh(&variable.ty);
                            inner = inner.with(&variable.item.name, Arg::Var(fresh.index));
                            witnesses.push(fresh);
                        }
                        self.condition(body, &inner, positive, Some(witnesses))?
                    }
                    (true, None) => {
                        let mut parts = Vec::new();
                        self.expand(variables, scope, &mut |normalizer, inner| {
                            parts.push(normalizer.condition(body, inner, positive, None)?);
                            Ok(())
                        })?;
                        Condition::Or(parts)
                    }
                    (false, mut witnesses) => {
                        // Universal: one copy of the body per binding, all of them required.
                        let mut parts = Vec::new();
                        self.expand(variables, scope, &mut |normalizer, inner| {
                            parts.push(normalizer.condition(
                                body,
                                inner,
                                positive,
                                witnesses.as_deref_mut(),
                            )?);
                            Ok(())
                        })?;
                        Condition::and(parts)
                    }
                }
            }
        })
    }

    /// Calls `visit` with the scope extended by every binding of `variables` to objects.
    fn expand(
        &mut self,
        variables: &'a [TypedVariable],
        scope: &Scope<'a>,
        visit: &mut dyn FnMut(&mut Self, &Scope<'a>) -> Result<(), GroundError>,
    ) -> Result<(), GroundError> {
        let Some((first, rest)) = variables.split_first() else {
            return visit(self, scope);
        };
        for object in self.universe.objects_of(&first.ty) {
            self.poll.tick()?;
            let inner = scope.with(&first.item.name, Arg::Object(object));
            self.expand(rest, &inner, visit)?;
        }
        Ok(())
    }

    /// Normalizes an action into its schema.
    pub fn action(&mut self, action: &'a Action) -> Result<Schema, GroundError> {
        self.next_variable = 0;
        let mut scope = Scope::default();
        let mut parameters = Vec::new();
        for parameter in &action.parameters {
            let fresh = self.fresh(&parameter.ty);
            scope = scope.with(&parameter.item.name, Arg::Var(fresh.index));
            parameters.push(fresh);
        }
        let mut effects = Vec::new();
        let mut cost = Vec::new();
        if let Some(effect) = &action.effect {
            self.effect(effect, &scope, &[], &[], &mut effects, &mut cost)?;
        }
        let mut witnesses = Vec::new();
        let precondition = match &action.precondition {
            Some(precondition) => {
                self.condition(precondition, &scope, true, Some(&mut witnesses))?
            }
            None => Condition::And(Vec::new()),
        };
        parameters.extend(witnesses);
        Ok(Schema {
            name: action.name.text.clone(),
            visible: action.parameters.len(),
            parameters,
            precondition,
            effects,
            cost,
            artificial: false,
            axiom: false,
        })
    }

    /// A derived predicate's rule as a schema whose one effect adds the head: relaxed
    /// reachability then treats it as an action, and grounding turns it into axioms. The body's
    /// existential witnesses become extra parameters, as for a precondition.
    pub fn axiom(&mut self, rule: &'a DerivedPredicate) -> Result<Schema, GroundError> {
        self.next_variable = 0;
        let mut scope = Scope::default();
        let mut parameters = Vec::new();
        let mut head = Vec::new();
        for parameter in &rule.parameters {
            let fresh = self.fresh(&parameter.ty);
            scope = scope.with(&parameter.item.name, Arg::Var(fresh.index));
            head.push(Arg::Var(fresh.index));
            parameters.push(fresh);
        }
        let predicate = *self
            .predicates
            .get(rule.predicate.as_str())
            .ok_or_else(|| GroundError::Unbound(rule.predicate.text.clone()))?;
        let mut witnesses = Vec::new();
        let precondition = self.condition(&rule.formula, &scope, true, Some(&mut witnesses))?;
        parameters.extend(witnesses);
        Ok(Schema {
            name: rule.predicate.text.clone(),
            visible: rule.parameters.len(),
            parameters,
            precondition,
            effects: vec![LiftedEffect {
                variables: Vec::new(),
                condition: Condition::And(Vec::new()),
                atom: LiftedAtom {
                    predicate,
                    args: head,
                },
                add: true,
            }],
            cost: Vec::new(),
            artificial: false,
            axiom: true,
        })
    }

    /// The goal as an artificial schema adding `goal_predicate`; its parameters are the goal's
    /// existential witnesses.
    pub fn goal(&mut self, goal: &'a Formula, goal_predicate: u32) -> Result<Schema, GroundError> {
        self.next_variable = 0;
        let mut witnesses = Vec::new();
        let precondition = self.condition(goal, &Scope::default(), true, Some(&mut witnesses))?;
        Ok(Schema {
            name: "goal".into(),
            visible: 0,
            parameters: witnesses,
            precondition,
            effects: vec![LiftedEffect {
                variables: Vec::new(),
                condition: Condition::And(Vec::new()),
                atom: LiftedAtom {
                    predicate: goal_predicate,
                    args: Vec::new(),
                },
                add: true,
            }],
            cost: Vec::new(),
            artificial: true,
            axiom: false,
        })
    }

    /// Flattens an effect under `condition`, with the effect variables bound so far.
    fn effect(
        &mut self,
        effect: &'a Effect,
        scope: &Scope<'a>,
        variables: &[BoundVariable],
        condition: &[Condition],
        out: &mut Vec<LiftedEffect>,
        cost: &mut Vec<CostTerm>,
    ) -> Result<(), GroundError> {
        match effect {
            Effect::And { effects, .. } => {
                for effect in effects {
                    self.effect(effect, scope, variables, condition, out, cost)?;
                }
            }
            Effect::Add(atom) | Effect::Delete { atom, .. } => out.push(LiftedEffect {
                variables: variables.to_vec(),
                condition: Condition::and(condition.to_vec()),
                atom: self.atom(atom, scope)?,
                add: matches!(effect, Effect::Add(_)),
            }),
            Effect::Forall {
                variables: quantified,
                effect,
                ..
            } => {
                let mut inner = scope.clone();
                let mut bound = variables.to_vec();
                for variable in quantified {
                    let fresh = self.fresh(&variable.ty);
                    inner = inner.with(&variable.item.name, Arg::Var(fresh.index));
                    bound.push(fresh);
                }
                self.effect(effect, &inner, &bound, condition, out, cost)?;
            }
            Effect::When {
                condition: when,
                effect,
                ..
            } => {
                let mut bound = variables.to_vec();
                let when = self.condition(when, scope, true, Some(&mut bound))?;
                let mut condition = condition.to_vec();
                condition.push(when);
                self.effect(effect, scope, &bound, &condition, out, cost)?;
            }
            Effect::Increase {
                function, amount, ..
            } => {
                if function.function.as_str() != "total-cost" {
                    return Err(GroundError::Unsupported(format!(
                        "numeric effect on `{}`: the planner supports only `(increase (total-cost) ...)`",
                        function.function
                    )));
                }
                if !condition.is_empty() || !variables.is_empty() {
                    return Err(GroundError::Unsupported(
                        "a cost increase under `when` or `forall`".into(),
                    ));
                }
                cost.push(self.cost_term(amount, scope)?);
            }
        }
        Ok(())
    }

    fn cost_term(
        &self,
        expression: &NumericExpression,
        scope: &Scope<'_>,
    ) -> Result<CostTerm, GroundError> {
        Ok(match expression {
            NumericExpression::Number { value, .. } => CostTerm::Number(*value),
            NumericExpression::Function(term) => CostTerm::Function {
                name: term.function.text.clone(),
                args: term
                    .args
                    .iter()
                    .map(|arg| self.arg(arg, scope))
                    .collect::<Result<_, _>>()?,
            },
            NumericExpression::Operation {
                operator,
                left,
                right,
                ..
            } => CostTerm::Operation(
                *operator,
                Box::new(self.cost_term(left, scope)?),
                Box::new(self.cost_term(right, scope)?),
            ),
        })
    }
}
