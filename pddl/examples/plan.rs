//! Planning from Rust in a few lines:
//! `cargo run --release -p apf-pddl --example plan -- DOMAIN PROBLEM`.

use apf_pddl::plan::write_plan;
use apf_pddl::planner::{solve, Options};
use apf_pddl::search::Outcome;
use apf_pddl::{parse_domain, parse_problem};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [domain, problem] = args.as_slice() else {
        return Err("usage: plan DOMAIN PROBLEM".into());
    };
    let domain = parse_domain(&std::fs::read_to_string(domain)?)?;
    let problem = parse_problem(&std::fs::read_to_string(problem)?)?;
    // A* with LM-cut (h_max where the task has conditional effects): optimal plans.
    let solution = solve(&domain, &problem, &Options::default())?;
    match solution.outcome {
        Outcome::Solved => print!("{}", write_plan(&solution.plan, solution.cost)),
        other => eprintln!("no plan: {other:?}"),
    }
    eprintln!("{} states expanded", solution.statistics.expanded);
    Ok(())
}
