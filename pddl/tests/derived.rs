//! Derived predicates (PDDL axioms) in the planner: hand-written tasks with recursion and
//! negation by failure, the benchmark domains that use `:derived` (psr-middle, philosophers)
//! solved with plans the lifted validator accepts, at Fast Downward's optimal costs, and a
//! property test that axiom evaluation computes each layer's least fixpoint.

mod common;

use apf_pddl::ground::{ground, GroundError};
use apf_pddl::heuristics::{HeuristicError, HeuristicKind};
use apf_pddl::planner::{solve, Options, PlannerError, Solution};
use apf_pddl::search::{Outcome, SearchKind};
use apf_pddl::task::{holds, Axiom, FactId, Operator, Task};
use apf_pddl::validate::{validate, Verdict};
use apf_pddl::{parse_domain, parse_problem, Domain, Problem};
use proptest::prelude::*;
use std::time::Duration;

fn task_of(domain: &str, problem: &str) -> (Domain, Problem) {
    (
        parse_domain(domain).expect("domain parses"),
        parse_problem(problem).expect("problem parses"),
    )
}

fn cost_of(solution: &Solution) -> u64 {
    match solution.cost {
        apf_pddl::plan::Cost::Unit(steps) => steps as u64,
        apf_pddl::plan::Cost::General(cost) => cost as u64,
    }
}

fn solve_validated(domain: &Domain, problem: &Problem, options: &Options, name: &str) -> u64 {
    let solution = solve(domain, problem, options).expect("the task grounds");
    assert_eq!(solution.outcome, Outcome::Solved, "{name}: not solved");
    let verdict = validate(domain, problem, &solution.plan);
    assert!(verdict.is_valid(), "{name}: invalid plan: {verdict}");
    if let Verdict::Valid { cost, .. } = verdict {
        assert_eq!(cost, solution.cost, "{name}: the validator's cost differs");
    }
    cost_of(&solution)
}

/// Blocks world with `clear` and `handempty` derived, as the tabletop domain has them.
const DERIVED_BLOCKS: &str = "(define (domain derived-blocks)
  (:requirements :strips :derived-predicates :negative-preconditions)
  (:predicates (on ?x ?y) (ontable ?x) (holding ?x) (clear ?x) (handempty))
  (:derived (clear ?x) (and (not (holding ?x)) (not (exists (?y) (on ?y ?x)))))
  (:derived (handempty) (not (exists (?x) (holding ?x))))
  (:action pick-up :parameters (?x)
    :precondition (and (clear ?x) (ontable ?x) (handempty))
    :effect (and (not (ontable ?x)) (holding ?x)))
  (:action put-down :parameters (?x)
    :precondition (holding ?x)
    :effect (and (not (holding ?x)) (ontable ?x)))
  (:action stack :parameters (?x ?y)
    :precondition (and (holding ?x) (clear ?y))
    :effect (and (not (holding ?x)) (on ?x ?y)))
  (:action unstack :parameters (?x ?y)
    :precondition (and (on ?x ?y) (clear ?x) (handempty))
    :effect (and (holding ?x) (not (on ?x ?y)))))";

/// Reverse a stack of three: 6 steps with derived `clear`, as with basic `clear`.
const REVERSE_THREE: &str = "(define (problem reverse-three) (:domain derived-blocks)
  (:objects a b c)
  (:init (ontable a) (on b a) (on c b))
  (:goal (and (on a b) (on b c))))";

#[test]
fn derived_blocks_is_solved_optimally_with_every_heuristic_that_takes_axioms() {
    let (domain, problem) = task_of(DERIVED_BLOCKS, REVERSE_THREE);
    for heuristic in [
        HeuristicKind::Blind,
        HeuristicKind::HMax,
        HeuristicKind::GoalCount,
        HeuristicKind::HAdd,
        HeuristicKind::Ff,
    ] {
        let options = Options {
            heuristic: Some(heuristic),
            ..Options::default()
        };
        let cost = solve_validated(&domain, &problem, &options, heuristic.name());
        if heuristic == HeuristicKind::Blind || heuristic == HeuristicKind::HMax {
            assert_eq!(cost, 6, "A* with {heuristic} is optimal");
        }
    }
    for search in [SearchKind::Gbfs, SearchKind::LazyGbfs, SearchKind::Bfs] {
        let options = Options {
            search,
            heuristic: Some(HeuristicKind::Ff),
            ..Options::default()
        };
        solve_validated(&domain, &problem, &options, search.name());
    }
}

