//! Relaxed reachability: which atoms can ever hold and which schema bindings can ever apply.
//!
//! A semi-naive Datalog fixpoint, the way Fast Downward's translator explores: every newly
//! reached atom triggers the schemas with a positive precondition atom of its predicate; the
//! trigger is unified with the atom and the other positive preconditions are joined against the
//! atoms reached so far, through per-argument indexes, most-bound atom first. Each new binding
//! reaches its effects' add atoms (conditions over-approximated as true). Deletes and negative
//! literals are ignored, as the relaxation prescribes; they are judged when instantiating.

use super::normalize::{binding_width, Arg, LiftedAtom, Literal, Schema, UNBOUND};
use super::objects::{ObjectId, Universe};
use super::GroundError;
use crate::ast::{InitElement, Problem};
use crate::deadline::{OutOfTime, Poll};
use rustc_hash::{FxHashMap as HashMap, FxHashSet as HashSet};
use std::collections::VecDeque;

/// A ground atom: predicate, then argument objects.
pub(crate) type GroundAtom = Box<[u32]>;

/// What the fixpoint found.
pub(crate) struct Reachable {
    /// Every reachable atom, in the order reached (the initial atoms first).
    pub atoms: Vec<GroundAtom>,
    /// The initial atoms.
    pub initial: HashSet<GroundAtom>,
    /// Per schema, its reachable parameter bindings (objects in parameter order), in order found.
    pub bindings: Vec<Vec<Box<[ObjectId]>>>,
    /// Mutex groups among the atoms, filled in by invariant synthesis after the fixpoint.
    pub groups: Vec<Vec<GroundAtom>>,
}

struct Explorer<'a> {
    schemas: &'a [Schema],
    atoms: Vec<GroundAtom>,
    atom_set: HashSet<GroundAtom>,
    /// Per predicate, the indexes (into `atoms`) of its reached atoms.
    by_predicate: Vec<Vec<usize>>,
    /// Per predicate and argument position, the atoms with a given object there.
    by_argument: Vec<Vec<HashMap<ObjectId, Vec<usize>>>>,
    queue: VecDeque<usize>,
    /// Per predicate, the (schema, precondition atom) pairs it triggers.
    triggers: Vec<Vec<(usize, usize)>>,
    /// Per schema: its positive precondition atoms.
    positive: Vec<Vec<&'a LiftedAtom>>,
    seen: Vec<HashSet<Box<[ObjectId]>>>,
    bindings: Vec<Vec<Box<[ObjectId]>>>,
    /// Scratch binding, indexed by variable.
    binding: Vec<u32>,
    /// The time limit, polled in the joins: one trigger can join against many atoms.
    poll: &'a Poll,
}

