//! Rendering and scoring one 3-object hypothesis (the paper's three stacked objects) at three
//! working resolutions, on one thread and on every core, beside the memory-bandwidth bound of
//! writing and reading an image buffer of the same size.
//!
//! `cargo bench --bench render`; figures in the README's performance section.

use apf::filter::{Likelihood, LikelihoodModel};
use apf::geometry::GeometryDb;
use apf::render::{Placed, Renderer};
use apf::scene::read_scene;
use apf::sensor::{Camera, KinectNoise};
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use std::hint::black_box;

struct Setup {
    renderer: Renderer,
    likelihood: Likelihood,
    truth: Vec<Placed>,
    /// Hypotheses around the truth: each object shifted by up to ±1.5 cm.
    batch: Vec<Vec<Placed>>,
}

fn setup(factor: u32, model: LikelihoodModel) -> Setup {
    let database = GeometryDb::bundled();
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/problems/three-stacked.pddl"
    ))
    .expect("readable");
    let problem = apf::pddl::parse_problem(&text).expect("parses");
    let scene = read_scene(&problem, &database).expect("a scene");
    let camera = Camera::kinect_pr2();
    let full = Renderer::new(camera, &database, "table-top").expect("renderer");
    let observation = KinectNoise::default()
        .apply(&full.render_scene(&scene.graph, &database), &camera, 1)
        .downsampled(factor);
    let renderer =
        Renderer::new(camera.downsampled(factor), &database, "table-top").expect("renderer");
    let likelihood = Likelihood::new(model, observation, &renderer).expect("sizes agree");
    let truth = renderer.placements(&scene.graph, &database);
    let batch = (0..256)
        .map(|k| {
            truth
                .iter()
                .enumerate()
                .map(|(i, placed)| {
                    let phase = (k * 7 + i * 13) as f32;
                    let mut moved = *placed;
                    moved.pose.translation.vector.x += 0.015 * (phase * 0.37).sin();
                    moved.pose.translation.vector.y += 0.015 * (phase * 0.91).cos();
                    moved
                })
                .collect()
        })
        .collect();
    Setup {
        renderer,
        likelihood,
        truth,
        batch,
    }
}

const RESOLUTIONS: [(u32, &str); 3] = [(1, "640x480"), (2, "320x240"), (4, "160x120")];

fn one_hypothesis(c: &mut Criterion) {
    let mut group = c.benchmark_group("one hypothesis, one thread");
    group.throughput(Throughput::Elements(1));
    for (factor, label) in RESOLUTIONS {
        let setup = setup(factor, LikelihoodModel::robust());
        let mut workspace = setup.renderer.workspace();
        group.bench_function(BenchmarkId::new("render", label), |b| {
            b.iter(|| {
                setup
                    .renderer
                    .render(black_box(&setup.truth), &mut workspace)
            })
        });
        setup.renderer.render(&setup.truth, &mut workspace);
        group.bench_function(BenchmarkId::new("score robust", label), |b| {
            b.iter(|| black_box(setup.likelihood.score(&workspace)))
        });
        group.bench_function(BenchmarkId::new("render + score robust", label), |b| {
            b.iter(|| {
                setup
                    .renderer
                    .render(black_box(&setup.truth), &mut workspace);
                black_box(setup.likelihood.score(&workspace))
            })
        });
        let ssd = Likelihood::new(
            LikelihoodModel::sliding_window_ssd(),
            setup.likelihood.observation().clone(),
            &setup.renderer,
        )
        .expect("sizes agree");
        group.bench_function(BenchmarkId::new("render + score ssd", label), |b| {
            b.iter(|| {
                setup
                    .renderer
                    .render(black_box(&setup.truth), &mut workspace);
                black_box(ssd.score(&workspace))
            })
        });
        // The bound: write an image-sized f32 buffer and read it back against the observation.
        let observation = setup.likelihood.observation().data().to_vec();
        let mut buffer = vec![0.0f32; observation.len()];
        group.bench_function(
            BenchmarkId::new("bandwidth bound (write + read full image)", label),
            |b| {
                b.iter(|| {
                    buffer.copy_from_slice(setup.renderer.background().data());
                    // Sixteen partial sums, so the reduction vectorizes and the loop is bound by
                    // memory, not by the latency of one chain of additions.
                    let mut partial = [0.0f32; 16];
                    for (a, o) in buffer.chunks_exact(16).zip(observation.chunks_exact(16)) {
                        for k in 0..16 {
                            let d = a[k] - o[k];
                            partial[k] += d * d;
                        }
                    }
                    black_box(partial.iter().sum::<f32>())
                })
            },
        );
    }
    group.finish();
}

fn batches(c: &mut Criterion) {
    let mut group = c.benchmark_group("256 hypotheses, render + score robust");
    group.throughput(Throughput::Elements(256));
    for (factor, label) in RESOLUTIONS {
        let setup = setup(factor, LikelihoodModel::robust());
        for threads in [1, 2] {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .expect("a pool");
            group.bench_function(
                BenchmarkId::new(format!("{threads} thread(s)"), label),
                |b| {
                    b.iter(|| {
                        pool.install(|| {
                            black_box(setup.likelihood.score_many(&setup.renderer, &setup.batch))
                        })
                    })
                },
            );
        }
    }
    group.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(30).measurement_time(std::time::Duration::from_secs(2)).warm_up_time(std::time::Duration::from_millis(500));
    targets = one_hypothesis, batches
}
criterion_main!(benches);