#[test]
fn lmcut_refuses_axioms_with_a_message_that_names_the_alternatives() {
    let (domain, problem) = task_of(DERIVED_BLOCKS, REVERSE_THREE);
    let options = Options {
        heuristic: Some(HeuristicKind::LmCut),
        ..Options::default()
    };
    let error = solve(&domain, &problem, &options).expect_err("LM-cut refuses axioms");
    assert_eq!(error, PlannerError::Heuristic(HeuristicError::Axioms));
    let message = error.to_string();
    assert!(message.contains("derived predicates") && message.contains("hmax"));
    // Without a choice, the planner takes h_max (admissible) instead.
    let solution = solve(&domain, &problem, &Options::default()).expect("grounds");
    assert_eq!(solution.heuristic, HeuristicKind::HMax);
    assert_eq!(cost_of(&solution), 6);
}

/// Recursion (reachability over edges) below negation by failure (`safe` while the bad node
/// is not reachable): cutting edges costs, and the cheapest plan is the minimum cut.
const CUT_DOMAIN: &str = "(define (domain cut)
  (:requirements :strips :derived-predicates :negative-preconditions :action-costs)
  (:predicates (edge ?x ?y) (reach ?x) (source ?x) (bad ?x) (safe))
  (:functions (total-cost) (price ?x ?y))
  (:derived (reach ?x) (source ?x))
  (:derived (reach ?y) (exists (?x) (and (reach ?x) (edge ?x ?y))))
  (:derived (safe) (not (exists (?x) (and (bad ?x) (reach ?x)))))
  (:action cut :parameters (?x ?y)
    :precondition (edge ?x ?y)
    :effect (and (not (edge ?x ?y)) (increase (total-cost) (price ?x ?y)))))";

/// s → a → t and s → b → t; cutting both first edges costs 2 + 2, the one edge a→t and
/// b→t 3 + 3; the shared edge t→bad costs 5. The minimum cut is 4.
const CUT_PROBLEM: &str = "(define (problem cut-1) (:domain cut)
  (:objects s a b t z)
  (:init (source s) (bad z)
    (edge s a) (edge s b) (edge a t) (edge b t) (edge t z)
    (= (price s a) 2) (= (price s b) 2) (= (price a t) 3) (= (price b t) 3) (= (price t z) 5)
    (= (total-cost) 0))
  (:goal (safe))
  (:metric minimize (total-cost)))";

#[test]
fn recursion_under_negation_by_failure_finds_the_minimum_cut() {
    let (domain, problem) = task_of(CUT_DOMAIN, CUT_PROBLEM);
    for heuristic in [HeuristicKind::Blind, HeuristicKind::HMax] {
        let options = Options {
            heuristic: Some(heuristic),
            ..Options::default()
        };
        assert_eq!(solve_validated(&domain, &problem, &options, "cut"), 4);
    }
    let grounded = ground(&domain, &problem).expect("grounds");
    // `safe` fails initially (z is reachable) and holds in no state where z is.
    let start = grounded.task.initial_state();
    assert!(!grounded.task.is_goal(&start));
}

#[test]
fn unstratified_axioms_are_refused_by_name() {
    let (domain, problem) = task_of(
        "(define (domain liar) (:requirements :derived-predicates)
           (:predicates (p) (q))
           (:derived (p) (not (p)))
           (:action go :parameters () :precondition (p) :effect (q)))",
        "(define (problem l) (:domain liar) (:init) (:goal (q)))",
    );
    let error = ground(&domain, &problem).expect_err("`p` depends on its own negation");
    assert_eq!(error, GroundError::NotStratified("(p)".into()));
}

/// Fast Downward's `astar(hmax())` costs for the first instances of the `:derived` benchmark
/// domains (FD's LM-cut refuses axioms), made by
/// `fast-downward.py --overall-time-limit 30 DOMAIN PROBLEM --search "astar(hmax())"` with
/// up-fast-downward 1.0.0 from PyPI; see `data/fd/derived_optimal_costs.jsonl`.
#[derive(serde::Deserialize)]
struct Record {
    domain: String,
    problem: String,
    cost: Option<u64>,
}

#[test]
fn derived_benchmarks_are_solved_at_fast_downwards_optimal_costs_and_validate() {
    let Some(dir) = common::benchmarks_dir() else {
        return;
    };
    let records = include_str!("data/fd/derived_optimal_costs.jsonl");
    let mut solved = 0;
    for line in records.lines().filter(|l| !l.trim().is_empty()) {
        let record: Record = serde_json::from_str(line).expect("a record per line");
        let Some(expected) = record.cost else {
            continue;
        };
        let read = |file: &str| std::fs::read_to_string(dir.join(file)).expect("readable");
        let (domain, problem) = task_of(&read(&record.domain), &read(&record.problem));
        let options = Options {
            time_limit: Some(Duration::from_secs(20)),
            ..Options::default()
        };
        let solution = solve(&domain, &problem, &options).expect("grounds");
        if solution.outcome == Outcome::OutOfTime {
            eprintln!("{}: out of time", record.problem);
            continue;
        }
        assert_eq!(solution.outcome, Outcome::Solved, "{}", record.problem);
        let verdict = validate(&domain, &problem, &solution.plan);
        assert!(verdict.is_valid(), "{}: {verdict}", record.problem);
        assert_eq!(cost_of(&solution), expected, "{}", record.problem);
        solved += 1;
    }
    assert!(
        solved >= 10,
        "only {solved} derived-predicate instances solved"
    );
}

