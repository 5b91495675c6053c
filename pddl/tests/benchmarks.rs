//! Every IPC benchmark file parses, checks clean, and round-trips through the printer.

mod common;

use apf_pddl::{
    check_domain, check_problem, parse, parse_domain, print_file, PddlFile, SourceFile,
};

#[test]
fn every_benchmark_file_parses_checks_clean_and_round_trips() {
    let Some(dir) = common::benchmarks_dir() else {
        return;
    };
    let files = common::pddl_files(&dir);
    assert!(
        files.len() > 700,
        "expected the ~770 IPC files, found {}",
        files.len()
    );
    let mut failures = Vec::new();
    let (mut domains, mut problems, mut warnings) = (0, 0, 0);
    for path in &files {
        let text = std::fs::read_to_string(path).expect("benchmark file is readable");
        let source = SourceFile::new(path.display().to_string(), text);
        let parsed = match parse(&source.text) {
            Ok(parsed) => parsed,
            Err(error) => {
                failures.push(error.one_line(&source));
                continue;
            }
        };
        let diagnostics = match &parsed {
            PddlFile::Domain(domain) => {
                domains += 1;
                check_domain(domain)
            }
            PddlFile::Problem(problem) => {
                problems += 1;
                let domain_path = common::domain_for(path);
                let domain_text =
                    std::fs::read_to_string(&domain_path).expect("domain is readable");
                let domain = parse_domain(&domain_text).expect("domain parses");
                check_problem(&domain, problem)
            }
        };
        warnings += diagnostics.iter().filter(|d| !d.is_error()).count();
        failures.extend(
            diagnostics
                .iter()
                .filter(|d| d.is_error())
                .map(|d| d.one_line(&source)),
        );
        let printed = print_file(&parsed);
        match parse(&printed) {
            Ok(reparsed) if reparsed == parsed => {}
            Ok(_) => failures.push(format!(
                "{}: printed text parses to a different AST",
                source.name
            )),
            Err(error) => failures.push(format!(
                "{}: printed text does not parse: {}",
                source.name,
                error.one_line(&SourceFile::new("printed", printed.clone()))
            )),
        }
    }
    println!(
        "checked {} benchmark files ({domains} domains, {problems} problems): {} failures, {warnings} warnings",
        files.len(),
        failures.len()
    );
    assert!(failures.is_empty(), "failures:\n{}", failures.join("\n"));
}
