//! The filter's evaluation: the paper's scenes in `problems/` over many seeds, and cluttered
//! scenes from the broad generator (`apf::eval::clutter`: every geometry, 3–10 objects, stacks,
//! containers, touching pairs, occlusions, yaw) by object count and by arrangement, with
//! position errors (median, 90th percentile, max), interval coverage, time and the calibration
//! of the reported MAP probability (table and reliability diagram).
//!
//! ```text
//! cargo run --release --example evaluate_filter -- [--scenes N] [--min K] [--max K]
//!     [--paper-seeds S] [--out DIR] [--tables-from TRIALS.jsonl[,TRIALS.jsonl…]]
//!     [--recalibrate yes]
//!     [--camera-pose X,Y,Z,QX,QY,QZ,QW] [--table auto|bundled] [--first-seed F]
//! ```
//! `--first-seed` starts each object count's scenes at seed n·1000 + F (default 0): F = 50 with
//! `--scenes 50` draws scenes no earlier run was tuned on.
//! `--camera-pose` renders (and estimates) from another pose of the bundled Kinect, in the
//! table frame; `--table auto` fits the table to each observation instead of giving it, as
//! `apf estimate --table auto --camera-pose` does.
//! Defaults: 50 scenes per object count from 3 to 10, 20 seeds per paper scene, results
//! (Markdown tables, one JSON line per trial, the reliability diagrams: out of sample in
//! `filter-reliability.png`, as reported in `filter-reliability-reported.png`) in `benches/results/`.
//! `--tables-from` makes the tables of trial logs again (of a run stopped early, say) without
//! running anything; `--recalibrate yes` reports their estimates as this build's compiled
//! reliability table would (each MAP probability the search's times the table's entry for the
//! trial's size and verdict). That is exact for logs of a build whose search is this build's:
//! calibration is the last step of an estimate and changes nothing the search does.

use apf::eval::clutter::{Arrangement, ClutterScene};
use apf::eval::filter::{
    out_of_sample, trial, trial_on_fitted_table, Calibration, Row, Trial, FOLDS,
};
use apf::filter::calibration::{fit_reliability, SceneSize};
use apf::filter::{FilterConfig, Verdict};
use apf::geometry::GeometryDb;
use apf::scene::{read_scene, SceneGraph};
use apf::sensor::pose::CameraPose;
use apf::sensor::{Camera, KinectNoise};
use rand::SeedableRng;
use std::fmt::Write as _;
use std::io::Write as _;
use std::path::PathBuf;

/// The filter's evaluation: the paper's scenes over many seeds and the broad generator's
/// cluttered scenes, by object count and arrangement.
#[derive(clap::Parser)]
struct Options {
    /// Generator scenes per object count.
    #[arg(long, default_value_t = 50)]
    scenes: u64,
    /// Each count's scenes start at seed n·1000 + this.
    #[arg(long, default_value_t = 0)]
    first_seed: u64,
    /// Fewest objects.
    #[arg(long, default_value_t = 3)]
    min: usize,
    /// Most objects.
    #[arg(long, default_value_t = 10)]
    max: usize,
    /// Seeds per paper scene.
    #[arg(long, default_value_t = 20)]
    paper_seeds: u64,
    /// Where the tables, the trial log and the diagrams go.
    #[arg(long, default_value = "benches/results")]
    out: PathBuf,
    /// Make the tables of these trial logs (comma-separated) without running anything.
    #[arg(long, value_delimiter = ',')]
    tables_from: Vec<PathBuf>,
    /// `yes`: report the logs' estimates as this build's reliability table would.
    #[arg(long, default_value = "no", value_parser = ["yes", "no"])]
    recalibrate: String,
    /// Render (and estimate) from this camera pose, X,Y,Z,QX,QY,QZ,QW in the table frame.
    #[arg(long)]
    camera_pose: Option<String>,
    /// `auto`: fit the table to each observation instead of giving it.
    #[arg(long, default_value = "bundled", value_parser = ["auto", "bundled"])]
    table: String,
}

fn options() -> Options {
    <Options as clap::Parser>::parse()
}

