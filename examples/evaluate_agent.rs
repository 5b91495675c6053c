//! The agent's evaluation: every task of `apf::eval::agent::TASKS` (3–6 objects, every goal kind,
//! identical blocks, bowls with something inside) under three conditions — Kinect noise alone,
//! a 20% grasp failure rate, a block appearing before the second observation — with the verdict
//! judged in the ground truth up to identical objects. Prints markdown tables and writes one
//! JSON line per run to `benches/results/agent-trials.jsonl`.
//!
//! `cargo run --release --example evaluate_agent -- [SEEDS] [--problems] [--only NAME,...]
//! [--log PATH] [--runner-up-above P] [--runner-up-within S]` (default 1 seed a task;
//! `--problems` runs the scenes of `problems/` instead; `--only` runs the named tasks alone;
//! `--log` writes the JSON lines there instead; the last two set the agent's runner-up look).

use apf::agent::AgentConfig;
use apf::eval::agent::{tasks, trial, TrialResult};
use apf::geometry::GeometryDb;
use apf::pddl::parse_domain;
use apf::scene::{read_scene, Pose2, Scene, BUNDLED_DOMAIN};
use apf::sensor::Camera;
use apf::sim::{SimConfig, Surprise};
use std::io::Write;

type Condition = (&'static str, fn(u64) -> SimConfig);

const CONDITIONS: [Condition; 3] = [
    ("Kinect noise, no failures", |seed| SimConfig {
        seed,
        ..SimConfig::default()
    }),
    ("grasp failure rate 0.2", |seed| SimConfig {
        seed,
        failure_rate: 0.2,
        ..SimConfig::default()
    }),
    ("a block appears before the 2nd observation", |seed| {
        SimConfig {
            seed,
            surprises: vec![Surprise {
                step: 1,
                name: "newblock".into(),
                geometry: "block-6cm".into(),
                pose: Pose2::new(0.22, 0.16, 0.0),
            }],
            ..SimConfig::default()
        }
    }),
];

fn problem_scenes(database: &GeometryDb) -> Vec<Scene> {
    // The paper's scenes ship with the repository, wherever the example is run from.
    let problems = concat!(env!("CARGO_MANIFEST_DIR"), "/problems");
    let mut paths: Vec<_> = std::fs::read_dir(problems)
        .expect("the repository's problems/")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e == "pddl"))
        .collect();
    paths.sort();
    paths
        .iter()
        .map(|p| {
            let text = std::fs::read_to_string(p).expect("readable");
            read_scene(&apf::pddl::parse_problem(&text).expect("parses"), database)
                .expect("a scene")
        })
        .collect()
}

fn quantile(sorted: &[f64], q: f64) -> f64 {
    sorted[((sorted.len() - 1) as f64 * q).round() as usize]
}

/// The agent's evaluation: every task under three conditions, judged in the ground truth.
#[derive(clap::Parser)]
struct Options {
    /// Seeds a task (each condition).
    #[arg(default_value_t = 1)]
    seeds: u64,
    /// Run the scenes of `problems/` instead of the tasks.
    #[arg(long)]
    problems: bool,
    /// Run these tasks alone (comma-separated names).
    #[arg(long, value_delimiter = ',')]
    only: Vec<String>,
    /// Where the JSON lines go.
    #[arg(long, default_value = "benches/results/agent-trials.jsonl")]
    log: String,
    /// The agent's runner-up look: a runner-up graph at least this probable is planned from
    /// too (`AgentConfig::runner_up_above`).
    #[arg(long)]
    runner_up_above: Option<f64>,
    /// The agent's runner-up look: a less probable runner-up counts when its explained share of
    /// the pixels trails the MAP's by at most this (`AgentConfig::runner_up_within`).
    #[arg(long)]
    runner_up_within: Option<f64>,
}

