//! Helpers shared by the CLI tests.

use std::path::Path;
use std::process::Command;

/// Runs the `apf` binary with `args` in `dir` (relative to the repository root), colour off;
/// returns "exit N", then stdout and stderr, for snapshots.
#[allow(dead_code)]
pub fn run_apf(dir: &str, args: &[&str]) -> String {
    let output = Command::new(env!("CARGO_BIN_EXE_apf"))
        .args(args)
        .current_dir(Path::new(env!("CARGO_MANIFEST_DIR")).join(dir))
        .env("NO_COLOR", "1")
        .output()
        .expect("the apf binary runs");
    format!(
        "exit {}\n--- stdout\n{}--- stderr\n{}",
        output
            .status
            .code()
            .map_or("signal".to_string(), |code| code.to_string()),
        String::from_utf8_lossy(&output.stdout),
        String::from_utf8_lossy(&output.stderr)
    )
}

/// Runs the `apf` binary with `args` from the repository root; returns the exit code, stdout
/// and stderr.
#[allow(dead_code)]
pub fn apf(args: &[&str]) -> (i32, String, String) {
    let output = Command::new(env!("CARGO_BIN_EXE_apf"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("apf runs");
    (
        output.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&output.stdout).into_owned(),
        String::from_utf8_lossy(&output.stderr).into_owned(),
    )
}

/// A path in a temporary folder of this test process.
#[allow(dead_code)]
pub fn temp(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("apf-tests-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir.join(name)
}

/// The scene of `problems/NAME.pddl`.
#[allow(dead_code)]
pub fn problem_scene(name: &str) -> apf::scene::Scene {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("problems/{name}.pddl"));
    let problem = apf::pddl::parse_problem(&std::fs::read_to_string(path).expect("readable"))
        .expect("parses");
    apf::scene::read_scene(&problem, &apf::geometry::GeometryDb::bundled()).expect("a scene")
}

/// A Kinect frame of `problems/PROBLEM.pddl` rendered by `apf render --noise kinect` (noise drawn
/// from `seed`) into the test folder as `name`.
#[allow(dead_code)]
pub fn kinect_frame(problem: &str, name: &str, seed: u64) -> std::path::PathBuf {
    let path = temp(name);
    let seed = seed.to_string();
    let (code, _, stderr) = apf(&[
        "render",
        problem,
        "--noise",
        "kinect",
        "--seed",
        &seed,
        "--out",
        path.to_str().expect("utf-8"),
    ]);
    assert_eq!(code, 0, "{stderr}");
    path
}

/// The filter's model of `truth` and a simulated Kinect observation of it (noise drawn from
/// `seed`), with the bundled geometries and the PR2's Kinect: the setup the filter tests share.
#[allow(dead_code)]
pub fn kinect_setup(
    truth: &apf::scene::SceneGraph,
    config: &apf::filter::FilterConfig,
    seed: u64,
) -> (apf::filter::Model, apf::sensor::DepthImage) {
    apf::eval::filter::estimation_setup(
        truth,
        &apf::geometry::GeometryDb::bundled(),
        &apf::sensor::Camera::kinect_pr2(),
        &apf::sensor::KinectNoise::default(),
        config,
        seed,
    )
    .expect("the scene renders")
}