fn main() {
    let options = options();
    std::fs::create_dir_all(&options.out).expect("the results folder");
    let mut trials = if options.tables_from.is_empty() {
        run_all(&options)
    } else {
        options
            .tables_from
            .iter()
            .flat_map(|path| read_log(path))
            .collect()
    };
    if options.recalibrate == "yes" {
        for (_, trial) in &mut trials {
            if let Some((size, verdict, search, _)) = trial.calibration_case() {
                trial.map_probability = search * verdict.reliability(size);
            }
        }
    }
    let report = tables(&trials, &options.out.join("filter-reliability.png"));
    println!("{report}");
    std::fs::write(options.out.join("filter-evaluation.md"), report).expect("the report");
}

/// The trials of a log `evaluate_filter` wrote, with their scene labels.
fn read_log(path: &std::path::Path) -> Vec<(String, Trial)> {
    std::fs::read_to_string(path)
        .expect("the trial log")
        .lines()
        .map(|line| {
            let value: serde_json::Value = serde_json::from_str(line).expect("a JSON line");
            let trial: Trial = serde_json::from_value(value["trial"].clone()).expect("a trial");
            (value["scene"].as_str().unwrap_or("").to_string(), trial)
        })
        .collect()
}

/// Runs every trial, logging each as a JSON line in `filter-trials.jsonl`.
fn run_all(options: &Options) -> Vec<(String, Trial)> {
    let database = GeometryDb::bundled();
    let mut camera = Camera::kinect_pr2();
    if let Some(pose) = &options.camera_pose {
        camera.pose = CameraPose::parse(pose).expect("--camera-pose").pose;
    }
    let config = FilterConfig::default();
    let kinect = KinectNoise::default();
    let mut log = std::fs::File::create(options.out.join("filter-trials.jsonl")).expect("log");
    let mut all = Vec::new();
    let mut run = |truth: &SceneGraph, seed: u64, label: &str| {
        let mut result = if options.table == "auto" {
            trial_on_fitted_table(truth, &database, &camera, &kinect, &config, seed)
                .expect("the trial runs")
        } else {
            trial(truth, &database, &camera, &kinect, &config, seed).expect("the trial runs")
        };
        result.arrangements = ClutterScene::arrangements(truth, &database, &camera);
        let line = serde_json::json!({ "scene": label, "seed": seed, "trial": result });
        writeln!(log, "{line}").expect("log line");
        eprintln!(
            "{label} seed {seed}: {} p = {:.3}, {:.2} s, explained {:.2}",
            if result.correct { "right" } else { "WRONG" },
            result.map_probability,
            result.seconds,
            result.explained,
        );
        if !result.correct {
            eprintln!(
                "    truth: {}\n    MAP:   {}",
                result.true_class, result.map_class
            );
        }
        all.push((label.to_string(), result));
    };
    for (name, truth) in paper_scenes(&database) {
        for seed in 0..options.paper_seeds {
            run(&truth, seed, &name);
        }
    }
    for count in options.min..=options.max {
        let generator = ClutterScene {
            objects: count,
            ..ClutterScene::default()
        };
        for seed in options.first_seed..options.first_seed + options.scenes {
            let scene_seed = 1000 * count as u64 + seed;
            let mut rng = rand::rngs::ChaCha8Rng::seed_from_u64(scene_seed);
            let truth = generator.draw(&database, &camera, &mut rng);
            run(&truth, scene_seed, &format!("clutter-{count}"));
        }
    }
    all
}

