//! Ground operators for the reachable bindings, with static facts folded away.
//!
//! A predicate no action changes is static: its literals are decided here, once, and never
//! reach the task. A negative literal on an atom that can never become true is dropped; a
//! conditional effect whose condition needs such an atom is dropped.

use super::normalize::{
    binding_width, Condition, CostTerm, LiftedAtom, Literal, Schema, MAX_DISJUNCTS,
};
use super::objects::Universe;
use super::reachability::{ground_over, GroundAtom, Reachable};
use super::{GroundError, GroundStats, Grounded};
use crate::ast::{ArithmeticOperator, InitElement, Optimization, Problem};
use crate::deadline::Poll;
use crate::task::{Axiom, ConditionalEffect, FactId, Operator, Task};
use rustc_hash::{FxHashMap as HashMap, FxHashSet as HashSet};

pub(crate) fn build(
    schemas: &[Schema],
    universe: &Universe,
    problem: &Problem,
    predicate_names: &[String],
    goal_predicate: u32,
    reachable: Reachable,
    poll: &Poll,
) -> Result<Grounded, GroundError> {
    let fluent: HashSet<u32> = schemas
        .iter()
        .flat_map(|schema| schema.effects.iter().map(|effect| effect.atom.predicate))
        .collect();
    let mut fact_ids: HashMap<GroundAtom, FactId> = HashMap::default();
    let mut facts = Vec::new();
    // The goal fact is numbered last, so that it can be dropped if the goal does not need it.
    let goal_atom: GroundAtom = vec![goal_predicate].into_boxed_slice();
    let goal_last = reachable.atoms.iter().filter(|atom| **atom != goal_atom);
    let goal_fact = reachable.atoms.iter().find(|atom| **atom == goal_atom);
    for atom in goal_last.chain(goal_fact) {
        if fluent.contains(&atom[0]) {
            fact_ids.insert(atom.clone(), FactId(facts.len() as u32));
            facts.push(atom_name(atom, predicate_names, universe));
        }
    }
    let values: HashMap<(String, Vec<u32>), f64> = problem
        .init
        .iter()
        .filter_map(|element| match element {
            InitElement::Assign {
                function, value, ..
            } => {
                let args: Option<Vec<u32>> = function
                    .args
                    .iter()
                    .map(|arg| universe.id(arg.as_str()))
                    .collect();
                Some(((function.function.text.clone(), args?), *value))
            }
            _ => None,
        })
        .collect();
    let use_costs = problem.metric.as_ref().is_some_and(|metric| {
        metric.optimization == Optimization::Minimize
            && matches!(&metric.expression, crate::ast::NumericExpression::Function(term)
                if term.function.as_str() == "total-cost")
    });
    let max_variable = binding_width(schemas);
    let mut binding = vec![u32::MAX; max_variable];
    let goal_schema = schemas
        .iter()
        .position(|schema| schema.artificial)
        .expect("grounding adds the goal schema");
    // A goal that grounds to one conjunction without witnesses is the task's goal itself;
    // otherwise artificial zero-cost operators reach a goal fact, one per disjunct.
    let mut plain_goal = false;
    let mut goal = Vec::new();
    let mut negative_goal = Vec::new();
    let mut goal_unreachable = false;
    let context = Context {
        universe,
        fluent: &fluent,
        fact_ids: &fact_ids,
        initial: &reachable.initial,
        values: &values,
    };
    if schemas[goal_schema].parameters.is_empty() {
        let disjuncts = context.disjuncts(&schemas[goal_schema].precondition, &binding)?;
        match <[Disjunct; 1]>::try_from(disjuncts) {
            Ok([(positive, negative)]) => {
                plain_goal = true;
                goal = positive;
                negative_goal = negative;
            }
            Err(disjuncts) => goal_unreachable = disjuncts.is_empty(),
        }
    }
    if !plain_goal && !goal_unreachable {
        match fact_ids.get(&goal_atom) {
            Some(&fact) => goal.push(fact),
            None => goal_unreachable = true,
        }
    }
    let mut operators = Vec::new();
    let mut axioms = Vec::new();
    for (index, schema) in schemas.iter().enumerate() {
        if index == goal_schema && (plain_goal || goal_unreachable) {
            continue;
        }
        for parameters in &reachable.bindings[index] {
            poll.tick()?;
            for (parameter, &object) in schema.parameters.iter().zip(parameters.iter()) {
                binding[parameter.index as usize] = object;
            }
            if schema.axiom {
                axioms.extend(context.axioms(schema, &binding)?);
            } else {
                operators.extend(context.operators(schema, parameters, &mut binding, use_costs)?);
            }
        }
    }
    let derived: HashSet<u32> = schemas
        .iter()
        .filter(|schema| schema.axiom)
        .flat_map(|schema| schema.effects.iter().map(|effect| effect.atom.predicate))
        .collect();
    if (plain_goal || goal_unreachable) && fact_ids.remove(&goal_atom).is_some() {
        // Numbered last and used by no operator: dropping it renumbers nothing.
        facts.pop();
    }
    // Derived atoms in `:init` mean nothing: axioms alone decide them.
    let initial: Vec<FactId> = reachable
        .initial
        .iter()
        .filter(|atom| !derived.contains(&atom[0]))
        .filter_map(|atom| fact_ids.get(atom).copied())
        .collect();
    let mut task = Task {
        facts,
        operators,
        initial,
        goal,
        negative_goal,
        unit_cost: !use_costs,
        ..Task::default()
    };
    task.normalize()
        .expect("grounding only produces ids of facts it numbered");
    if let Err(error) = task.set_axioms(axioms) {
        return Err(super::task_error(&task, error));
    }
    // Mutex groups over the task's facts (static atoms were folded away).
    task.mutex_groups = reachable
        .groups
        .iter()
        .map(|group| {
            let mut facts: Vec<FactId> = group
                .iter()
                .filter_map(|a| fact_ids.get(a).copied())
                .collect();
            facts.sort_unstable();
            facts
        })
        .filter(|facts| facts.len() >= 2)
        .collect();
    // An operator whose precondition needs two facts of one mutex group can never apply
    // (Fast Downward's translator drops it too): blocks' `(stack a a)` needs `(holding a)` and
    // `(clear a)`.
    let mut group_of: HashMap<FactId, Vec<u32>> = HashMap::default();
    for (index, group) in task.mutex_groups.iter().enumerate() {
        for &fact in group {
            group_of.entry(fact).or_default().push(index as u32);
        }
    }
    task.operators.retain(|op| {
        let mut hit = HashSet::default();
        op.precondition.iter().all(|fact| {
            group_of
                .get(fact)
                .is_none_or(|groups| groups.iter().all(|&g| hit.insert(g)))
        })
    });
    // An operator that only re-adds facts its precondition already requires changes nothing:
    // logistics' truck driven from a place to itself. Search would only generate self-loops.
    task.operators.retain(|op| {
        !(op.delete.is_empty()
            && op.conditional.is_empty()
            && op
                .add
                .iter()
                .all(|f| op.precondition.binary_search(f).is_ok()))
    });
    let stats = GroundStats {
        schemas: schemas.len(),
        reachable_atoms: reachable.atoms.len(),
        facts: task.facts.len(),
        operators: task.operators.len(),
        axioms: task.axioms.len(),
        ..GroundStats::default()
    };

    Ok(Grounded {
        task,
        stats,
        goal_unreachable,
    })
}

