//! The closed loop in the simulated world: every scene reaches its goal in the ground truth,
//! with the fewest actions when nothing goes wrong; through replanning when grasps fail or an
//! object appears mid-task; and `apf demo` reaches the goal. (Full tables over 20 seeds:
//! `cargo run --release --example evaluate_agent`.)

mod common;

use apf::agent::AgentConfig;
use apf::eval::agent::{trial, TrialResult};
use apf::geometry::GeometryDb;
use apf::pddl::parse_domain;
use apf::scene::{Pose2, BUNDLED_DOMAIN};
use apf::sensor::Camera;
use apf::sim::{SimConfig, Surprise};
use common::problem_scene;

fn run(name: &str, sim: SimConfig) -> TrialResult {
    let domain = parse_domain(BUNDLED_DOMAIN).expect("parses");
    let seed = sim.seed;
    trial(
        &problem_scene(name),
        &domain,
        &GeometryDb::bundled(),
        Camera::kinect_pr2(),
        sim,
        &AgentConfig::seeded(seed),
        &mut |_, _, _| {},
    )
    .expect("runs")
}

const SCENES: [&str; 6] = [
    "two-blocks-separated",
    "two-blocks-stacked",
    "two-blocks-touching",
    "three-stacked",
    "cluttered-tower-of-colgate",
    "block-in-bowl",
];

#[test]
fn every_scene_reaches_its_goal_with_the_fewest_actions() {
    for name in SCENES {
        for seed in 0..2 {
            let result = run(
                name,
                SimConfig {
                    seed,
                    ..SimConfig::default()
                },
            );
            assert!(
                result.goal_in_truth,
                "{name}, seed {seed}: {}; {:?}",
                result.outcome.message, result.events
            );
            assert_eq!(
                Some(result.outcome.actions),
                result.fewest_actions,
                "{name}, seed {seed}: {:?}",
                result.events
            );
            assert_eq!(result.outcome.replans, 0, "{name}, seed {seed}");
        }
    }
}

#[test]
fn failed_grasps_are_recovered_by_replanning() {
    let mut replans = 0;
    for (name, seed) in [
        ("three-stacked", 1),
        ("cluttered-tower-of-colgate", 2),
        ("two-blocks-stacked", 3),
    ] {
        let result = run(
            name,
            SimConfig {
                seed,
                failure_rate: 0.3,
                ..SimConfig::default()
            },
        );
        assert!(
            result.goal_in_truth,
            "{name}, seed {seed}: {}; {:?}",
            result.outcome.message, result.events
        );
        replans += result.outcome.replans;
        let failures = result
            .events
            .iter()
            .filter(|e| e.contains("failed"))
            .count();
        assert!(
            result.outcome.replans >= failures.min(1),
            "{name}: {failures} failures, {} replans",
            result.outcome.replans
        );
    }
    assert!(replans > 0, "some grasp failed and the agent replanned");
}

#[test]
fn an_object_appearing_mid_task_is_taken_into_account() {
    for (name, seed) in [
        ("two-blocks-separated", 0),
        ("cluttered-tower-of-colgate", 1),
    ] {
        let sim = SimConfig {
            seed,
            surprises: vec![Surprise {
                step: 1,
                name: "newbowl".into(),
                geometry: "bowl-16cm".into(),
                pose: Pose2::new(0.2, 0.15, 0.0),
            }],
            ..SimConfig::default()
        };
        let result = run(name, sim);
        assert!(
            result.goal_in_truth,
            "{name}: {}; {:?}",
            result.outcome.message, result.events
        );
        let last = result.outcome.steps.last().expect("steps");
        assert!(
            last.estimate.contains("bowl-16cm[]"),
            "the final estimate has the bowl on the table: {}",
            last.estimate
        );
    }
}

#[test]
fn the_demo_reaches_the_goal_and_writes_its_report() {
    let dir = std::env::temp_dir().join(format!("apf-demo-{}", std::process::id()));
    let output = std::process::Command::new(env!("CARGO_BIN_EXE_apf"))
        .args(["demo", "--out"])
        .arg(&dir)
        .output()
        .expect("apf runs");
    let stdout = String::from_utf8_lossy(&output.stdout);
    assert!(
        output.status.success(),
        "{stdout}{}",
        String::from_utf8_lossy(&output.stderr)
    );
    assert!(
        stdout.contains("goal in the ground truth: reached"),
        "{stdout}"
    );
    for file in [
        "timeline.json",
        "summary.json",
        "timeline.png",
        "step-00-observed.png",
        "step-00-estimate.png",
    ] {
        assert!(dir.join(file).is_file(), "{file} missing");
    }
    let timeline: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("timeline.json")).expect("written"))
            .expect("JSON");
    let steps = timeline["steps"].as_array().expect("steps");
    assert!(steps.len() >= 2 && steps[0]["plan"].as_array().is_some_and(|p| !p.is_empty()));
    assert_eq!(timeline["summary"]["goal_in_truth"], true);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn run_reports_bad_input() {
    let apf = |args: &[&str]| {
        let output = std::process::Command::new(env!("CARGO_BIN_EXE_apf"))
            .args(args)
            .current_dir(env!("CARGO_MANIFEST_DIR"))
            .output()
            .expect("apf runs");
        (
            output.status.code().unwrap_or(-1),
            String::from_utf8_lossy(&output.stderr).into_owned(),
        )
    };
    let (code, stderr) = apf(&[
        "run",
        "problems/two-blocks-stacked.pddl",
        "--surprise",
        "bowl:teapot@0.1,0.1",
    ]);
    assert_eq!(code, 31, "{stderr}");
    assert!(stderr.contains("teapot"), "{stderr}");
    let (code, stderr) = apf(&[
        "run",
        "problems/two-blocks-stacked.pddl",
        "--surprise",
        "nonsense",
    ]);
    assert_eq!(code, 2, "{stderr}");
    let (code, stderr) = apf(&[
        "run",
        "problems/two-blocks-stacked.pddl",
        "--failure-rate",
        "1.5",
    ]);
    assert_eq!(code, 2, "{stderr}");
    let (code, _) = apf(&["run", "problems/two-blocks-stacked.pddl"]);
    assert_eq!(code, 0);
}
