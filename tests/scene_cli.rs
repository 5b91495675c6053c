//! `apf scene`: the tree, JSON, DOT and symbolic output, invalid scenes (exit 1) and bad input
//! (exit 31), as users see them.

mod common;

use common::run_apf;

#[test]
fn the_cluttered_tower_of_colgate_as_a_tree() {
    insta::assert_snapshot!(run_apf(
        ".",
        &["scene", "problems/cluttered-tower-of-colgate.pddl"]
    ));
}

#[test]
fn invalid_scenes_list_their_violations() {
    for name in ["overlapping", "off-support", "stale-clear", "cycle"] {
        let path = format!("tests/fixtures/scenes/{name}.pddl");
        insta::assert_snapshot!(format!("scene-{name}"), run_apf(".", &["scene", &path]));
    }
}

#[test]
fn bad_input_is_an_input_error() {
    for name in ["unknown-geometry", "missing-pose"] {
        let path = format!("tests/fixtures/scenes/{name}.pddl");
        insta::assert_snapshot!(format!("scene-{name}"), run_apf(".", &["scene", &path]));
    }
    let output = run_apf(".", &["scene", "problems/blocks/reverse-stack.pddl"]);
    assert!(output.starts_with("exit 31"), "{output}");
    assert!(output.contains("tabletop"), "{output}");
}

#[test]
fn json_has_world_poses_and_validity() {
    let output = std::process::Command::new(env!("CARGO_BIN_EXE_apf"))
        .args(["scene", "problems/three-stacked.pddl", "--json"])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("apf runs");
    assert!(output.status.success());
    let json: serde_json::Value = serde_json::from_slice(&output.stdout).expect("JSON");
    assert_eq!(json["valid"], true);
    let objects = json["objects"].as_array().expect("objects");
    let colgate = objects
        .iter()
        .find(|o| o["name"] == "colgate")
        .expect("colgate");
    assert_eq!(colgate["relation"], "on");
    assert_eq!(colgate["parent"], "block2");
    let z = colgate["world"]["z"].as_f64().expect("a number");
    assert!((z - 0.12).abs() < 1e-9, "two 6 cm blocks below: {z}");
}

#[test]
fn dot_and_symbolic_outputs() {
    let dir = std::env::temp_dir().join(format!("apf-scene-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let dot = dir.join("scene.dot");
    let domain = dir.join("domain.pddl");
    let output = std::process::Command::new(env!("CARGO_BIN_EXE_apf"))
        .arg("scene")
        .arg("problems/block-in-bowl.pddl")
        .arg("--symbolic")
        .arg("--dot")
        .arg(&dot)
        .arg("--symbolic-domain")
        .arg(&domain)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("apf runs");
    assert!(output.status.success());
    let problem = String::from_utf8(output.stdout).expect("text");
    assert!(
        problem.contains("(on bowl table)") && !problem.contains("(= (x"),
        "{problem}"
    );
    let dot = std::fs::read_to_string(&dot).expect("DOT written");
    assert!(dot.starts_with("digraph") && dot.contains("bowl"), "{dot}");
    let domain = std::fs::read_to_string(&domain).expect("domain written");
    assert!(
        !domain.contains(":functions") && !domain.contains(":numeric-fluents"),
        "{domain}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_closed_stdout_ends_apf_quietly() {
    use std::process::{Command, Stdio};
    let mut child = Command::new(env!("CARGO_BIN_EXE_apf"))
        .args([
            "scene",
            "problems/cluttered-tower-of-colgate.pddl",
            "--json",
        ])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("apf starts");
    // The reader goes away before apf writes: as `apf ... | head -0` would.
    drop(child.stdout.take());
    let output = child.wait_with_output().expect("apf ends");
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(!stderr.contains("panicked"), "{stderr}");
}