pub(crate) fn explore<'a>(
    schemas: &'a [Schema],
    universe: &Universe,
    problem: &Problem,
    predicates: &HashMap<String, u32>,
    poll: &'a Poll,
) -> Result<Reachable, GroundError> {
    let predicate_count = predicates.len();
    let max_variable = binding_width(schemas);
    let mut explorer = Explorer {
        schemas,
        atoms: Vec::new(),
        atom_set: HashSet::default(),
        by_predicate: vec![Vec::new(); predicate_count],
        by_argument: vec![Vec::new(); predicate_count],
        queue: VecDeque::new(),
        triggers: vec![Vec::new(); predicate_count],
        positive: Vec::new(),
        seen: vec![HashSet::default(); schemas.len()],
        bindings: vec![Vec::new(); schemas.len()],
        binding: vec![UNBOUND; max_variable],
        poll,
    };
    for (index, schema) in schemas.iter().enumerate() {
        let positive: Vec<&LiftedAtom> = schema
            .precondition
            .conjunctive_literals()
            .into_iter()
            .filter_map(|literal| match literal {
                Literal::Atom {
                    atom,
                    positive: true,
                } => Some(atom),
                _ => None,
            })
            .collect();
        for (atom_index, atom) in positive.iter().enumerate() {
            explorer.triggers[atom.predicate as usize].push((index, atom_index));
        }
        explorer.positive.push(positive);
    }
    for element in &problem.init {
        if let InitElement::Atom(atom) = element {
            let Some(&predicate) = predicates.get(atom.predicate.as_str()) else {
                continue;
            };
            let mut ground = vec![predicate];
            for arg in &atom.args {
                match universe.id(arg.as_str()) {
                    Some(id) => ground.push(id),
                    None => return Err(GroundError::Unbound(arg.text.clone())),
                }
            }
            explorer.reach(ground.into_boxed_slice());
        }
    }
    let initial: HashSet<GroundAtom> = explorer.atom_set.clone();
    for index in 0..schemas.len() {
        if explorer.positive[index].is_empty() {
            explorer.complete(index);
        }
    }
    while let Some(atom_index) = explorer.queue.pop_front() {
        if poll.is_expired() {
            return Err(GroundError::OutOfTime(OutOfTime));
        }
        let atom = explorer.atoms[atom_index].clone();
        let triggers = explorer.triggers[atom[0] as usize].clone();
        for (schema, trigger) in triggers {
            let lifted = explorer.positive[schema][trigger];
            let mut newly_bound = Vec::new();
            if explorer.unify(lifted, &atom, &mut newly_bound) {
                let mut remaining: Vec<usize> = (0..explorer.positive[schema].len())
                    .filter(|&i| i != trigger)
                    .collect();
                explorer.join(schema, &mut remaining);
            }
            explorer.unbind(&newly_bound);
        }
    }
    // A join cut short by the limit leaves the fixpoint incomplete: never return it.
    if poll.is_expired() {
        return Err(GroundError::OutOfTime(OutOfTime));
    }
    Ok(Reachable {
        atoms: explorer.atoms,
        initial,
        bindings: explorer.bindings,
        groups: Vec::new(),
    })
}

