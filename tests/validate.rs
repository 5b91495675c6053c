//! `apf validate`: verdicts, exit codes and messages for people, as snapshots.
//!
//! Fixtures: `domains/blocks.pddl`, `problems/blocks/reverse-stack.pddl` and the plans in
//! `tests/fixtures/plans/`. Update snapshots after a deliberate change with
//! `INSTA_UPDATE=always cargo test --test validate` and review the diff.

mod common;

/// Runs `apf validate` on the bundled blocks task and `plan`; returns "exit N", stdout, stderr.
fn apf_validate(plan: &str, verbose: bool) -> String {
    let plan = format!("tests/fixtures/plans/{plan}");
    let mut args = vec!["validate"];
    if verbose {
        args.push("--verbose");
    }
    args.extend([
        "domains/blocks.pddl",
        "problems/blocks/reverse-stack.pddl",
        &plan,
    ]);
    common::run_apf(".", &args)
}

macro_rules! plan_case {
    ($test:ident, $plan:literal, $verbose:literal, $exit:literal) => {
        #[test]
        fn $test() {
            let output = apf_validate($plan, $verbose);
            assert!(
                output.starts_with(concat!("exit ", $exit, "\n")),
                "{output}"
            );
            insta::assert_snapshot!(stringify!($test), output);
        }
    };
}

plan_case!(valid_plan_exits_0, "reverse.plan", false, "0");
plan_case!(verbose_lists_state_changes, "reverse.plan", true, "0");
plan_case!(
    failing_precondition_exits_1,
    "skips-a-step.plan",
    false,
    "1"
);
plan_case!(unmet_goal_exits_1, "stops-short.plan", false, "1");
// As VAL judges them: a step that names no action instance of the domain makes the plan
// invalid (exit 1), it does not make the input bad.
plan_case!(
    unknown_object_is_an_invalid_plan,
    "unknown-object.plan",
    false,
    "1"
);
plan_case!(
    plan_for_another_domain_is_an_invalid_plan,
    "other-domain.plan",
    false,
    "1"
);
plan_case!(
    wrong_arity_is_an_invalid_plan,
    "wrong-arity.plan",
    false,
    "1"
);
plan_case!(truncated_plan_is_bad_input, "truncated.plan", false, "31");
plan_case!(garbage_is_bad_input, "garbage.plan", false, "31");
// An empty plan file is the empty plan, as IPC and VAL read it: here the goal is unmet.
plan_case!(empty_file_is_the_empty_plan, "empty.plan", false, "1");
plan_case!(missing_plan_file_is_bad_input, "no-such.plan", false, "31");
