//! The search's state machinery against naive oracles: the decision-tree successor generator
//! yields exactly the operators a test of every operator finds, in id order, and the state
//! registry's packing gives back every state it stored under the id it first gave it. On random
//! tasks (with negative preconditions, complements and mutex groups that may be wrong, and
//! arbitrary states) and on the first states of every benchmark domain's first problems,
//! derived predicates included.

mod common;

use apf_pddl::search::packing::Packer;
use apf_pddl::search::registry::{StateId, StateRegistry};
use apf_pddl::search::successors::{Expansion, Successors};
use apf_pddl::task::{FactId, Operator, OperatorId, Task};
use apf_pddl::translate::FiniteDomain;
use proptest::prelude::*;
use std::collections::HashMap;

fn facts(count: u32, max: usize) -> impl Strategy<Value = Vec<FactId>> {
    prop::collection::vec((0..count).prop_map(FactId), 0..=max)
}

/// A random task of up to 70 facts (so states span two words), its last facts complements of
/// the first ones (kept by the operators or not), with random mutex groups.
fn task() -> impl Strategy<Value = Task> {
    (3u32..70).prop_flat_map(|count| {
        let operator = (
            facts(count, 3),
            facts(count, 2),
            facts(count, 2),
            facts(count, 2),
        );
        (
            prop::collection::vec(operator, 1..30),
            facts(count, 8),
            prop::collection::vec(facts(count, 5), 0..6),
            0..=count / 3,
            any::<bool>(),
        )
            .prop_map(move |(operators, initial, groups, complements, kept)| {
                let operators = operators
                    .into_iter()
                    .enumerate()
                    .map(|(i, (pre, negative, add, delete))| {
                        let mut op = Operator::new(format!("(op{i})"), pre, add, delete, 1);
                        op.negative_precondition = negative;
                        op
                    })
                    .collect();
                let names = (0..count).map(|f| format!("(f{f})")).collect();
                let mut task =
                    Task::new(names, operators, initial, vec![FactId(0)]).expect("ids in range");
                let complements = complements as usize;
                if complements > 0 {
                    add_complements(&mut task, complements, kept);
                }
                task.mutex_groups = groups;
                task.normalize().expect("ids in range");
                task
            })
    })
}

/// Makes facts `count - n .. count` complements of facts `0 .. n`; when `kept`, every operator
/// and the initial state keep each pair exact, as grounding does.
fn add_complements(task: &mut Task, n: usize, kept: bool) {
    let base = task.facts.len() - n;
    task.negations = (0..n)
        .map(|i| (FactId(i as u32), FactId((base + i) as u32)))
        .collect();
    if !kept {
        return;
    }
    let pairs = task.negations.clone();
    let in_list = |list: &Vec<FactId>, f: FactId| list.contains(&f);
    for op in &mut task.operators {
        op.add.retain(|f| f.index() < base);
        op.delete.retain(|f| f.index() < base);
        for &(fact, not_fact) in &pairs {
            if in_list(&op.add, fact) {
                op.delete.push(not_fact);
                op.delete.retain(|&f| f != fact);
            } else if in_list(&op.delete, fact) {
                op.add.push(not_fact);
            }
        }
    }
    task.initial.retain(|f| f.index() < base);
    for &(fact, not_fact) in &pairs {
        if !task.initial.contains(&fact) {
            task.initial.push(not_fact);
        }
    }
}

/// Every operator applicable in `state`, tested one by one.
fn naive(task: &Task, state: &[u64]) -> Vec<OperatorId> {
    (0..task.operators.len() as u32)
        .map(OperatorId)
        .filter(|op| task.is_applicable(&task.operators[op.index()], state))
        .collect()
}

/// A state of `task`'s size from the bits of `seed`.
fn arbitrary_state(task: &Task, seed: &[u64]) -> Vec<u64> {
    let mut state: Vec<u64> = (0..task.state_words())
        .map(|w| seed.get(w).copied().unwrap_or(0))
        .collect();
    let extra = task.state_words() * 64 - task.facts.len();
    if let Some(last) = state.last_mut() {
        *last &= u64::MAX >> extra;
    }
    state
}

/// Up to `limit` states reachable from the initial one, breadth-first, each once.
fn reachable(task: &Task, limit: usize) -> Vec<Vec<u64>> {
    let mut seen = vec![task.initial_state()];
    let mut index: HashMap<Vec<u64>, usize> = HashMap::from([(seen[0].clone(), 0)]);
    let mut next = 0;
    while next < seen.len() && seen.len() < limit {
        let state = seen[next].clone();
        next += 1;
        for op in naive(task, &state) {
            let child = task.successor(&task.operators[op.index()], &state);
            if !index.contains_key(&child) {
                index.insert(child.clone(), seen.len());
                seen.push(child);
            }
        }
    }
    seen
}

