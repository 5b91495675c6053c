//! The filter's speed: one iteration for the three-stacked scene (3 objects, 8 graph classes)
//! at 160 × 120 with 100 particles per graph, a whole estimate from a fresh belief, and whole
//! factored estimates of cluttered scenes of 6 and 10 objects from the evaluation's generator.
//!
//! `cargo bench --bench filter`; figures in the README's performance section.

use apf::eval::clutter::ClutterScene;
use apf::eval::filter::estimation_setup;
use apf::filter::{Belief, FactoredBelief, FilterConfig, Model};
use apf::geometry::GeometryDb;
use apf::scene::read_scene;
use apf::sensor::{Camera, DepthImage, KinectNoise};
use criterion::{criterion_group, criterion_main, Criterion};
use rand::SeedableRng;
use std::hint::black_box;

fn setup() -> (Model, FilterConfig, DepthImage) {
    let database = GeometryDb::bundled();
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/problems/three-stacked.pddl"
    ))
    .expect("readable");
    let scene =
        read_scene(&apf::pddl::parse_problem(&text).expect("parses"), &database).expect("a scene");
    let camera = Camera::kinect_pr2();
    let config = FilterConfig::default();
    let (model, observation) = estimation_setup(
        &scene.graph,
        &database,
        &camera,
        &KinectNoise::default(),
        &config,
        1,
    )
    .expect("renders");
    (model, config, observation)
}

fn filter(c: &mut Criterion) {
    let (model, config, observation) = setup();
    let mut group = c.benchmark_group("filter, three-stacked, 160x120, 100 particles per graph");
    for threads in [1, 2] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .expect("a pool");
        let mut belief =
            Belief::new(model.clone(), config.clone(), observation.clone()).expect("belief");
        group.bench_function(format!("one iteration, {threads} thread(s)"), |b| {
            b.iter(|| pool.install(|| black_box(belief.iterate())))
        });
        group.bench_function(format!("whole estimate, {threads} thread(s)"), |b| {
            b.iter(|| {
                pool.install(|| {
                    let mut belief =
                        Belief::new(model.clone(), config.clone(), observation.clone())
                            .expect("belief");
                    black_box(belief.run(|_| {}))
                })
            })
        });
    }
    group.finish();
}

fn factored(c: &mut Criterion) {
    let database = GeometryDb::bundled();
    let camera = Camera::kinect_pr2();
    let config = FilterConfig::default();
    let mut group = c.benchmark_group("factored estimate, cluttered scene, 160x120");
    for objects in [6, 10] {
        let mut rng = rand::rngs::ChaCha8Rng::seed_from_u64(objects as u64);
        let truth = ClutterScene {
            objects,
            ..ClutterScene::default()
        }
        .draw(&database, &camera, &mut rng);
        let (model, observation) = estimation_setup(
            &truth,
            &database,
            &camera,
            &KinectNoise::default(),
            &config,
            1,
        )
        .expect("renders");
        group.bench_function(format!("{objects} objects"), |b| {
            b.iter(|| {
                let mut belief =
                    FactoredBelief::new(model.clone(), config.clone(), observation.clone())
                        .expect("belief");
                black_box(belief.run(|_| {}))
            })
        });
    }
    group.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(10).measurement_time(std::time::Duration::from_secs(4)).warm_up_time(std::time::Duration::from_millis(500));
    targets = filter, factored
}
criterion_main!(benches);
