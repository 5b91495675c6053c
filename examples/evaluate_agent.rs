//! The agent's evaluation tables: every scene in `problems/` with its goal over many seeds —
//! with Kinect noise and no failures, with a 20% grasp failure rate, and with a bowl appearing
//! mid-task.
//!
//! `cargo run --release --example evaluate_agent -- [SEEDS]` (default 20).

use apf::agent::AgentConfig;
use apf::eval::agent::{trial, TrialResult};
use apf::geometry::GeometryDb;
use apf::pddl::parse_domain;
use apf::scene::{read_scene, Pose2, BUNDLED_DOMAIN};
use apf::sensor::Camera;
use apf::sim::{SimConfig, Surprise};

fn main() {
    let seeds: u64 = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(20);
    let database = GeometryDb::bundled();
    let domain = parse_domain(BUNDLED_DOMAIN).expect("the bundled domain parses");
    let mut paths: Vec<_> = std::fs::read_dir("problems")
        .expect("problems/")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e == "pddl"))
        .collect();
    paths.sort();
    let scenes: Vec<_> = paths
        .iter()
        .map(|p| {
            read_scene(
                &apf::pddl::parse_problem(&std::fs::read_to_string(p).expect("readable"))
                    .expect("parses"),
                &database,
            )
            .expect("a scene")
        })
        .collect();
    type Condition = (&'static str, fn(u64) -> SimConfig);
    let conditions: [Condition; 3] = [
        ("Kinect noise, no failures", |seed| SimConfig {
            seed,
            ..SimConfig::default()
        }),
        ("grasp failure rate 0.2", |seed| SimConfig {
            seed,
            failure_rate: 0.2,
            ..SimConfig::default()
        }),
        ("a bowl appears before the 2nd observation", |seed| {
            SimConfig {
                seed,
                surprises: vec![Surprise {
                    step: 1,
                    name: "newbowl".into(),
                    geometry: "bowl-16cm".into(),
                    pose: Pose2::new(0.2, 0.15, 0.0),
                }],
                ..SimConfig::default()
            }
        }),
    ];
    for (label, make) in conditions {
        println!("\n{label}\n");
        println!("| scene | goal reached (truth) | minimal actions | median actions (fewest) | replans | median time |");
        println!("|---|---:|---:|---:|---:|---:|");
        for scene in &scenes {
            let results: Vec<TrialResult> = (0..seeds)
                .map(|seed| {
                    trial(
                        scene,
                        &domain,
                        &database,
                        Camera::kinect_pr2(),
                        make(seed),
                        &AgentConfig::seeded(seed),
                        &mut |_, _, _| {},
                    )
                    .expect("runs")
                })
                .collect();
            let reached = results.iter().filter(|r| r.goal_in_truth).count();
            let minimal = results
                .iter()
                .filter(|r| r.goal_in_truth && Some(r.outcome.actions) == r.fewest_actions)
                .count();
            let mut actions: Vec<usize> = results.iter().map(|r| r.outcome.actions).collect();
            actions.sort();
            let replans: usize = results.iter().map(|r| r.outcome.replans).sum();
            let mut times: Vec<f64> = results.iter().map(|r| r.seconds).collect();
            times.sort_by(f64::total_cmp);
            println!(
                "| {} | {reached}/{seeds} | {minimal}/{seeds} | {} ({}) | {replans} | {:.2} s |",
                scene.name,
                actions[actions.len() / 2],
                results[0]
                    .fewest_actions
                    .map_or("?".into(), |n| n.to_string()),
                times[times.len() / 2]
            );
        }
    }
}