/// The tables: per paper scene, per object count of the cluttered scenes, per arrangement;
/// the calibration table, and the reliability diagram drawn to `diagram` (out of sample) and
/// beside it to `filter-reliability-reported.png` (as reported).
fn tables(trials: &[(String, Trial)], diagram: &std::path::Path) -> String {
    let mut report = String::new();
    // Each label once, in the order first met (several logs repeat the same labels).
    let mut seen = std::collections::HashSet::new();
    let mut labels: Vec<&str> = trials.iter().map(|(l, _)| l.as_str()).collect();
    labels.retain(|l| seen.insert(*l));
    let of = |label: &str| -> Vec<&Trial> {
        trials
            .iter()
            .filter(|(l, _)| l == label)
            .map(|(_, t)| t)
            .collect()
    };
    let (clutter, paper): (Vec<&str>, Vec<&str>) =
        labels.iter().partition(|l| l.starts_with("clutter-"));
    if !paper.is_empty() {
        let _ = writeln!(report, "{}", Row::header("paper scene"));
        for label in paper {
            let _ = writeln!(report, "{}", Row::new(label, &of(label)).markdown());
        }
    }
    let _ = writeln!(report, "\n{}", Row::header("cluttered scenes"));
    for label in &clutter {
        let count = label.trim_start_matches("clutter-");
        let _ = writeln!(
            report,
            "{}",
            Row::new(&format!("{count} objects"), &of(label)).markdown()
        );
    }
    let cluttered: Vec<&Trial> = trials
        .iter()
        .filter(|(l, _)| l.starts_with("clutter-"))
        .map(|(_, t)| t)
        .collect();
    let _ = writeln!(report, "\n{}", Row::header("cluttered scenes holding"));
    for kind in Arrangement::ALL {
        let holding: Vec<&Trial> = cluttered
            .iter()
            .copied()
            .filter(|t| t.arrangements.contains(&kind))
            .collect();
        let _ = writeln!(report, "{}", Row::new(kind.name(), &holding).markdown());
    }
    let all: Vec<&Trial> = trials.iter().map(|(_, t)| t).collect();
    let calibration = Calibration::new(&all);
    let reported = diagram.with_file_name("filter-reliability-reported.png");
    if let Err(error) = apf::report::reliability_diagram(&reported, &calibration.bins) {
        eprintln!("{error}");
    }
    let _ = writeln!(
        report,
        "\nAs this run reported (its build's compiled reliability table, `filter::calibration::RELIABILITY`, or this build's with `--recalibrate`):\n\n{}",
        calibration_table(&calibration)
    );
    let _ = writeln!(report, "{}", errors_by_size(&all));
    let held_out = out_of_sample(&all, FOLDS);
    let held_out: Vec<&Trial> = held_out.iter().collect();
    let calibration = Calibration::new(&held_out);
    let _ = writeln!(
        report,
        "\nOut of sample (trial k in fold k % {FOLDS}, each fold calibrated by a table fitted on the other folds):\n\n{}",
        calibration_table(&calibration)
    );
    let _ = writeln!(report, "{}", errors_by_size(&held_out));
    // Fitted on the cluttered scenes alone, as the compiled table is: the paper's are all right.
    let fitted = fit_reliability(cluttered.iter().filter_map(|t| t.calibration_case()));
    for size in SceneSize::ALL {
        let of_size = |v: Verdict| {
            cluttered
                .iter()
                .filter(|t| t.verdict == Some(v) && SceneSize::of(t.objects) == size)
                .count()
        };
        let _ = writeln!(
            report,
            "\nReliability per verdict fitted on the cluttered scenes of {size} (converged, unsettled, poor fit, lost): {:.3?}, from {:?} trials.",
            fitted[size.index()],
            Verdict::ALL.map(of_size)
        );
    }
    if let Err(error) = apf::report::reliability_diagram(diagram, &calibration.bins) {
        eprintln!("{error}");
    }
    report
}

/// The expected calibration error of the trials of each scene size apart.
fn errors_by_size(trials: &[&Trial]) -> String {
    let mut text = String::from("By scene size:");
    for size in SceneSize::ALL {
        let of_size: Vec<&Trial> = trials
            .iter()
            .copied()
            .filter(|t| SceneSize::of(t.objects) == size)
            .collect();
        if !of_size.is_empty() {
            let error = Calibration::new(&of_size).expected_error;
            let _ = write!(text, " {size}, {} trials: {error:.3}.", of_size.len());
        }
    }
    text
}

fn calibration_table(calibration: &Calibration) -> String {
    let mut text = String::from(
        "| reported MAP probability | estimates | right | accuracy | mean reported |\n|---|---:|---:|---:|---:|\n",
    );
    for (bin, (count, right, confidence)) in calibration.bins.iter().enumerate() {
        if *count == 0 {
            continue;
        }
        let _ = writeln!(
            text,
            "| {:.1}–{:.1} | {count} | {right} | {:.3} | {confidence:.3} |",
            bin as f64 / 10.0,
            (bin + 1) as f64 / 10.0,
            *right as f64 / *count as f64
        );
    }
    let (sure, sure_right) = calibration.confident;
    let _ = write!(
        text,
        "\nExpected calibration error (10 bins): {:.3}. Reported p ≥ 0.99: {sure_right}/{sure} right.",
        calibration.expected_error
    );
    text
}

fn paper_scenes(database: &GeometryDb) -> Vec<(String, SceneGraph)> {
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
        .map(|path| {
            let text = std::fs::read_to_string(path).expect("readable");
            let problem = apf::pddl::parse_problem(&text).expect("parses");
            (
                problem.name.text.clone(),
                read_scene(&problem, database).expect("a scene").graph,
            )
        })
        .collect()
}
