//! Incremental LM-cut equals LM-cut recomputed from scratch after every cut on real tasks: the
//! first 1,000 states (breadth-first) of each benchmark domain's first problem, and (ignored by
//! default, `cargo test -p apf-pddl --test lmcut -- --ignored`) of every benchmark instance.

mod common;

use apf_pddl::heuristics::lmcut::LmCut;
use apf_pddl::heuristics::Heuristic;
use apf_pddl::search::packing::Packer;
use apf_pddl::search::registry::StateRegistry;
use apf_pddl::search::successors::{Expansion, Successors};
use apf_pddl::translate::FiniteDomain;

const STATES: usize = 1000;

#[test]
fn incremental_lmcut_equals_the_recomputation_on_every_domains_first_problem() {
    let Some(dir) = common::benchmarks_dir() else {
        return;
    };
    let domains = check_first_states(&common::first_problems(&dir, 1));
    assert!(domains >= 10, "only {domains} STRIPS domains checked");
}

#[test]
#[ignore = "every benchmark instance: minutes"]
fn incremental_lmcut_equals_the_recomputation_on_every_instance() {
    let Some(dir) = common::benchmarks_dir() else {
        return;
    };
    let checked = check_first_states(&common::first_problems(&dir, usize::MAX));
    assert!(checked >= 300, "only {checked} STRIPS instances checked");
}

/// Compares the two on the first [`STATES`] states of each problem LM-cut takes; returns how
/// many it took.
fn check_first_states(problems: &[(std::path::PathBuf, std::path::PathBuf)]) -> usize {
    let mut checked = 0;
    for (domain_path, problem_path) in problems {
        let task = common::ground_files(domain_path, problem_path);
        let Ok(mut lmcut) = LmCut::new(&task) else {
            continue; // conditional effects or axioms
        };
        checked += 1;
        let domain = FiniteDomain::new(&task);
        let mut registry = StateRegistry::new(Packer::new(&task, &domain));
        registry.insert(&task.initial_state());
        let successors = Successors::new(&task, &domain);
        let mut buffers = Expansion::default();
        let mut next = 0;
        while next < registry.len().min(STATES) {
            let state = registry.state(apf_pddl::search::registry::StateId(next as u32));
            next += 1;
            assert_eq!(
                lmcut.evaluate(&state),
                lmcut.evaluate_recomputing(&state),
                "{}: state {next}: {:?}",
                problem_path.display(),
                task.describe(&state)
            );
            for op in successors.applicable(&task, &state, &mut buffers) {
                registry.insert(&task.successor(&task.operators[op.index()], &state));
            }
        }
    }
    checked
}