fn atom_name(atom: &[u32], predicate_names: &[String], universe: &Universe) -> String {
    let mut name = format!("({}", predicate_names[atom[0] as usize]);
    for &object in &atom[1..] {
        name.push(' ');
        name.push_str(&universe.names[object as usize]);
    }
    name.push(')');
    name
}

/// One disjunct of a ground condition: facts that must be true, facts that must be false.
type Disjunct = (Vec<FactId>, Vec<FactId>);

/// A literal after grounding.
enum Ground {
    Known(bool),
    Fact(FactId, bool),
}

struct Context<'a> {
    universe: &'a Universe,
    fluent: &'a HashSet<u32>,
    fact_ids: &'a HashMap<GroundAtom, FactId>,
    initial: &'a HashSet<GroundAtom>,
    values: &'a HashMap<(String, Vec<u32>), f64>,
}

impl Context<'_> {
    fn ground(atom: &LiftedAtom, binding: &[u32]) -> GroundAtom {
        let mut ground = Vec::with_capacity(atom.args.len() + 1);
        ground.push(atom.predicate);
        ground.extend(atom.args.iter().map(|arg| arg.resolve(binding)));
        ground.into_boxed_slice()
    }

    /// A literal under `binding`: decided (static, equality, unreachable) or a fact condition.
    fn literal(&self, literal: &Literal, binding: &[u32]) -> Ground {
        if let Some(holds) = literal.equality_under(binding) {
            return Ground::Known(holds);
        }
        match literal {
            // Every variable is bound once a binding is instantiated, so this does not occur.
            Literal::Equal { .. } => Ground::Known(false),
            Literal::Atom { atom, positive } => {
                let ground = Self::ground(atom, binding);
                if !self.fluent.contains(&atom.predicate) {
                    return Ground::Known(self.initial.contains(&ground) == *positive);
                }
                match self.fact_ids.get(&ground) {
                    Some(&fact) => Ground::Fact(fact, *positive),
                    // Never true: the positive literal never holds, the negative always does.
                    None => Ground::Known(!*positive),
                }
            }
        }
    }

    /// The condition under `binding` in disjunctive normal form, decided literals folded away:
    /// each disjunct is (facts that must be true, facts that must be false). Empty when the
    /// condition can never hold.
    fn disjuncts(
        &self,
        condition: &Condition,
        binding: &[u32],
    ) -> Result<Vec<Disjunct>, GroundError> {
        Ok(match condition {
            Condition::Literal(literal) => match self.literal(literal, binding) {
                Ground::Known(true) => vec![(Vec::new(), Vec::new())],
                Ground::Known(false) => Vec::new(),
                Ground::Fact(fact, true) => vec![(vec![fact], Vec::new())],
                Ground::Fact(fact, false) => vec![(Vec::new(), vec![fact])],
            },
            Condition::Or(parts) => {
                let mut all = Vec::new();
                for part in parts {
                    let disjuncts = self.disjuncts(part, binding)?;
                    // A part that always holds makes the disjunction always hold.
                    if disjuncts.iter().any(|(p, n)| p.is_empty() && n.is_empty()) {
                        return Ok(vec![(Vec::new(), Vec::new())]);
                    }
                    all.extend(disjuncts);
                }
                if all.len() > MAX_DISJUNCTS {
                    return Err(GroundError::TooDisjunctive(MAX_DISJUNCTS));
                }
                all
            }
            Condition::And(parts) => {
                let mut result = vec![(Vec::new(), Vec::new())];
                for part in parts {
                    let disjuncts = self.disjuncts(part, binding)?;
                    if disjuncts.is_empty() {
                        return Ok(Vec::new());
                    }
                    if result.len() * disjuncts.len() > MAX_DISJUNCTS {
                        return Err(GroundError::TooDisjunctive(MAX_DISJUNCTS));
                    }
                    let mut next = Vec::with_capacity(result.len() * disjuncts.len());
                    for (positive, negative) in &result {
                        for (more_positive, more_negative) in &disjuncts {
                            let mut p: Vec<FactId> = positive.clone();
                            p.extend(more_positive);
                            let mut n: Vec<FactId> = negative.clone();
                            n.extend(more_negative);
                            next.push((p, n));
                        }
                    }
                    result = next;
                }
                // A disjunct needing a fact both true and false never holds.
                result
                    .into_iter()
                    .map(|(mut p, mut n)| {
                        p.sort_unstable();
                        p.dedup();
                        n.sort_unstable();
                        n.dedup();
                        (p, n)
                    })
                    .filter(|(p, n)| !p.iter().any(|fact| n.binary_search(fact).is_ok()))
                    .collect()
            }
        })
    }

    /// The ground axioms of a derived predicate's rule under `binding`: one per disjunct of its
    /// grounded body. A rule whose body folds to true derives its head unconditionally.
    fn axioms(&self, schema: &Schema, binding: &[u32]) -> Result<Vec<Axiom>, GroundError> {
        let head = Self::ground(&schema.effects[0].atom, binding);
        let Some(&head) = self.fact_ids.get(&head) else {
            return Ok(Vec::new());
        };
        Ok(self
            .disjuncts(&schema.precondition, binding)?
            .into_iter()
            .map(|(condition, negative_condition)| Axiom {
                condition,
                negative_condition,
                head,
            })
            .collect())
    }

    /// The ground operators of one binding: one per disjunct of its grounded precondition.
    fn operators(
        &self,
        schema: &Schema,
        parameters: &[u32],
        binding: &mut [u32],
        use_costs: bool,
    ) -> Result<Vec<Operator>, GroundError> {
        let disjuncts = self.disjuncts(&schema.precondition, binding)?;
        if disjuncts.is_empty() {
            return Ok(Vec::new());
        }
        let Some(template) = self.operator(schema, parameters, binding, use_costs)? else {
            return Ok(Vec::new());
        };
        Ok(disjuncts
            .into_iter()
            .map(|(precondition, negative_precondition)| Operator {
                precondition,
                negative_precondition,
                ..template.clone()
            })
            .collect())
    }

    /// The operator of one binding, its precondition left empty for [`Self::operators`].
    fn operator(
        &self,
        schema: &Schema,
        parameters: &[u32],
        binding: &mut [u32],
        use_costs: bool,
    ) -> Result<Option<Operator>, GroundError> {
        let mut name = format!("({}", schema.name);
        for &object in &parameters[..schema.visible] {
            name.push(' ');
            name.push_str(&self.universe.names[object as usize]);
        }
        name.push(')');
        let mut add = Vec::new();
        let mut delete = Vec::new();
        let mut conditional: Vec<ConditionalEffect> = Vec::new();
        for effect in &schema.effects {
            let mut grounded: Vec<(Result<Vec<Disjunct>, GroundError>, GroundAtom)> = Vec::new();
            ground_over(&effect.variables, binding, &mut |binding| {
                grounded.push((
                    self.disjuncts(&effect.condition, binding),
                    Self::ground(&effect.atom, binding),
                ));
            });
            for (disjuncts, atom) in grounded {
                let disjuncts = disjuncts?;
                let Some(&fact) = self.fact_ids.get(&atom) else {
                    // Deleting what can never hold does nothing.
                    continue;
                };
                for (mut positive, mut negative) in disjuncts {
                    // Adding a fact only where it is false, or deleting it only where it is
                    // true, is the same as doing so unconditionally (Fast Downward simplifies
                    // the same way): schedule's `(when (not (objscheduled)) (objscheduled))`.
                    if effect.add {
                        negative.retain(|&condition| condition != fact);
                    } else {
                        positive.retain(|&condition| condition != fact);
                    }
                    if positive.is_empty() && negative.is_empty() {
                        if effect.add {
                            add.push(fact)
                        } else {
                            delete.push(fact)
                        }
                        continue;
                    }
                    let slot = match conditional
                        .iter()
                        .position(|c| c.condition == positive && c.negative_condition == negative)
                    {
                        Some(slot) => slot,
                        None => {
                            conditional.push(ConditionalEffect {
                                condition: positive,
                                negative_condition: negative,
                                ..ConditionalEffect::default()
                            });
                            conditional.len() - 1
                        }
                    };
                    if effect.add {
                        conditional[slot].add.push(fact);
                    } else {
                        conditional[slot].delete.push(fact);
                    }
                }
            }
        }
        let cost = if schema.artificial {
            0
        } else if !use_costs {
            1
        } else {
            let mut total = 0.0;
            for term in &schema.cost {
                total += self
                    .cost(term, binding)
                    .ok_or_else(|| GroundError::BadCost {
                        action: name.clone(),
                        cost: "an undefined value".into(),
                    })?;
            }
            if total < 0.0 || total.fract() != 0.0 || !total.is_finite() {
                return Err(GroundError::BadCost {
                    action: name,
                    cost: total.to_string(),
                });
            }
            total as u64
        };
        Ok(Some(Operator {
            name,
            precondition: Vec::new(),
            negative_precondition: Vec::new(),
            add,
            delete,
            conditional,
            cost,
            artificial: schema.artificial,
        }))
    }

    fn cost(&self, term: &CostTerm, binding: &[u32]) -> Option<f64> {
        Some(match term {
            CostTerm::Number(value) => *value,
            CostTerm::Function { name, args } => {
                let args: Vec<u32> = args.iter().map(|arg| arg.resolve(binding)).collect();
                *self.values.get(&(name.clone(), args))?
            }
            CostTerm::Operation(operator, left, right) => {
                let (left, right) = (self.cost(left, binding)?, self.cost(right, binding)?);
                match operator {
                    ArithmeticOperator::Add => left + right,
                    ArithmeticOperator::Subtract => left - right,
                    ArithmeticOperator::Multiply => left * right,
                    ArithmeticOperator::Divide => left / right,
                }
            }
        })
    }
}
