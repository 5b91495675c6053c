//! The axiomatic particle filter on simulated Kinect observations: the paper's scenes, random
//! box scenes, the hidden-or-absent ambiguity and its resolution by acting, and bad input.
//! (The full tables: `cargo run --release --example evaluate_filter`.)

mod common;

use apf::eval::filter::trial;
use apf::filter::known_objects;
use apf::filter::polish::polish;
use apf::filter::{
    structure_of, Action, Belief, FilterConfig, KnownObject, Likelihood, Model, Particle,
};
use apf::geometry::GeometryDb;
use apf::render::Renderer;
use apf::scene::random::RandomScene;
use apf::scene::{Pose2, Relation, SceneGraph};
use apf::sensor::{Camera, KinectNoise};
use common::{kinect_setup, problem_scene};
use rand::SeedableRng;

fn median(mut values: Vec<f64>) -> f64 {
    values.sort_by(f64::total_cmp);
    values[values.len() / 2]
}

#[test]
fn the_papers_scenes_are_estimated_correctly() {
    let database = GeometryDb::bundled();
    let camera = Camera::kinect_pr2();
    let config = FilterConfig::default();
    for name in [
        "two-blocks-separated",
        "two-blocks-stacked",
        "two-blocks-touching",
        "three-stacked",
        "cluttered-tower-of-colgate",
        "block-in-bowl",
    ] {
        let truth = problem_scene(name).graph;
        let trials: Vec<_> = (0..3)
            .map(|seed| {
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
        for (seed, t) in trials.iter().enumerate() {
            assert!(t.correct, "{name}, seed {seed}: wrong MAP graph ({t:?})");
        }
        // The bottom of a stack is seen only at its edges: one seed of three may end with it
        // centimetres off, a poor fit the verdict says (and the reported probability owns).
        let converged = trials.iter().filter(|t| t.converged).count();
        assert!(
            converged >= 2,
            "{name}: {converged} of 3 converged ({trials:?})"
        );
        let error = median(trials.iter().filter_map(|t| t.median_error()).collect());
        assert!(error <= 0.01, "{name}: median position error {error} m");
        // Iterations are summed over the factored belief's group beliefs (one group per
        // object when they stand apart): at most 20 per object (the bowl settles slowest).
        let iterations = median(
            trials
                .iter()
                .map(|t| t.iterations as f64 / t.objects as f64)
                .collect(),
        );
        assert!(
            iterations <= 20.0,
            "{name}: median {iterations} iterations per object"
        );
    }
}

#[test]
fn random_box_scenes_are_mostly_estimated_correctly() {
    let database = GeometryDb::bundled();
    let camera = Camera::kinect_pr2();
    let config = FilterConfig::default();
    let mut correct = 0;
    let mut total = 0;
    for objects in [3, 4] {
        for seed in 0..5 {
            let truth = RandomScene {
                objects,
                geometries: vec!["block-6cm".into(), "colgate-box".into()],
                random_yaw: false,
                hold_probability: 0.0,
                ..RandomScene::default()
            }
            .draw(&database, &mut rand::rngs::ChaCha8Rng::seed_from_u64(seed));
            let t = trial(
                &truth,
                &database,
                &camera,
                &KinectNoise::default(),
                &config,
                seed,
            )
            .expect("runs");
            correct += t.correct as usize;
            total += 1;
        }
    }
    assert!(correct * 10 >= total * 9, "{correct}/{total} correct");
}

/// A cereal box standing in front of where a block may be: from the head camera, a block
/// behind it is wholly hidden.
fn hidden_scene(block_present: bool) -> SceneGraph {
    let mut scene = SceneGraph::new("table", "table-top");
    scene.add_robot("pr2").expect("fresh");
    let table = scene.table();
    scene
        .add_object(
            "cereal",
            "cereal-box",
            table,
            Relation::On,
            Pose2::new(0.0, 0.0, 0.0),
        )
        .expect("fresh");
    if block_present {
        scene
            .add_object(
                "block1",
                "block-6cm",
                table,
                Relation::On,
                Pose2::new(0.01, 0.12, 0.0),
            )
            .expect("fresh");
    }
    scene
}

#[test]
fn a_hidden_or_absent_object_keeps_both_readings_until_an_action_reveals_it() {
    let database = GeometryDb::bundled();
    let camera = Camera::kinect_pr2();
    let config = FilterConfig {
        seed: 3,
        ..FilterConfig::default()
    };
    let full = Renderer::new(camera, &database, "table-top").expect("renderer");
    for block_present in [true, false] {
        let truth = hidden_scene(block_present);
        let observe = |scene: &SceneGraph, seed: u64| {
            KinectNoise::default()
                .apply(&full.render_scene(scene, &database), &camera, seed)
                .downsampled(config.downsample)
        };
        let objects = vec![
            KnownObject::from_spec("cereal", &database).expect("known"),
            KnownObject {
                optional: true,
                ..KnownObject::from_spec("block1", &database).expect("known")
            },
        ];
        let working = Renderer::new(
            camera.downsampled(config.downsample),
            &database,
            "table-top",
        )
        .expect("renderer");
        let model = Model::new(
            objects,
            vec!["pr2".into()],
            &database,
            "table-top",
            working,
            config.validity,
        )
        .expect("model");
        let mut belief = Belief::new(model, config.clone(), observe(&truth, 1)).expect("belief");
        // A run: the iterations, then the graph moves from the MAP, where a hidden reading as
        // good as the absent one enters the belief (`filter::refine`).
        let estimate = belief.run(|_| {});
        let probability = |class: &str| {
            estimate
                .posterior
                .iter()
                .find(|g| g.class == class)
                .map_or(0.0, |g| g.probability)
        };
        let hidden = "table: block-6cm[]; table: cereal-box[] | absent: ";
        let absent = "table: cereal-box[] | absent: block-6cm";
        assert!(
            // Hidden is the smaller share: of where a block could stand, little is out of sight.
            probability(hidden) > 0.01 && probability(absent) > 0.01,
            "both readings keep real mass: {:?}",
            estimate.posterior
        );

        // The robot lifts the cereal box; what was behind it is in view.
        belief.predict(
            &Action::Pick {
                robot: 0,
                object: 0,
            },
            0.0,
        );
        let mut after = truth.clone();
        let cereal = after.find("cereal").expect("named");
        let robot = after.find("pr2").expect("named");
        after
            .move_to(cereal, robot, Relation::Has, Pose2::default())
            .expect("a move");
        belief.observe(observe(&after, 2)).expect("same camera");
        let estimate = belief.run(|_| {});
        let expected = if block_present {
            "hand 0: cereal-box[]; table: block-6cm[] | absent: "
        } else {
            "hand 0: cereal-box[] | absent: block-6cm"
        };
        assert_eq!(estimate.map_class(), expected, "{:?}", estimate.posterior);
        assert!(estimate.map_probability() > 0.9, "{:?}", estimate.posterior);
    }
}

#[test]
fn known_objects_of_a_scene_are_its_objects() {
    let scene = problem_scene("block-in-bowl").graph;
    let objects = known_objects(&scene);
    assert_eq!(
        objects
            .iter()
            .map(|o| o.geometry.as_str())
            .collect::<Vec<_>>(),
        ["block-6cm", "bowl-16cm"]
    );
}

#[test]
fn past_the_enumeration_budget_graphs_are_sampled_by_mcmc_and_measured_once() {
    let database = GeometryDb::bundled();
    let truth = RandomScene {
        objects: 7,
        geometries: vec!["block-6cm".into(), "colgate-box".into()],
        random_yaw: false,
        hold_probability: 0.0,
        ..RandomScene::default()
    }
    .draw(&database, &mut rand::rngs::ChaCha8Rng::seed_from_u64(4));
    let config = FilterConfig {
        particles_per_graph: 20,
        sampled_graphs: 12,
        ..FilterConfig::default()
    };
    let (model, observation) = kinect_setup(&truth, &config, 4);
    let mut belief = Belief::new(model, config, observation).expect("belief");
    assert!(
        belief.is_sampled(),
        "7 objects exceed the enumeration budget"
    );
    let first: Vec<String> = belief
        .graphs()
        .iter()
        .map(|g| g.class.to_string())
        .collect();
    let estimate = belief.run(|_| {});
    assert!(
        belief.history().len() > 12,
        "sampled graphs run at least 12 iterations"
    );
    let last: Vec<String> = belief
        .graphs()
        .iter()
        .map(|g| g.class.to_string())
        .collect();
    assert_ne!(first, last, "MCMC replaced weak graphs with proposals");
    assert!(estimate
        .structure
        .is_plausible(&belief.model().objects, &database));
    // MCMC measures only its proposals: every incumbent's stored likelihood must be what
    // scoring it afresh gives, or resampling weighs stale numbers.
    for _ in 0..3 {
        belief.iterate();
        for graph in belief.graphs() {
            let mut fresh = graph.particles.clone();
            apf::filter::refine::score_particles(
                belief.model(),
                belief.likelihood(),
                &graph.structure,
                &mut fresh,
            );
            for (kept, scored) in graph.particles.iter().zip(&fresh) {
                assert_eq!(
                    kept.log_likelihood, scored.log_likelihood,
                    "{}",
                    graph.class
                );
            }
        }
    }
}

/// A box under a can the image pins: the box read a few centimetres off, the can where it
/// stands. Stepping the box with its load moves the can off its pixels; the polish must also
/// step the box alone, the can held where it stands, and climb to the truth.
#[test]
fn the_polish_slides_a_support_out_from_under_what_it_carries() {
    let config = FilterConfig::default();
    let mut truth = SceneGraph::new("table", "table-top");
    truth.add_robot("pr2").expect("fresh");
    let table = truth.table();
    let base = truth
        .add_object(
            "colgate1",
            "colgate-box",
            table,
            Relation::On,
            Pose2::new(0.02, -0.05, 0.0),
        )
        .expect("fresh");
    truth
        .add_object(
            "can1",
            "can-330ml",
            base,
            Relation::On,
            Pose2::new(-0.04, 0.0, 0.0),
        )
        .expect("fresh");
    let (model, observation) = kinect_setup(&truth, &config, 7);
    let likelihood =
        Likelihood::new(config.likelihood, observation, &model.renderer).expect("likelihood");
    let structure = structure_of(&truth, &model.objects, &model.robots);
    let index = |name: &str| {
        model
            .objects
            .iter()
            .position(|o| o.name == name)
            .expect("known")
    };
    let (colgate, can) = (index("colgate1"), index("can1"));
    let mut poses = vec![Pose2::default(); model.objects.len()];
    poses[colgate] = Pose2::new(0.02 + 0.025, -0.05, 0.0);
    poses[can] = Pose2::new(-0.04 - 0.025, 0.0, 0.0);
    let mut particle = Particle {
        poses,
        log_likelihood: f64::NEG_INFINITY,
    };
    polish(&model, &likelihood, &structure, &mut particle, true);
    let box_error = (particle.poses[colgate].x - 0.02).hypot(particle.poses[colgate].y + 0.05);
    assert!(
        box_error < 0.004,
        "the box ends {box_error} m from where it stands ({:?})",
        particle.poses
    );
}