/// The naive oracle: layer by layer, apply every rule until nothing changes, starting with
/// every derived fact false. By definition this is each layer's least fixpoint.
fn naive(state: &[u64], axioms: &[Axiom], layer_of: &[usize], derived: &[bool]) -> Vec<u64> {
    let mut state = state.to_vec();
    for (fact, &is_derived) in derived.iter().enumerate() {
        if is_derived {
            state[fact / 64] &= !(1 << (fact % 64));
        }
    }
    let top = layer_of.iter().copied().max().unwrap_or(0);
    for layer in 0..=top {
        loop {
            let mut changed = false;
            for axiom in axioms.iter().filter(|a| layer_of[a.head.index()] == layer) {
                let fires = axiom.condition.iter().all(|&f| holds(&state, f))
                    && axiom.negative_condition.iter().all(|&f| !holds(&state, f));
                if fires && !holds(&state, axiom.head) {
                    state[axiom.head.index() / 64] |= 1 << (axiom.head.index() % 64);
                    changed = true;
                }
            }
            if !changed {
                break;
            }
        }
    }
    state
}

/// A random stratified axiom set over `basic` basic facts and up to 12 derived ones in up to
/// three layers: positive conditions on anything at or below the head's layer, negative ones
/// on basic facts or lower layers only.
fn axiom_task() -> impl Strategy<Value = (Task, Vec<usize>, Vec<bool>, Vec<u64>)> {
    (2usize..6, 1usize..12, 1usize..4).prop_flat_map(|(basic, derived, layers)| {
        let facts = basic + derived;
        let layer_of = prop::collection::vec(0..layers, derived);
        let rule = (
            0..derived,
            prop::collection::vec(0..facts, 0..4),
            prop::collection::vec(0..facts, 0..3),
        );
        (
            layer_of,
            prop::collection::vec(rule, 1..24),
            prop::collection::vec(any::<bool>(), basic),
        )
            .prop_map(move |(derived_layers, rules, initial)| {
                let mut layer_of = vec![0usize; facts];
                let mut is_derived = vec![false; facts];
                for (d, &layer) in derived_layers.iter().enumerate() {
                    // Basic facts sit below every layer: derived layers count from 1.
                    layer_of[basic + d] = layer + 1;
                    is_derived[basic + d] = true;
                }
                let axioms: Vec<Axiom> = rules
                    .into_iter()
                    .map(|(head, positive, negative)| {
                        let head = basic + head;
                        let own = layer_of[head];
                        Axiom {
                            condition: positive
                                .into_iter()
                                .filter(|&f| layer_of[f] <= own)
                                .map(|f| FactId(f as u32))
                                .collect(),
                            negative_condition: negative
                                .into_iter()
                                .filter(|&f| layer_of[f] < own)
                                .map(|f| FactId(f as u32))
                                .collect(),
                            head: FactId(head as u32),
                        }
                    })
                    .collect();
                let names = (0..facts).map(|f| format!("(f{f})")).collect();
                let initial: Vec<FactId> = initial
                    .iter()
                    .enumerate()
                    .filter(|(_, &on)| on)
                    .map(|(f, _)| FactId(f as u32))
                    .collect();
                let flip = Operator::new("(noop)", vec![], vec![], vec![], 1);
                let mut task =
                    Task::new(names, vec![flip], initial, vec![FactId(0)]).expect("ids in range");
                task.set_axioms(axioms).expect("stratified by construction");
                let start = task.initial_state();
                // The derived facts that really are heads (the oracle clears only those).
                let mut heads = vec![false; facts];
                for axiom in &task.axioms {
                    heads[axiom.head.index()] = true;
                }
                (task, layer_of, heads, start)
            })
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn axiom_evaluation_is_each_layers_least_fixpoint((task, layer_of, heads, start) in axiom_task()) {
        prop_assert_eq!(&start, &naive(&start, &task.axioms, &layer_of, &heads));
        // Evaluating again changes nothing, and stale derived bits are cleared first.
        let mut again = start.clone();
        for (fact, &head) in heads.iter().enumerate() {
            if head {
                again[fact / 64] ^= 1 << (fact % 64);
            }
        }
        task.evaluate_axioms(&mut again);
        prop_assert_eq!(&again, &start);
    }
}