fn main() {
    let options = <Options as clap::Parser>::parse();
    let seeds = options.seeds;
    let database = GeometryDb::bundled();
    let domain = parse_domain(BUNDLED_DOMAIN).expect("the bundled domain parses");
    let mut scenes = if options.problems {
        problem_scenes(&database)
    } else {
        tasks(&database).expect("the evaluation tasks are scenes")
    };
    // A task's seeds follow its place in the whole list, so `--only` reruns the same runs.
    let mut indices: Vec<u64> = (0..scenes.len() as u64).collect();
    if !options.only.is_empty() {
        if let Some(unknown) = options
            .only
            .iter()
            .find(|name| !scenes.iter().any(|s| &s.name == *name))
        {
            eprintln!("error: --only: no task is named `{unknown}`");
            std::process::exit(2);
        }
        let keep: Vec<bool> = scenes
            .iter()
            .map(|s| options.only.contains(&s.name))
            .collect();
        indices.retain(|i| keep[*i as usize]);
        scenes.retain(|s| options.only.contains(&s.name));
    }
    let (above, within) = (options.runner_up_above, options.runner_up_within);
    let defaults = AgentConfig::default();
    let mut log = std::fs::File::create(&options.log).expect("writable");
    // Task by task, each under the three conditions, so a run cut short covers them evenly.
    let mut results: Vec<Vec<Vec<TrialResult>>> = vec![Vec::new(); CONDITIONS.len()];
    for (index, scene) in indices.iter().zip(&scenes) {
        for (c, (label, make)) in CONDITIONS.iter().enumerate() {
            let runs: Vec<TrialResult> = (0..seeds)
                .map(|s| {
                    let seed = index * 100 + s;
                    let result = trial(
                        scene,
                        &domain,
                        &database,
                        Camera::kinect_pr2(),
                        make(seed),
                        &AgentConfig {
                            runner_up_above: above.unwrap_or(defaults.runner_up_above),
                            runner_up_within: within.or(defaults.runner_up_within),
                            ..AgentConfig::seeded(seed)
                        },
                        &mut |_, _, _| {},
                    )
                    .expect("runs");
                    let line = serde_json::json!({
                        "task": scene.name, "objects": scene.graph.object_count(),
                        "condition": label, "seed": seed,
                        "succeeded": result.succeeded(), "minimal": result.minimal(),
                        "actions": result.outcome.actions, "fewest": result.fewest_actions,
                        "minimal_up_to_failures": result.minimal_up_to_failures(),
                        "wasted_actions": result.wasted_actions,
                        "failed_grasps": result.failed_grasps,
                        "update_seconds": result.outcome.steps.iter().map(|s| s.update_seconds).collect::<Vec<_>>(),
                        "estimation_seconds": result.outcome.steps.iter().map(|s| s.estimation_seconds).collect::<Vec<_>>(),
                        "replans": result.outcome.replans, "looks": result.outcome.looks,
                        "runner_up_looks": result.outcome.runner_up_looks,
                        "failures_noticed": result.outcome.failures_noticed,
                        "seconds": result.seconds, "stop": result.outcome.stop,
                        "message": result.outcome.message,
                        "failing_in_truth": result.failing_in_truth,
                        "events": result.events,
                    });
                    writeln!(log, "{line}").expect("writable");
                    eprintln!("{} / {label}: {}", scene.name, result.outcome.message);
                    result
                })
                .collect();
            results[c].push(runs);
        }
    }
    for ((label, _), per_task) in CONDITIONS.iter().zip(&results) {
        table(label, &scenes, per_task, seeds);
    }
}

fn table(label: &str, scenes: &[Scene], per_task: &[Vec<TrialResult>], seeds: u64) {
    println!("\n### {label}\n");
    println!("| task | objects | reached | fewest actions | fewest up to failed grasps | actions (fewest) | replans | looks (runner-up) | failures noticed | max time | stop |");
    println!("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|");
    for (scene, results) in scenes.iter().zip(per_task) {
        let count = |f: fn(&TrialResult) -> bool| results.iter().filter(|r| f(r)).count();
        let mut actions: Vec<usize> = results.iter().map(|r| r.outcome.actions).collect();
        actions.sort();
        let max_time = results.iter().map(|r| r.seconds).fold(0.0, f64::max);
        let stops: Vec<String> = results
            .iter()
            .filter(|r| !r.succeeded())
            .map(|r| r.outcome.message.clone())
            .collect();
        println!(
            "| {} | {} | {}/{seeds} | {}/{seeds} | {}/{seeds} | {} ({}) | {} | {} ({}) | {} | {:.1} s | {} |",
            scene.name,
            scene.graph.object_count(),
            count(TrialResult::succeeded),
            count(TrialResult::minimal),
            count(TrialResult::minimal_up_to_failures),
            actions[actions.len() / 2],
            results[0]
                .fewest_actions
                .map_or("?".into(), |n| n.to_string()),
            results.iter().map(|r| r.outcome.replans).sum::<usize>(),
            results.iter().map(|r| r.outcome.looks).sum::<usize>(),
            results
                .iter()
                .map(|r| r.outcome.runner_up_looks)
                .sum::<usize>(),
            results
                .iter()
                .map(|r| r.outcome.failures_noticed)
                .sum::<usize>(),
            max_time,
            stops.join("; ").replace('|', "/")
        );
    }
    let all: Vec<&TrialResult> = per_task.iter().flatten().collect();
    let n = all.len();
    let reached = all.iter().filter(|r| r.succeeded()).count();
    let minimal = all.iter().filter(|r| r.minimal()).count();
    let up_to_failures = all.iter().filter(|r| r.minimal_up_to_failures()).count();
    let mut times: Vec<f64> = all.iter().map(|r| r.seconds).collect();
    times.sort_by(f64::total_cmp);
    let mut estimates: Vec<f64> = all
        .iter()
        .flat_map(|r| r.outcome.steps.iter().map(|s| s.estimation_seconds))
        .collect();
    estimates.sort_by(f64::total_cmp);
    let mut updates: Vec<f64> = all
        .iter()
        .flat_map(|r| r.outcome.steps.iter().map(|s| s.update_seconds))
        .collect();
    updates.sort_by(f64::total_cmp);
    println!(
        "\n**{label}: {reached}/{n} reached ({:.0}%), {minimal}/{n} with the fewest actions ({:.0}%), {up_to_failures}/{n} with the fewest from wherever failed grasps left the world ({:.0}%); time per run median {:.1} s, p90 {:.1} s, max {:.1} s; estimate per step (looks included) median {:.2} s, p90 {:.2} s, max {:.2} s; belief update after an action median {:.2} s, p90 {:.2} s, max {:.2} s.**",
        100.0 * reached as f64 / n as f64,
        100.0 * minimal as f64 / n as f64,
        100.0 * up_to_failures as f64 / n as f64,
        quantile(&times, 0.5),
        quantile(&times, 0.9),
        quantile(&times, 1.0),
        quantile(&estimates, 0.5),
        quantile(&estimates, 0.9),
        quantile(&estimates, 1.0),
        quantile(&updates, 0.5),
        quantile(&updates, 0.9),
        quantile(&updates, 1.0)
    );
}
