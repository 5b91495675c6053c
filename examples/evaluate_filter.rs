//! The filter's evaluation tables: every scene in `problems/` over many seeds (data-driven and
//! uniform start), and random scenes of 3–5 boxes by object count and by noise level.
//!
//! `cargo run --release --example evaluate_filter -- [SEEDS] [RANDOM_SEEDS]` (defaults 20, 50).

use apf::filter::evaluation::{trial, Trial};
use apf::filter::{FilterConfig, Initialization};
use apf::geometry::GeometryDb;
use apf::scene::random::RandomScene;
use apf::scene::{read_scene, SceneGraph};
use apf::sensor::{Camera, KinectNoise};
use rand::SeedableRng;

fn main() {
    let mut args = std::env::args().skip(1);
    let seeds: u64 = args.next().and_then(|a| a.parse().ok()).unwrap_or(20);
    let random_seeds: u64 = args.next().and_then(|a| a.parse().ok()).unwrap_or(50);
    let database = GeometryDb::bundled();
    let camera = Camera::kinect_pr2();
    let config = FilterConfig::default();
    let kinect = KinectNoise::default();
    // Trials of one table row: the truth of each seed, estimated with `config` through `sensor`.
    let trials = |count: u64,
                  truth: &dyn Fn(u64) -> SceneGraph,
                  sensor: &KinectNoise,
                  config: &FilterConfig|
     -> Vec<Trial> {
        (0..count)
            .map(|seed| {
                trial(&truth(seed), &database, &camera, sensor, config, seed).expect("runs")
            })
            .collect()
    };

    let mut paths: Vec<_> = std::fs::read_dir("problems")
        .expect("problems/")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e == "pddl"))
        .collect();
    paths.sort();
    let scenes: Vec<(String, SceneGraph)> = paths
        .iter()
        .map(|path| {
            let problem =
                apf::pddl::parse_problem(&std::fs::read_to_string(path).expect("readable"))
                    .expect("parses");
            (
                problem.name.text.clone(),
                read_scene(&problem, &database).expect("a scene").graph,
            )
        })
        .collect();
    let uniform = FilterConfig {
        initialization: Initialization::Uniform,
        ..config.clone()
    };
    for (title, config) in [
        ("scene", &config),
        ("scene, uniform start (the paper's)", &uniform),
    ] {
        header(title);
        for (name, truth) in &scenes {
            print_row(name, &trials(seeds, &|_| truth.clone(), &kinect, config));
        }
    }

    let boxes = |objects: usize| {
        move |seed: u64| {
            RandomScene {
                objects,
                geometries: vec!["block-6cm".into(), "colgate-box".into()],
                random_yaw: false,
                hold_probability: 0.0,
                ..RandomScene::default()
            }
            .draw(
                &GeometryDb::bundled(),
                &mut rand::rngs::ChaCha8Rng::seed_from_u64(seed),
            )
        }
    };
    header("random boxes");
    for objects in 3..=5 {
        print_row(
            &format!("{objects} objects"),
            &trials(random_seeds, &boxes(objects), &kinect, &config),
        );
    }
    header("4 random boxes, noise");
    for scale in [0.0, 1.0, 2.0, 4.0] {
        let sensor = KinectNoise {
            noise_scale: scale,
            ..kinect
        };
        print_row(
            &format!("{scale} × Kinect σ(z)"),
            &trials(random_seeds, &boxes(4), &sensor, &config),
        );
    }
}

fn header(title: &str) {
    println!();
    println!("| {title} | MAP graph correct | median position error | median iterations | converged | median time |");
    println!("|---|---:|---:|---:|---:|---:|");
}

fn print_row(name: &str, trials: &[Trial]) {
    let median = |mut v: Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v.get(v.len() / 2).copied().unwrap_or(f64::NAN)
    };
    let correct = trials.iter().filter(|t| t.correct).count();
    let error = median(trials.iter().filter_map(|t| t.position_error).collect());
    let iterations = median(trials.iter().map(|t| t.iterations as f64).collect());
    let converged = trials.iter().filter(|t| t.converged).count();
    let time = median(trials.iter().map(|t| t.seconds).collect());
    println!(
        "| {name} | {correct}/{} | {:.1} mm | {iterations} | {converged}/{} | {:.0} ms |",
        trials.len(),
        error * 1000.0,
        trials.len(),
        time * 1000.0
    );
}
