//! `apf validate DOMAIN PROBLEM PLAN`: VAL-style verdict, the first failing step and why.

use super::error::{code, CliResult};
use super::exit;
use super::input::{drawn, load_task, read_text};
use super::output::outln;
use apf_pddl::plan::parse_plan;
use apf_pddl::validate::{validate_with_trace, Verdict};
use std::path::Path;

/// Runs the subcommand; returns the exit code: 0 valid, 1 invalid (including a step with an
/// unknown action or object, or the wrong number of arguments, as VAL judges it), 31 bad input
/// (an unreadable file, a syntax or semantic error in domain, problem or plan).
pub fn run(domain: &Path, problem: &Path, plan: &Path, verbose: bool) -> CliResult {
    let (domain, problem) = load_task(domain, problem)?;
    let source = read_text(plan)?;
    let plan = parse_plan(&source.text).map_err(|diagnostic| drawn(&source, &[diagnostic]))?;
    let (verdict, trace) = validate_with_trace(&domain, &problem, &plan);
    if verbose {
        for (index, step) in trace.iter().enumerate() {
            outln!(
                "step {} {} (cost {})",
                index + 1,
                apf_pddl::diagnostic::shorten(&step.text, apf_pddl::diagnostic::MAX_MESSAGE_CHARS),
                step.cost
            );
            for fact in &step.added {
                outln!("  + {fact}");
            }
            for fact in &step.deleted {
                outln!("  - {fact}");
            }
        }
    }
    match verdict {
        Verdict::Valid { cost, steps } => {
            outln!("Plan valid: {steps} steps, cost {cost}");
            code(exit::SUCCESS)
        }
        // As VAL: a step naming an unknown action or object, or with the wrong number of
        // arguments, cannot be executed, so the plan is invalid; input errors are for files that
        // cannot be read or parsed.
        Verdict::Invalid(fault) => {
            outln!("Plan invalid: {fault}");
            code(exit::INVALID)
        }
    }
}
