//! Depth rendering, the Kinect model and the likelihood, held to geometry: exact depths, parry3d
//! ray casts, PNG round trips, the noise formula, and the true scene outscoring perturbed ones.

mod common;

use apf::filter::{Likelihood, LikelihoodModel};
use apf::geometry::GeometryDb;
use apf::geometry::ShapeKind;
use apf::render::{Placed, Renderer};
use apf::scene::random::RandomScene;
use apf::scene::{Pose2, Relation, SceneGraph};
use apf::sensor::{Camera, DepthImage, Intrinsics, KinectNoise};
use common::problem_scene;
use nalgebra::{Point3, Vector3};
use parry3d::query::Ray;
use parry3d::shape::{SharedShape, TriMesh};
use rand::rngs::ChaCha8Rng;
use rand::{RngExt, SeedableRng};

fn database() -> GeometryDb {
    GeometryDb::bundled()
}

/// The depth along the optical axis at which pixel `(u, v)`'s ray meets the plane `z = height`.
fn plane_depth(camera: &Camera, u: f64, v: f64, height: f64) -> f64 {
    let i = &camera.intrinsics;
    let direction = camera.pose.rotation * Vector3::new((u - i.cx) / i.fx, (v - i.cy) / i.fy, 1.0);
    (height - camera.centre().z) / direction.z
}

#[test]
fn a_box_renders_the_depth_geometry_predicts_at_its_centre() {
    let database = database();
    for (camera, x, y) in [
        (Camera::kinect_pr2(), 0.0, 0.0),
        (Camera::kinect_pr2(), 0.13, -0.07),
        (Camera::kinect_pr2().downsampled(4), -0.1, 0.12),
    ] {
        let renderer = Renderer::new(camera, &database, "table-top").expect("known table");
        let mut scene = SceneGraph::new("table", "table-top");
        let table = scene.table();
        scene
            .add_object(
                "block1",
                "block-6cm",
                table,
                Relation::On,
                Pose2::new(x, y, 0.3),
            )
            .expect("fresh");
        let image = renderer.render_scene(&scene, &database);
        let (u, v, _) = camera.project(&Point3::new(x, y, 0.06)).expect("visible");
        let (u, v) = (u.round(), v.round());
        let rendered = image
            .get(u as u32, v as u32)
            .expect("the block covers its centre pixel") as f64;
        let expected = plane_depth(&camera, u, v, 0.06);
        assert!(
            (rendered - expected).abs() < 1e-4,
            "at ({u}, {v}): rendered {rendered}, geometry {expected}"
        );
        // The table beside it, too.
        let (u, v, _) = camera
            .project(&Point3::new(x + 0.15, y, 0.0))
            .expect("visible");
        let (u, v) = (u.round(), v.round());
        let table_depth = image.get(u as u32, v as u32).expect("table") as f64;
        assert!((table_depth - plane_depth(&camera, u, v, 0.0)).abs() < 1e-4);
    }
}

