//! The filter's evaluation tables: every scene in `problems/` over many seeds, and random
//! scenes of 3–5 boxes by object count and noise.
//!
//! `cargo run --release --example evaluate_filter -- [SEEDS] [RANDOM_SEEDS]` (defaults 20, 50).

use apf::filter::evaluation::trial;
use apf::filter::FilterConfig;
use apf::geometry::GeometryDb;
use apf::scene::random::RandomScene;
use apf::scene::read_scene;
use apf::sensor::{Camera, KinectNoise};
use rand::SeedableRng;

fn main() {
    let mut args = std::env::args().skip(1);
    let seeds: u64 = args.next().and_then(|a| a.parse().ok()).unwrap_or(20);
    let random_seeds: u64 = args.next().and_then(|a| a.parse().ok()).unwrap_or(50);
    let database = GeometryDb::bundled();
    let camera = Camera::kinect_pr2();
    let config = FilterConfig::default();
    println!("| scene | MAP graph correct | median position error | median iterations | converged | median time |");
    println!("|---|---:|---:|---:|---:|---:|");
    let mut names: Vec<_> = std::fs::read_dir("problems")
        .expect("problems/")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e == "pddl"))
        .collect();
    names.sort();
    let scenes: Vec<_> = names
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
    for (name, truth) in &scenes {
        let trials: Vec<_> = (0..seeds)
            .map(|seed| {
                trial(
                    truth,
                    &database,
                    &camera,
                    &KinectNoise::default(),
                    &config,
                    seed,
                )
                .expect("runs")
            })
            .collect();
        print_row(name, &trials);
    }
    println!();
    println!("| scene, uniform start (the paper's) | MAP graph correct | median position error | median iterations | converged | median time |");
    println!("|---|---:|---:|---:|---:|---:|");
    let uniform = FilterConfig {
        initialization: apf::filter::Initialization::Uniform,
        ..config.clone()
    };
    for (name, truth) in &scenes {
        let trials: Vec<_> = (0..seeds)
            .map(|seed| {
                trial(
                    truth,
                    &database,
                    &camera,
                    &KinectNoise::default(),
                    &uniform,
                    seed,
                )
                .expect("runs")
            })
            .collect();
        print_row(name, &trials);
    }
    println!();
    println!("| random boxes | MAP graph correct | median position error | median iterations | converged | median time |");
    println!("|---|---:|---:|---:|---:|---:|");
    for objects in 3..=5 {
        let trials: Vec<_> = (0..random_seeds)
            .map(|seed| {
                let truth = RandomScene {
                    objects,
                    geometries: vec!["block-6cm".into(), "colgate-box".into()],
                    random_yaw: false,
                    hold_probability: 0.0,
                    ..RandomScene::default()
                }
                .draw(&database, &mut rand::rngs::ChaCha8Rng::seed_from_u64(seed));
                trial(
                    &truth,
                    &database,
                    &camera,
                    &KinectNoise::default(),
                    &config,
                    seed,
                )
                .expect("runs")
            })
            .collect();
        print_row(&format!("{objects} objects"), &trials);
    }
    println!();
    println!("| 4 random boxes, noise | MAP graph correct | median position error | median iterations | converged | median time |");
    println!("|---|---:|---:|---:|---:|---:|");
    for scale in [0.0, 1.0, 2.0, 4.0] {
        let sensor = KinectNoise {
            noise_scale: scale,
            ..KinectNoise::default()
        };
        let trials: Vec<_> = (0..random_seeds)
            .map(|seed| {
                let truth = RandomScene {
                    objects: 4,
                    geometries: vec!["block-6cm".into(), "colgate-box".into()],
                    random_yaw: false,
                    hold_probability: 0.0,
                    ..RandomScene::default()
                }
                .draw(&database, &mut rand::rngs::ChaCha8Rng::seed_from_u64(seed));
                trial(&truth, &database, &camera, &sensor, &config, seed).expect("runs")
            })
            .collect();
        print_row(&format!("{scale} × Kinect σ(z)"), &trials);
    }
}

fn print_row(name: &str, trials: &[apf::filter::evaluation::Trial]) {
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
