//! Parsing speed on the largest IPC benchmark files (domain + problem), in bytes per second.
//!
//! `cargo bench -p apf-pddl --bench parse`. Rows: `parse` (fast path, the default), `+grammar-only`
//! (the pest grammar alone, the path every file the fast path declines takes) and `+check`
//! (semantic checks of the parsed pair). The same pairs go through Fast Downward's translator
//! parser and pyperplan's parser in `benches/compare_parsers.py`; the README's table puts the
//! figures side by side.

#[path = "../tests/common/mod.rs"]
mod common;

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use std::hint::black_box;

/// Domain folder and problem file: the largest problem of each of these domains.
pub const PAIRS: &[(&str, &str)] = &[
    ("sokoban-opt08-strips", "p20.pddl"),
    ("miconic", "s30-4.pddl"),
    ("miconic-simpleadl", "s30-4.pddl"),
    ("transport-opt08-strips", "p19.pddl"),
    ("schedule", "probschedule-51-0.pddl"),
    ("assembly", "prob30.pddl"),
];

fn parse_benchmarks(c: &mut Criterion) {
    // The shared helper says loudly when the folder is absent.
    let Some(dir) = common::benchmarks_dir() else {
        return;
    };
    let mut group = c.benchmark_group("parse");
    for (folder, problem_file) in PAIRS {
        let read = |name: &str| {
            std::fs::read_to_string(dir.join(folder).join(name))
                .expect("benchmark file is readable")
        };
        let (domain, problem) = (read("domain.pddl"), read(problem_file));
        group.throughput(Throughput::Bytes((domain.len() + problem.len()) as u64));
        group.bench_function(format!("{folder}/{problem_file}"), |b| {
            b.iter(|| {
                let domain = apf_pddl::parse_domain(black_box(&domain)).expect("parses");
                let problem = apf_pddl::parse_problem(black_box(&problem)).expect("parses");
                (domain, problem)
            })
        });
        group.bench_function(format!("{folder}/{problem_file}+grammar-only"), |b| {
            b.iter(|| {
                let domain =
                    apf_pddl::parse::parse_with_grammar(black_box(&domain)).expect("parses");
                let problem =
                    apf_pddl::parse::parse_with_grammar(black_box(&problem)).expect("parses");
                (domain, problem)
            })
        });
        let (parsed_domain, parsed_problem) = (
            apf_pddl::parse_domain(&domain).expect("parses"),
            apf_pddl::parse_problem(&problem).expect("parses"),
        );
        group.bench_function(format!("{folder}/{problem_file}+check"), |b| {
            b.iter(|| {
                let domain_report = apf_pddl::check_domain(black_box(&parsed_domain));
                let problem_report =
                    apf_pddl::check_problem(&parsed_domain, black_box(&parsed_problem));
                (domain_report, problem_report)
            })
        });
    }
    group.finish();
}

criterion_group!(benches, parse_benchmarks);
criterion_main!(benches);
