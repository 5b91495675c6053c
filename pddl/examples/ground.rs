//! Grounds a task and prints its sizes: `cargo run -p apf-pddl --example ground -- DOMAIN PROBLEM`.

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [domain, problem] = args.as_slice() else {
        eprintln!("usage: ground DOMAIN PROBLEM");
        std::process::exit(2);
    };
    let read = |path: &str| {
        std::fs::read_to_string(path).unwrap_or_else(|e| {
            eprintln!("{path}: {e}");
            std::process::exit(31)
        })
    };
    let domain = apf_pddl::parse_domain(&read(domain)).unwrap_or_else(|e| {
        eprintln!("{e}");
        std::process::exit(31)
    });
    let problem = apf_pddl::parse_problem(&read(problem)).unwrap_or_else(|e| {
        eprintln!("{e}");
        std::process::exit(31)
    });
    let start = std::time::Instant::now();
    match apf_pddl::ground::ground(&domain, &problem) {
        Ok(grounded) => println!(
            "{} facts, {} operators, {} reachable atoms, {} schemas in {:?}",
            grounded.stats.facts,
            grounded.stats.operators,
            grounded.stats.reachable_atoms,
            grounded.stats.schemas,
            start.elapsed()
        ),
        Err(error) => {
            eprintln!("{error}");
            std::process::exit(31)
        }
    }
}
