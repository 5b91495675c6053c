//! `apf validate DOMAIN PROBLEM PLAN`: VAL-style verdict, the first failing step and why.

use super::exit;
use super::input::{load_task, print_diagnostics, read_source};
use apf_pddl::plan::parse_plan;
use apf_pddl::validate::{validate_with_trace, Verdict};
use std::path::Path;

/// Runs the subcommand; returns the exit code: 0 valid, 1 invalid, 31 bad input (including a
/// plan that does not fit the task: an unknown action or object, a wrong number of arguments).
pub fn run(domain: &Path, problem: &Path, plan: &Path, verbose: bool) -> u8 {
    let (domain, problem) = match load_task(domain, problem) {
        Ok(task) => task,
        Err(code) => return code,
    };
    let source = match read_source(plan) {
        Ok(Ok(source)) => source,
        Ok(Err((source, diagnostic))) => {
            print_diagnostics(&source, &[diagnostic]);
            return exit::INPUT_ERROR;
        }
        Err(message) => {
            eprintln!("error: {message}");
            return exit::INPUT_ERROR;
        }
    };
    let plan = match parse_plan(&source.text) {
        Ok(plan) => plan,
        Err(diagnostic) => {
            print_diagnostics(&source, &[diagnostic]);
            return exit::INPUT_ERROR;
        }
    };
    let (verdict, trace) = validate_with_trace(&domain, &problem, &plan);
    if verbose {
        for (index, step) in trace.iter().enumerate() {
            println!("step {} {} (cost {})", index + 1, step.text, step.cost);
            for fact in &step.added {
                println!("  + {fact}");
            }
            for fact in &step.deleted {
                println!("  - {fact}");
            }
        }
    }
    match verdict {
        Verdict::Valid { cost, steps } => {
            println!("Plan valid: {steps} steps, cost {cost}");
            exit::SUCCESS
        }
        Verdict::Invalid(fault) => {
            println!("Plan invalid: {fault}");
            if fault.is_foreign() {
                eprintln!(
                    "error: the plan does not fit this domain and problem (is it a plan for another task?)"
                );
                exit::INPUT_ERROR
            } else {
                exit::INVALID
            }
        }
    }
}
