//! Validating 1,000-step plans: `cargo bench -p apf-pddl --bench validate`.
//!
//! Each plan is a Fast Downward plan from `pddl/tests/data/val/verdicts.jsonl`, prefixed with moves
//! that undo each other so the whole runs to 1,000 steps and stays valid: pick-up/put-down of a
//! free block in blocks world (STRIPS), up/down of the lift in miconic-simpleadl (ADL: every
//! `stop` of the suffix runs its `forall`/`when` effects over all passengers).

use apf_pddl::plan::parse_plan;
use apf_pddl::validate::validate;
use apf_pddl::{parse_domain, parse_problem};
#[path = "../tests/common/mod.rs"]
mod common;

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use std::hint::black_box;
use std::path::Path;

const STEPS: usize = 1000;

/// Fast Downward's plan for `problem`, from the VAL verdicts file.
fn fast_downward_plan(problem: &str) -> String {
    let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/val/verdicts.jsonl");
    let text = std::fs::read_to_string(data).expect("the verdicts file is readable");
    text.lines()
        .map(|line| {
            serde_json::from_str::<serde_json::Value>(line).expect("a verdict line is JSON")
        })
        .find(|case| case["problem"] == problem && case["case"] == "original")
        .and_then(|case| case["plan"].as_str().map(str::to_string))
        .expect("the verdicts file has this plan")
}

fn padded(problem: &str, undo_pair: [&str; 2]) -> String {
    let suffix = fast_downward_plan(problem);
    let pairs = (STEPS - suffix.lines().count()) / 2;
    let mut plan = format!("{}\n{}\n", undo_pair[0], undo_pair[1]).repeat(pairs);
    plan.push_str(&suffix);
    plan
}

fn validate_benchmarks(c: &mut Criterion) {
    // The shared helper says loudly when the folder is absent.
    let Some(dir) = common::benchmarks_dir() else {
        return;
    };
    let mut group = c.benchmark_group("validate");
    for (problem, undo_pair) in [
        (
            "blocks/probBLOCKS-8-0.pddl",
            ["(pick-up b)", "(put-down b)"],
        ),
        (
            "miconic-simpleadl/s5-0.pddl",
            ["(up f0 f1)", "(down f1 f0)"],
        ),
    ] {
        let folder = problem
            .split('/')
            .next()
            .expect("problem paths have a folder");
        let read =
            |file: &str| std::fs::read_to_string(dir.join(file)).expect("benchmark is readable");
        let domain = parse_domain(&read(&format!("{folder}/domain.pddl"))).expect("domain parses");
        let task = parse_problem(&read(problem)).expect("problem parses");
        let plan = parse_plan(&padded(problem, undo_pair)).expect("plan parses");
        assert!(
            validate(&domain, &task, &plan).is_valid(),
            "the padded plan for {problem} is valid"
        );
        group.throughput(Throughput::Elements(plan.steps.len() as u64));
        group.bench_function(format!("{}-steps/{problem}", plan.steps.len()), |b| {
            b.iter(|| validate(black_box(&domain), black_box(&task), black_box(&plan)))
        });
    }
    group.finish();
}

criterion_group!(benches, validate_benchmarks);
criterion_main!(benches);