/// Per pixel: the nearest hit of the pixel's ray over every convex part of the table and the
/// placed objects, as (depth along the optical axis, part number).
fn ray_cast(
    scene: &SceneGraph,
    database: &GeometryDb,
    camera: &Camera,
) -> Vec<Option<(f64, usize)>> {
    let mut parts = Vec::new();
    let table = database.get("table-top").expect("bundled");
    let table_pose = nalgebra::Isometry3::translation(0.0, 0.0, -table.size.z);
    for part in &table.parts {
        parts.push((table_pose.cast::<f32>() * part.offset, part.shape.clone()));
    }
    for id in scene.objects().filter(|id| !scene.is_held(*id)) {
        let geometry = database
            .get(scene.geometry_name(id).expect("object"))
            .expect("known");
        let pose = scene.world_pose(id, database).expect("known").cast::<f32>();
        if geometry.kind == ShapeKind::Mesh {
            // parry casts rays on a convex polyhedron by GJK, which is only accurate to a
            // fraction of a millimetre at grazing angles; its triangle mesh cast is exact.
            let vertices = geometry
                .mesh
                .vertices
                .iter()
                .map(|v| v.cast::<f32>())
                .collect();
            let mesh =
                TriMesh::new(vertices, geometry.mesh.triangles.clone()).expect("a valid mesh");
            parts.push((pose, SharedShape::new(mesh)));
        } else {
            for part in &geometry.parts {
                parts.push((pose * part.offset, part.shape.clone()));
            }
        }
    }
    let i = camera.intrinsics;
    let origin = camera.centre().cast::<f32>();
    let mut hits = Vec::with_capacity(i.pixels());
    for v in 0..i.height {
        for u in 0..i.width {
            let optical = Vector3::new((u as f64 - i.cx) / i.fx, (v as f64 - i.cy) / i.fy, 1.0);
            let direction = (camera.pose.rotation * optical).cast::<f32>();
            let ray = Ray::new(origin, direction);
            let mut best: Option<(f64, usize)> = None;
            for (index, (pose, shape)) in parts.iter().enumerate() {
                // With direction's optical z = 1, time of impact is depth along the axis.
                if let Some(toi) = shape.cast_ray(pose, &ray, 100.0, true) {
                    if best.is_none_or(|(d, _)| (toi as f64) < d) {
                        best = Some((toi as f64, index));
                    }
                }
            }
            hits.push(best);
        }
    }
    hits
}

#[test]
fn the_rasterizer_agrees_with_parry_ray_casting_on_random_scenes() {
    let database = database();
    let camera = Camera::kinect_pr2().downsampled(2);
    let renderer = Renderer::new(camera, &database, "table-top").expect("known table");
    let (width, height) = (
        camera.intrinsics.width as usize,
        camera.intrinsics.height as usize,
    );
    let mut compared = 0usize;
    for seed in 0..6u64 {
        let scene = RandomScene {
            objects: 5,
            hold_probability: 0.0,
            ..RandomScene::default()
        }
        .draw(&database, &mut ChaCha8Rng::seed_from_u64(seed));
        let rendered = renderer.render_scene(&scene, &database);
        let cast = ray_cast(&scene, &database, &camera);
        for v in 1..height - 1 {
            for u in 1..width - 1 {
                let Some((depth, part)) = cast[v * width + u] else {
                    assert!(
                        rendered.get(u as u32, v as u32).is_none(),
                        "seed {seed}: ({u}, {v}) drawn where no ray hits"
                    );
                    continue;
                };
                // Away from silhouettes: the whole 3 x 3 neighbourhood sees the same part.
                let interior = (v - 1..=v + 1).all(|y| {
                    (u - 1..=u + 1).all(|x| cast[y * width + x].map(|h| h.1) == Some(part))
                });
                if !interior {
                    continue;
                }
                let drawn = rendered
                    .get(u as u32, v as u32)
                    .expect("drawn where rays hit") as f64;
                assert!(
                    (drawn - depth).abs() < 5e-4,
                    "seed {seed}: ({u}, {v}) rendered {drawn}, ray cast {depth}"
                );
                compared += 1;
            }
        }
    }
    assert!(compared > 50_000, "compared {compared} pixels");
}

#[test]
fn png_round_trip_is_exact_to_the_millimetre() {
    let database = database();
    let camera = Camera::kinect_pr2();
    let renderer = Renderer::new(camera, &database, "table-top").expect("known table");
    let ideal = renderer.render_scene(
        &problem_scene("cluttered-tower-of-colgate").graph,
        &database,
    );
    let noisy = KinectNoise::default().apply(&ideal, &camera, 7);
    let path = std::env::temp_dir().join(format!("apf-roundtrip-{}.png", std::process::id()));
    noisy.write_png(&path).expect("writable");
    let back = DepthImage::read_png(&path, &camera).expect("reads back");
    let _ = std::fs::remove_file(&path);
    let millimetres = |image: &DepthImage| {
        image
            .data()
            .iter()
            .map(|d| (d * 1000.0).round() as u16)
            .collect::<Vec<_>>()
    };
    assert_eq!(millimetres(&back), millimetres(&noisy));
    assert!(back
        .data()
        .iter()
        .zip(noisy.data())
        .all(|(a, b)| (a - b).abs() <= 0.0005 + 1e-6));
    // Same seed, same image; another seed, another.
    assert_eq!(KinectNoise::default().apply(&ideal, &camera, 7), noisy);
    assert_ne!(KinectNoise::default().apply(&ideal, &camera, 8), noisy);
}