impl Explorer<'_> {
    fn reach(&mut self, atom: GroundAtom) {
        if self.atom_set.contains(&atom) {
            return;
        }
        let index = self.atoms.len();
        let predicate = atom[0] as usize;
        self.by_predicate[predicate].push(index);
        let per_argument = &mut self.by_argument[predicate];
        if per_argument.len() < atom.len() - 1 {
            per_argument.resize_with(atom.len() - 1, HashMap::default);
        }
        for (position, &object) in atom[1..].iter().enumerate() {
            per_argument[position]
                .entry(object)
                .or_default()
                .push(index);
        }
        self.atom_set.insert(atom.clone());
        self.atoms.push(atom);
        self.queue.push_back(index);
    }

    /// Binds the variables of `lifted` to match `atom`; records those it bound.
    fn unify(&mut self, lifted: &LiftedAtom, atom: &[u32], newly_bound: &mut Vec<u32>) -> bool {
        if lifted.args.len() + 1 != atom.len() {
            return false;
        }
        for (arg, &object) in lifted.args.iter().zip(&atom[1..]) {
            match *arg {
                Arg::Object(expected) if expected != object => return false,
                Arg::Object(_) => {}
                Arg::Var(variable) => {
                    let slot = &mut self.binding[variable as usize];
                    if *slot == UNBOUND {
                        *slot = object;
                        newly_bound.push(variable);
                    } else if *slot != object {
                        return false;
                    }
                }
            }
        }
        true
    }

    fn unbind(&mut self, variables: &[u32]) {
        for &variable in variables {
            self.binding[variable as usize] = UNBOUND;
        }
    }

    /// Joins the remaining positive preconditions of `schema` against the reached atoms.
    fn join(&mut self, schema: usize, remaining: &mut Vec<usize>) {
        if remaining.is_empty() {
            self.complete(schema);
            return;
        }
        // The atom with the most bound arguments next: the most selective join.
        let bound = |explorer: &Self, atom: &LiftedAtom| {
            atom.args
                .iter()
                .filter(|arg| match arg {
                    Arg::Object(_) => true,
                    Arg::Var(v) => explorer.binding[*v as usize] != UNBOUND,
                })
                .count()
        };
        let (slot, _) = remaining
            .iter()
            .enumerate()
            .max_by_key(|(_, &i)| bound(self, self.positive[schema][i]))
            .expect("remaining is not empty");
        let next = remaining.swap_remove(slot);
        let lifted = self.positive[schema][next];
        let candidates: Vec<usize> = {
            let key = lifted.args.iter().enumerate().find_map(|(position, arg)| {
                let object = match *arg {
                    Arg::Object(object) => object,
                    Arg::Var(v) if self.binding[v as usize] != UNBOUND => self.binding[v as usize],
                    Arg::Var(_) => return None,
                };
                Some((position, object))
            });
            match key {
                Some((position, object)) => self.by_argument[lifted.predicate as usize]
                    .get(position)
                    .and_then(|index| index.get(&object))
                    .cloned()
                    .unwrap_or_default(),
                None => self.by_predicate[lifted.predicate as usize].clone(),
            }
        };
        for candidate in candidates {
            if self.poll.tick().is_err() {
                break;
            }
            let atom = self.atoms[candidate].clone();
            let mut newly_bound = Vec::new();
            if self.unify(lifted, &atom, &mut newly_bound) {
                self.join(schema, remaining);
            }
            self.unbind(&newly_bound);
        }
        remaining.push(next);
        let last = remaining.len() - 1;
        remaining.swap(slot, last);
    }

    /// All positive preconditions hold: bind the remaining parameters by type and record.
    fn complete(&mut self, schema: usize) {
        let parameters = &self.schemas[schema].parameters;
        for parameter in parameters {
            let object = self.binding[parameter.index as usize];
            if object != UNBOUND && parameter.domain.binary_search(&object).is_err() {
                return;
            }
        }
        let free: Vec<usize> = parameters
            .iter()
            .enumerate()
            .filter(|(_, p)| self.binding[p.index as usize] == UNBOUND)
            .map(|(position, _)| position)
            .collect();
        self.enumerate_free(schema, &free, 0);
    }

    fn enumerate_free(&mut self, schema: usize, free: &[usize], at: usize) {
        let Some(&position) = free.get(at) else {
            self.record(schema);
            return;
        };
        let parameter = &self.schemas[schema].parameters[position];
        let (variable, domain) = (parameter.index, parameter.domain.clone());
        for object in domain {
            if self.poll.tick().is_err() {
                break;
            }
            self.binding[variable as usize] = object;
            self.enumerate_free(schema, free, at + 1);
        }
        self.binding[variable as usize] = UNBOUND;
    }

    fn record(&mut self, schema: usize) {
        let definition = &self.schemas[schema];
        if !equalities_hold(
            &definition.precondition.conjunctive_literals(),
            &self.binding,
        ) {
            return;
        }
        let binding: Box<[ObjectId]> = definition
            .parameters
            .iter()
            .map(|p| self.binding[p.index as usize])
            .collect();
        if !self.seen[schema].insert(binding.clone()) {
            return;
        }
        self.bindings[schema].push(binding);
        for effect in definition.effects.iter().filter(|effect| effect.add) {
            if !equalities_hold(&effect.condition.conjunctive_literals(), &self.binding) {
                continue;
            }
            let mut reached = Vec::new();
            ground_over(
                &effect.variables,
                &mut self.binding,
                &mut |binding: &[u32]| {
                    let mut atom = vec![effect.atom.predicate];
                    atom.extend(effect.atom.args.iter().map(|arg| arg.resolve(binding)));
                    reached.push(atom.into_boxed_slice());
                },
            );
            for atom in reached {
                self.reach(atom);
            }
        }
    }
}

/// Calls `visit` with `binding` extended by every assignment of `variables` to their domains.
pub(crate) fn ground_over(
    variables: &[super::normalize::BoundVariable],
    binding: &mut [u32],
    visit: &mut dyn FnMut(&[u32]),
) {
    let Some((first, rest)) = variables.split_first() else {
        visit(binding);
        return;
    };
    let saved = binding[first.index as usize];
    for &object in &first.domain {
        binding[first.index as usize] = object;
        ground_over(rest, binding, visit);
    }
    binding[first.index as usize] = saved;
}

/// Whether the (in)equalities among `literals` whose sides are bound hold.
fn equalities_hold(literals: &[&Literal], binding: &[u32]) -> bool {
    literals
        .iter()
        .all(|literal| literal.equality_under(binding).unwrap_or(true))
}
