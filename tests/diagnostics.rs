//! Snapshot tests: what `apf check` shows for typical mistakes — the message, the file:line:col,
//! the source line with a caret, and what was expected there.
//!
//! The fixtures are in `tests/fixtures/mistakes/`; each is `blocks.pddl` with one thing wrong.
//! Update snapshots after a deliberate change with `INSTA_UPDATE=always cargo test --test diagnostics`
//! and review the diff.

use std::process::Command;

mod common;

/// Runs `apf check ARGS` in the fixture folder.
fn apf_check(args: &[&str]) -> String {
    let mut all = vec!["check"];
    all.extend_from_slice(args);
    common::run_apf("tests/fixtures/mistakes", &all)
}

macro_rules! mistake {
    ($test:ident, $($file:literal),+) => {
        #[test]
        fn $test() {
            insta::assert_snapshot!(stringify!($test), apf_check(&[$($file),+]));
        }
    };
}

mistake!(
    clean_domain_and_problem_say_ok,
    "blocks.pddl",
    "two-blocks.pddl"
);
mistake!(unclosed_parenthesis, "01-unclosed-parenthesis.pddl");
mistake!(extra_parenthesis, "02-extra-parenthesis.pddl");
mistake!(misspelled_keyword, "03-misspelled-keyword.pddl");
mistake!(unknown_requirement, "04-unknown-requirement.pddl");
mistake!(undeclared_predicate, "05-undeclared-predicate.pddl");
mistake!(wrong_arity, "06-wrong-arity.pddl");
mistake!(free_variable, "07-free-variable.pddl");
mistake!(undeclared_type, "08-undeclared-type.pddl");
mistake!(
    missing_requirement_is_a_warning,
    "09-missing-requirement.pddl"
);
mistake!(duplicate_action, "10-duplicate-action.pddl");
mistake!(bare_name_in_formula, "11-bare-name-in-formula.pddl");
mistake!(
    problem_object_of_wrong_type,
    "blocks.pddl",
    "12-problem-wrong-type.pddl"
);
mistake!(
    problem_for_another_domain,
    "blocks.pddl",
    "13-problem-other-domain.pddl"
);
mistake!(
    problem_without_goal,
    "blocks.pddl",
    "14-problem-missing-goal.pddl"
);
mistake!(not_utf8, "15-not-utf8.pddl");
mistake!(missing_file, "no-such-file.pddl");
mistake!(problem_without_its_domain, "13-problem-other-domain.pddl");

#[test]
fn usage_errors_exit_2() {
    let output = Command::new(env!("CARGO_BIN_EXE_apf"))
        .arg("check")
        .output()
        .expect("apf runs");
    assert_eq!(output.status.code(), Some(2));
    let output = Command::new(env!("CARGO_BIN_EXE_apf"))
        .arg("frobnicate")
        .output()
        .expect("apf runs");
    assert_eq!(output.status.code(), Some(2));
}