#[test]
fn the_noise_model_has_the_measured_sigma_at_one_and_two_metres() {
    let kinect = KinectNoise::default();
    let intrinsics = Intrinsics {
        width: 400,
        height: 250,
        fx: 525.0,
        fy: 525.0,
        cx: 199.5,
        cy: 124.5,
    };
    let camera = Camera::looking_at(
        intrinsics,
        Point3::new(0.0, 0.0, 3.0),
        Point3::new(0.0, 1.0, 3.0),
    )
    .expect("camera");
    for z in [1.0f32, 2.0] {
        let wall = DepthImage::from_metres(400, 250, vec![z; 100_000]).expect("depths");
        let noisy = kinect.apply(&wall, &camera, 42);
        let samples: Vec<f64> = noisy
            .data()
            .iter()
            .filter(|d| **d > 0.0)
            .map(|d| *d as f64)
            .collect();
        assert!(
            samples.len() > 99_000,
            "a flat wall keeps its readings: {}",
            samples.len()
        );
        let mean = samples.iter().sum::<f64>() / samples.len() as f64;
        let sigma =
            (samples.iter().map(|d| (d - mean).powi(2)).sum::<f64>() / samples.len() as f64).sqrt();
        let expected = kinect.sigma(z as f64);
        assert!(
            (sigma / expected - 1.0).abs() < 0.10,
            "at {z} m: measured σ {sigma}, formula {expected}"
        );
        assert!(
            (mean - z as f64).abs() < expected / 5.0,
            "unbiased at {z} m: mean {mean}"
        );
    }
    // Outside the working range, no readings.
    let near = DepthImage::from_metres(10, 10, vec![0.3; 100]).expect("depths");
    assert_eq!(kinect.apply(&near, &camera, 1).valid_count(), 0);
}

/// The hypotheses a filter might weigh against the truth: a block moved 1 cm, a relation
/// changed, an object missing.
fn perturbations(
    truth: &SceneGraph,
    database: &GeometryDb,
    count: usize,
    rng: &mut ChaCha8Rng,
) -> Vec<SceneGraph> {
    let objects: Vec<_> = truth.objects().collect();
    let mut out = Vec::new();
    while out.len() < count {
        let mut scene = truth.clone();
        let victim = objects[rng.random_range(0..objects.len())];
        match out.len() % 5 {
            0..=2 => {
                let angle = rng.random_range(0.0..std::f64::consts::TAU);
                let mut pose = scene.pose(victim).expect("object");
                pose.x += 0.01 * angle.cos();
                pose.y += 0.01 * angle.sin();
                scene.set_pose(victim, pose).expect("object");
            }
            3 => {
                // Another parent: the table under its current place, or the top of another
                // object with a free top.
                let world = scene
                    .world_pose(victim, database)
                    .expect("known")
                    .translation
                    .vector;
                let parent = scene.parent(victim).expect("placed").0;
                let others: Vec<_> = scene
                    .objects()
                    .filter(|o| *o != victim && scene.is_clear(*o) && !scene.is_below(*o, victim))
                    .collect();
                let moved = if parent != scene.table() {
                    scene.move_to(
                        victim,
                        scene.table(),
                        Relation::On,
                        Pose2::new(world.x + 0.08, world.y, 0.0),
                    )
                } else if let Some(&other) = others.first() {
                    scene.move_to(victim, other, Relation::On, Pose2::default())
                } else {
                    continue;
                };
                if moved.is_err() {
                    continue;
                }
            }
            _ => {
                if scene.remove(victim).is_err() {
                    continue;
                }
            }
        }
        out.push(scene);
    }
    out
}

