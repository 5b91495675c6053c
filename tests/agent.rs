//! The closed loop in the simulated world: every scene reaches its goal in the ground truth,
//! with the fewest actions when nothing goes wrong; through replanning when grasps fail or an
//! object appears mid-task; goals that hold up to identical blocks take no action; a placement in
//! a bowl beside what lies there lands; a goal no placement reaches is refused at once; a killed
//! run leaves its timeline; and `apf demo` reaches the goal. (The evaluation over 34 tasks and
//! three conditions: `cargo run --release --example evaluate_agent`.)

mod common;

use apf::agent::AgentConfig;
use apf::eval::agent::{task_scene, tasks, trial, TrialResult, CROWDED_TASK, MISFIT_TASK, TASKS};
use apf::geometry::GeometryDb;
use apf::pddl::parse_domain;
use apf::scene::Scene;
use apf::scene::{Pose2, BUNDLED_DOMAIN};
use apf::sensor::Camera;
use apf::sim::{SimConfig, Surprise};
use common::problem_scene;

fn run(name: &str, sim: SimConfig) -> TrialResult {
    run_scene(&problem_scene(name), sim)
}

fn run_scene(scene: &Scene, sim: SimConfig) -> TrialResult {
    let domain = parse_domain(BUNDLED_DOMAIN).expect("parses");
    let seed = sim.seed;
    trial(
        scene,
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
        assert_eq!(
            result.failed_grasps, failures,
            "{name}: {:?}",
            result.events
        );
        // From wherever a slip left the object, the fewest actions: no action but the failed
        // grasps themselves failed to bring the truth one action closer to the goal.
        assert_eq!(
            result.wasted_actions,
            Some(0),
            "{name}, seed {seed}: {} actions, {:?}",
            result.outcome.actions,
            result.events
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

fn task(name: &str) -> Scene {
    let line = TASKS
        .lines()
        .chain([MISFIT_TASK, CROWDED_TASK])
        .find(|l| l.starts_with(&format!("{name} ")))
        .expect("a task of that name");
    task_scene(line, &GeometryDb::bundled()).expect("a scene")
}

#[test]
fn every_evaluation_task_is_a_valid_scene() {
    let database = GeometryDb::bundled();
    let scenes = tasks(&database).expect("scenes");
    assert!(scenes.len() >= 30, "{} tasks", scenes.len());
    for scene in &scenes {
        let violations = apf::scene::violations(&scene.graph, &database, &Default::default());
        assert!(violations.is_empty(), "{}: {violations:?}", scene.name);
        let objects = scene.graph.object_count();
        assert!(
            (3..=6).contains(&objects),
            "{}: {objects} objects",
            scene.name
        );
    }
}

#[test]
fn a_goal_that_holds_up_to_identical_objects_takes_no_actions() {
    // (on b2 colgate) where b1 lies on the box: the blocks cannot be told apart.
    for name in ["holds-up-to-identical", "swap-identical-stack"] {
        let result = run_scene(&task(name), SimConfig::default());
        assert!(result.succeeded(), "{name}: {}", result.outcome.message);
        assert_eq!(result.outcome.actions, 0, "{name}: {:?}", result.events);
        assert_eq!(result.fewest_actions, Some(0), "{name}");
    }
}

#[test]
fn a_placement_into_a_bowl_holding_an_object_lands_on_the_free_floor() {
    let result = run_scene(&task("second-block-in-bowl"), SimConfig::default());
    assert!(
        result.succeeded(),
        "{}; {:?}",
        result.outcome.message,
        result.events
    );
    assert_eq!(result.outcome.actions, 2, "{:?}", result.events);
    assert_eq!(result.outcome.failures_noticed, 0, "{:?}", result.events);
    assert!(
        result.events.iter().any(|e| e == "placed `b2` in `bowl`"),
        "{:?}",
        result.events
    );
    assert!(result.truth_end.contains("(in b1 bowl)") && result.truth_end.contains("(in b2 bowl)"));
}

#[test]
fn the_box_into_the_bowl_exits_1_at_once_naming_the_misfit() {
    let start = std::time::Instant::now();
    let (code, stdout) = apf_run("colgate-in-bowl");
    let seconds = start.elapsed().as_secs_f64();
    assert_eq!(code, Some(1), "{stdout}");
    assert!(seconds < 1.0, "{seconds:.2} s");
    assert!(
        stdout.contains("`colgate` does not fit in `bowl`") && stdout.contains("19.0 x 4.5 cm"),
        "{stdout}"
    );
    assert!(stdout.contains("0 actions"), "{stdout}");
}

/// `apf run` on a task's scene, written as a problem file: its exit code and stdout.
fn apf_run(name: &str) -> (Option<i32>, String) {
    let database = GeometryDb::bundled();
    let scene = task(name);
    let dir = std::env::temp_dir().join(format!("apf-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let path = dir.join(format!("{name}.pddl"));
    let problem = apf::scene::write_problem(&scene, &database, apf::scene::PoseFluents::Include);
    std::fs::write(&path, apf::pddl::print_problem(&problem)).expect("written");
    let output = std::process::Command::new(env!("CARGO_BIN_EXE_apf"))
        .arg("run")
        .arg(&path)
        .output()
        .expect("apf runs");
    let _ = std::fs::remove_dir_all(&dir);
    (
        output.status.code(),
        String::from_utf8_lossy(&output.stdout).into_owned(),
    )
}

#[test]
fn a_bowl_whose_middle_is_taken_exits_1_naming_the_crowded_floor() {
    let (code, stdout) = apf_run("crowded-bowl");
    assert_eq!(code, Some(1), "{stdout}");
    assert!(
        stdout.contains("`b2` does not fit in `bowl`: no free spot on the floor"),
        "{stdout}"
    );
    assert!(stdout.contains("0 actions"), "{stdout}");
}

#[test]
fn a_killed_run_leaves_a_valid_timeline() {
    let dir = std::env::temp_dir().join(format!("apf-killed-{}", std::process::id()));
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_apf"))
        .args(["run", "problems/three-stacked.pddl", "--out"])
        .arg(&dir)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .stdout(std::process::Stdio::null())
        .spawn()
        .expect("apf runs");
    let timeline = dir.join("timeline.json");
    let deadline = std::time::Instant::now() + std::time::Duration::from_secs(60);
    while !timeline.is_file() && std::time::Instant::now() < deadline {
        std::thread::sleep(std::time::Duration::from_millis(10));
    }
    child.kill().expect("killed");
    let _ = child.wait();
    let text = std::fs::read_to_string(&timeline).expect("timeline.json written");
    let timeline: serde_json::Value = serde_json::from_str(&text).expect("valid JSON");
    let steps = timeline["steps"].as_array().expect("steps");
    assert!(!steps.is_empty());
    assert_eq!(steps[0]["step"], 0);
    assert!(steps[0]["plan"].as_array().is_some_and(|p| !p.is_empty()));
    assert_eq!(timeline["summary"]["finished"], false);
    let _ = std::fs::remove_dir_all(&dir);
}