/// The tree equals the naive test on each of `states`, and the registry gives back each state
/// under the id it gave first; returns the bytes a stored state took at the end.
fn check(task: &Task, states: &[Vec<u64>]) -> Result<usize, TestCaseError> {
    let domain = FiniteDomain::new(task);
    let successors = Successors::new(task, &domain);
    let mut buffers = Expansion::default();
    let mut registry = StateRegistry::new(Packer::by_variables(task, &domain));
    let mut ids: HashMap<&[u64], StateId> = HashMap::new();
    for state in states {
        let tree = successors.applicable(task, state, &mut buffers).to_vec();
        prop_assert_eq!(&tree, &naive(task, state), "in {:?}", task.describe(state));
        let (id, new) = registry.insert(state);
        match ids.get(state.as_slice()) {
            Some(&first) => prop_assert_eq!((id, new), (first, false)),
            None => {
                prop_assert_eq!((id.index(), new), (ids.len(), true));
                ids.insert(state, id);
            }
        }
    }
    for (state, &id) in &ids {
        let stored = registry.state(id);
        prop_assert_eq!(stored.as_slice(), *state);
    }
    Ok(registry.bytes_per_state())
}

/// The shortcuts from packed states equal the naive oracle on each packable state of `states`:
/// a successor built from its parent's bins (`PackedEffects`) equals the successor's facts
/// packed, and the values read off the bins give the tree the same operators as testing each.
/// Returns how many successors were built from their parents' bins.
fn check_packed_shortcuts(task: &Task, states: &[Vec<u64>]) -> Result<usize, TestCaseError> {
    let domain = FiniteDomain::new(task);
    let successors = Successors::new(task, &domain);
    let packer = Packer::by_variables(task, &domain);
    let effects = packer.effects(task);
    let mut buffers = Expansion::default();
    let (mut written, mut unpacked, mut values) = (Vec::new(), Vec::new(), Vec::new());
    let mut parent = vec![0; packer.bins()];
    let mut built = 0;
    for state in states {
        if packer.pack(state, &mut parent, &mut written).is_err() {
            continue;
        }
        packer.unpack_values(&parent, &mut unpacked, &mut values);
        prop_assert_eq!(&unpacked, state);
        let applicable = naive(task, state);
        let tree = successors.applicable_with(task, state, &values, &mut buffers);
        prop_assert_eq!(tree, applicable.as_slice(), "in {:?}", task.describe(state));
        for op in applicable {
            let mut child = vec![0; packer.bins()];
            if !effects.apply(op, &parent, &mut child) {
                continue;
            }
            built += 1;
            let facts = task.successor(&task.operators[op.index()], state);
            let mut oracle = vec![0; packer.bins()];
            let packed = packer.pack(&facts, &mut oracle, &mut written);
            prop_assert!(packed.is_ok(), "{} from {:?}", op.0, task.describe(state));
            prop_assert_eq!(&child, &oracle, "{} from {:?}", op.0, task.describe(state));
        }
    }
    Ok(built)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(500))]

    #[test]
    fn tree_and_registry_on_reachable_states(task in task()) {
        let states = reachable(&task, 300);
        let bytes = check(&task, &states)?;
        check_packed_shortcuts(&task, &states)?;
        // Reachable states of a task whose complements are kept never need the fallback.
        if task.mutex_groups.is_empty() {
            let packer = Packer::by_variables(&task, &FiniteDomain::new(&task));
            prop_assert!(bytes <= packer.bins() * 4);
        }
    }

    #[test]
    fn tree_and_registry_on_arbitrary_states(
        task in task(),
        seeds in prop::collection::vec(prop::collection::vec(any::<u64>(), 2), 1..20),
    ) {
        let mut states: Vec<Vec<u64>> = seeds.iter().map(|s| arbitrary_state(&task, s)).collect();
        // Repeats, and a state packed after the registry fell back to one bit per fact.
        states.extend(reachable(&task, 20));
        states.extend(states.clone());
        check(&task, &states)?;
        check_packed_shortcuts(&task, &states)?;
    }
}

#[test]
fn tree_and_registry_on_every_domains_first_problems() {
    let Some(dir) = common::benchmarks_dir() else {
        return;
    };
    let problems = common::first_problems(&dir, 3);
    let mut domains = std::collections::BTreeSet::new();
    let mut incremental = Vec::new();
    for (domain_path, problem_path) in &problems {
        let task = common::ground_files(domain_path, problem_path);
        let states = reachable(&task, 3000);
        let bytes = check(&task, &states)
            .unwrap_or_else(|error| panic!("{}: {error}", problem_path.display()));
        let built = check_packed_shortcuts(&task, &states)
            .unwrap_or_else(|error| panic!("{}: {error}", problem_path.display()));
        if task.axioms.is_empty() && !task.has_conditional_effects() {
            incremental.push((problem_path.clone(), built));
        }
        // The registry kept the packed layout (no state broke a mutex group), and packing
        // never takes more room than one bit per fact.
        let bins = Packer::by_variables(&task, &FiniteDomain::new(&task)).bins();
        assert_eq!(bytes, bins * 4, "{}", problem_path.display());
        assert!(bins <= 2 * task.state_words(), "{}", problem_path.display());
        domains.insert(domain_path.parent().map(|p| p.to_path_buf()));
    }
    assert!(domains.len() >= 16, "only {} domains", domains.len());
    // Most STRIPS successors are built from their parents' bins (no test above is vacuous).
    let with_shortcut = incremental.iter().filter(|(_, built)| *built > 0).count();
    assert!(
        2 * with_shortcut > incremental.len(),
        "successors built from bins: {incremental:?}"
    );
}