#[test]
fn the_likelihood_ranks_the_true_scene_above_perturbed_ones() {
    let database = database();
    let camera = Camera::kinect_pr2();
    let working = camera.downsampled(2);
    let renderer = Renderer::new(working, &database, "table-top").expect("known table");
    let full = Renderer::new(camera, &database, "table-top").expect("known table");
    for name in [
        "cluttered-tower-of-colgate",
        "three-stacked",
        "two-blocks-touching",
    ] {
        let truth = problem_scene(name).graph;
        let observation = KinectNoise::default()
            .apply(&full.render_scene(&truth, &database), &camera, 11)
            .downsampled(2);
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let others = perturbations(&truth, &database, 100, &mut rng);
        for model in [
            LikelihoodModel::robust(),
            LikelihoodModel::sliding_window_ssd(),
        ] {
            let likelihood =
                Likelihood::new(model, observation.clone(), &renderer).expect("sizes agree");
            let hypotheses: Vec<Vec<Placed>> = std::iter::once(&truth)
                .chain(&others)
                .map(|s| renderer.placements(s, &database))
                .collect();
            let scores = likelihood.score_many(&renderer, &hypotheses);
            for (index, score) in scores.iter().enumerate().skip(1) {
                assert!(
                    scores[0] > *score,
                    "{name}, {model:?}: perturbation {index} scores {score} ≥ truth {}",
                    scores[0]
                );
            }
            // The region-of-interest score is the whole image's.
            let whole = likelihood.score_image(&renderer.render_scene(&truth, &database));
            assert!(
                (whole - scores[0]).abs() < 1e-3 * whole.abs().max(1.0),
                "{whole} vs {}",
                scores[0]
            );
        }
    }
}

/// Objects drawn over a rendering of the others (`render_over`, as the polish steps one object)
/// give the whole scene's image pixel for pixel, and `score_over` its score, for every object
/// of random scenes, under both measurement models — and again after the layer moved once.
#[test]
fn objects_drawn_over_the_others_are_the_whole_scene() {
    let database = database();
    let camera = Camera::kinect_pr2().downsampled(4);
    let renderer = Renderer::new(camera, &database, "table-top").expect("known table");
    for seed in 0..12u64 {
        let truth = RandomScene {
            objects: 2 + seed as usize % 5,
            ..RandomScene::default()
        }
        .draw(&database, &mut ChaCha8Rng::seed_from_u64(seed));
        let observation =
            KinectNoise::default().apply(&renderer.render_scene(&truth, &database), &camera, seed);
        let placements = renderer.placements(&truth, &database);
        for model in [
            LikelihoodModel::robust(),
            LikelihoodModel::sliding_window_ssd(),
        ] {
            let likelihood =
                Likelihood::new(model, observation.clone(), &renderer).expect("sizes agree");
            for moving in 0..placements.len() {
                let others: Vec<Placed> = placements
                    .iter()
                    .enumerate()
                    .filter(|(k, _)| *k != moving)
                    .map(|(_, p)| *p)
                    .collect();
                let mut base = renderer.workspace();
                renderer.render(&others, &mut base);
                let base_score = likelihood.score(&base);
                let mut layer = base.layer();
                let mut shifted = placements[moving];
                for step in [0.0f32, 0.01] {
                    shifted.pose.translation.vector.x += step;
                    renderer.render_over(&base, &[shifted], &mut layer);
                    let mut whole = renderer.workspace();
                    let mut all = others.clone();
                    all.push(shifted);
                    renderer.render(&all, &mut whole);
                    assert_eq!(layer.depth().data(), whole.depth().data(), "scene {seed}");
                    let (over, full) = (
                        likelihood.score_over(&base, base_score, &layer),
                        likelihood.score(&whole),
                    );
                    assert!(
                        (over - full).abs() < 1e-3 * full.abs().max(1.0),
                        "{over} vs {full}"
                    );
                }
            }
        }
    }
}
