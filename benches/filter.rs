//! The filter's speed: one iteration for the three-stacked scene (3 objects, 8 graph classes)
//! at 160 × 120 with 100 particles per graph, and a whole estimate from a fresh belief.
//!
//! `cargo bench --bench filter`; figures in the README's performance section.

use apf::filter::evaluation::{known_objects, simulated_observation, working_model};
use apf::filter::{Belief, FilterConfig, Model};
use apf::geometry::GeometryDb;
use apf::scene::read_scene;
use apf::sensor::{Camera, DepthImage, KinectNoise};
use criterion::{criterion_group, criterion_main, Criterion};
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
    let observation = simulated_observation(
        &scene.graph,
        &database,
        &camera,
        &KinectNoise::default(),
        1,
        config.downsample,
    )
    .expect("renders");
    let model = working_model(
        known_objects(&scene.graph),
        vec!["pr2".into()],
        &database,
        "table-top",
        &camera,
        &config,
    )
    .expect("model");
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

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(10).measurement_time(std::time::Duration::from_secs(4)).warm_up_time(std::time::Duration::from_millis(500));
    targets = filter
}
criterion_main!(benches);
