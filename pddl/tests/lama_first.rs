//! `lama-first` (lazy greedy search on h_FF and landmark count) plans on every benchmark domain,
//! and every plan passes the lifted validator.

mod common;

use apf_pddl::planner::{solve, Alias, Options};
use apf_pddl::search::Outcome;
use apf_pddl::validate::{validate, Verdict};
use apf_pddl::{parse_domain, parse_problem};
use std::collections::BTreeMap;
use std::time::Duration;

/// Problems per domain, the first by name.
const PER_DOMAIN: usize = 2;

#[test]
fn lama_first_plans_validate_on_every_benchmark_domain() {
    let Some(dir) = common::benchmarks_dir() else {
        return;
    };
    let options = Options {
        alias: Some(Alias::LamaFirst),
        time_limit: Some(Duration::from_secs(10)),
        ..Options::default()
    };
    let mut solved_per_domain: BTreeMap<String, usize> = BTreeMap::new();
    for (domain_path, problem_path) in common::first_problems(&dir, PER_DOMAIN) {
        let read = |path: &std::path::Path| std::fs::read_to_string(path).expect("readable");
        let domain = parse_domain(&read(&domain_path)).expect("parses");
        let problem = parse_problem(&read(&problem_path)).expect("parses");
        let name = problem_path.display().to_string();
        let folder = problem_path
            .parent()
            .expect("in a folder")
            .display()
            .to_string();
        let solution = solve(&domain, &problem, &options).expect("plans");
        let solved = solved_per_domain.entry(folder).or_default();
        if solution.outcome != Outcome::Solved {
            eprintln!("{name}: {:?}", solution.outcome);
            continue;
        }
        *solved += 1;
        let verdict = validate(&domain, &problem, &solution.plan);
        assert!(
            matches!(verdict, Verdict::Valid { .. }),
            "{name}: the plan does not validate: {verdict}"
        );
    }
    let unsolved: Vec<_> = solved_per_domain
        .iter()
        .filter(|(_, &solved)| solved == 0)
        .map(|(folder, _)| folder.as_str())
        .collect();
    assert!(solved_per_domain.len() >= 16, "{solved_per_domain:?}");
    assert!(unsolved.is_empty(), "no plan in {unsolved:?}");
}
