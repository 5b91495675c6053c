//! The evaluation harness: simulate a Kinect observation of a known scene, run the filter,
//! and compare its MAP estimate with the truth (graph class, position error under the best
//! matching of interchangeable objects, iterations, time). Tests run it on a few seeds;
//! `cargo run --release --example evaluate_filter` prints the full tables.

use super::hypotheses::{KnownObject, Parent, Structure};
use super::model::{FilterConfig, Model, ModelError};
use super::Belief;
use crate::geometry::GeometryDb;
use crate::render::Renderer;
use crate::scene::{NodeKind, Relation, SceneGraph};
use crate::sensor::{Camera, KinectNoise};
use serde::Serialize;
use std::time::Instant;

/// The outcome of one estimate against the truth.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Trial {
    /// Whether the MAP graph class is the true one.
    pub correct: bool,
    /// The MAP class's probability.
    pub map_probability: f64,
    /// The median over objects of the position error (metres), objects of one geometry
    /// matched to minimize the total; `None` when the graph is wrong.
    pub position_error: Option<f64>,
    /// Iterations run.
    pub iterations: usize,
    /// Whether the convergence test held at the end.
    pub converged: bool,
    /// Wall-clock seconds of the whole estimate.
    pub seconds: f64,
}

/// The known objects of a scene, in name order (held ones marked held).
pub fn known_objects(scene: &SceneGraph) -> Vec<KnownObject> {
    scene
        .objects()
        .filter_map(|id| {
            let NodeKind::Object { geometry, .. } = &scene.node(id).kind else {
                return None;
            };
            let held_by = match scene.parent(id) {
                Some((parent, Relation::Has)) => Some(scene.name(parent).to_string()),
                _ => None,
            };
            Some(KnownObject {
                name: scene.name(id).to_string(),
                geometry: geometry.clone(),
                optional: false,
                held_by,
            })
        })
        .collect()
}

/// The structure of a scene over `objects` (absent where the scene lacks an object).
pub fn structure_of(scene: &SceneGraph, objects: &[KnownObject], robots: &[String]) -> Structure {
    let index = |name: &str| objects.iter().position(|o| o.name == name);
    Structure {
        parents: objects
            .iter()
            .map(|object| {
                let Some(id) = scene.find(&object.name) else {
                    return Parent::Absent;
                };
                match scene.parent(id) {
                    Some((parent, relation))
                        if parent == scene.table() && relation == Relation::On =>
                    {
                        Parent::Table
                    }
                    Some((parent, Relation::On)) => {
                        index(scene.name(parent)).map_or(Parent::Absent, Parent::On)
                    }
                    Some((parent, Relation::In)) => {
                        index(scene.name(parent)).map_or(Parent::Absent, Parent::In)
                    }
                    Some((parent, Relation::Has)) => robots
                        .iter()
                        .position(|r| r == scene.name(parent))
                        .map_or(Parent::Absent, Parent::Held),
                    None => Parent::Absent,
                }
            })
            .collect(),
    }
}

/// What `sensor` reports of `truth` (noise drawn from `seed`), downsampled to the working
/// resolution: a simulated observation.
pub fn simulated_observation(
    truth: &SceneGraph,
    database: &GeometryDb,
    camera: &Camera,
    sensor: &KinectNoise,
    seed: u64,
    downsample: u32,
) -> Result<crate::sensor::DepthImage, ModelError> {
    let table = truth
        .geometry_name(truth.table())
        .unwrap_or("table-top")
        .to_string();
    let full =
        Renderer::new(*camera, database, &table).map_err(|_| ModelError::UnknownTable(table))?;
    Ok(sensor
        .apply(&full.render_scene(truth, database), camera, seed)
        .downsampled(downsample))
}

/// The filter's model of `objects` on the table `table`, rendering at `config`'s working
/// resolution for `camera`.
pub fn working_model(
    objects: Vec<KnownObject>,
    robots: Vec<String>,
    database: &GeometryDb,
    table: &str,
    camera: &Camera,
    config: &FilterConfig,
) -> Result<Model, ModelError> {
    let working = Renderer::new(camera.downsampled(config.downsample), database, table)
        .map_err(|_| ModelError::UnknownTable(table.to_string()))?;
    Model::new(objects, robots, database, table, working, config.validity)
}

/// Simulates an observation of `truth` through `sensor` (noise drawn from `seed`), estimates
/// the scene with `config`, and scores the estimate.
pub fn trial(
    truth: &SceneGraph,
    database: &GeometryDb,
    camera: &Camera,
    sensor: &KinectNoise,
    config: &FilterConfig,
    seed: u64,
) -> Result<Trial, ModelError> {
    let table = truth
        .geometry_name(truth.table())
        .unwrap_or("table-top")
        .to_string();
    let full = Renderer::new(*camera, database, &table)
        .map_err(|_| ModelError::UnknownTable(table.clone()))?;
    let observation = sensor
        .apply(&full.render_scene(truth, database), camera, seed)
        .downsampled(config.downsample);
    let working = Renderer::new(camera.downsampled(config.downsample), database, &table)
        .map_err(|_| ModelError::UnknownTable(table.clone()))?;
    let objects = known_objects(truth);
    let robots: Vec<String> = truth.robots().map(|r| truth.name(r).to_string()).collect();
    let model = Model::new(
        objects.clone(),
        robots.clone(),
        database,
        &table,
        working,
        config.validity,
    )?;
    let start = Instant::now();
    let config = FilterConfig {
        seed,
        ..config.clone()
    };
    let mut belief = Belief::new(model, config, observation).map_err(|_| ModelError::NoObjects)?;
    let estimate = belief.run(|_| {});
    let seconds = start.elapsed().as_secs_f64();
    let true_class = structure_of(truth, &objects, &robots).class_key(&objects);
    let correct = estimate.map_class() == true_class;
    let position_error = correct.then(|| {
        let truth_world: Vec<Option<[f64; 3]>> = objects
            .iter()
            .map(|o| {
                let id = truth.find(&o.name)?;
                if truth.is_held(id) {
                    return None;
                }
                let t = truth.world_pose(id, database)?.translation.vector;
                Some([t.x, t.y, t.z])
            })
            .collect();
        let estimated: Vec<Option<[f64; 3]>> = estimate
            .objects
            .iter()
            .zip(&estimate.structure.parents)
            .map(|(o, p)| {
                matches!(p, Parent::Table | Parent::On(_) | Parent::In(_)).then_some(o.world)
            })
            .collect();
        median_matched_error(&objects, &truth_world, &estimated)
    });
    Ok(Trial {
        correct,
        map_probability: estimate.map_probability(),
        position_error,
        iterations: belief.history().len() - 1,
        converged: estimate.converged,
        seconds,
    })
}

/// The median per-object error under the matching of same-geometry objects (by permutation
/// within each geometry; scenes are small) that minimizes the total error.
fn median_matched_error(
    objects: &[KnownObject],
    truth: &[Option<[f64; 3]>],
    estimated: &[Option<[f64; 3]>],
) -> f64 {
    let distance = |a: [f64; 3], b: [f64; 3]| {
        ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
    };
    let mut errors = Vec::new();
    let mut geometries: Vec<&str> = objects.iter().map(|o| o.geometry.as_str()).collect();
    geometries.sort();
    geometries.dedup();
    for geometry in geometries {
        let members: Vec<usize> = (0..objects.len())
            .filter(|i| objects[*i].geometry == geometry)
            .collect();
        let truths: Vec<[f64; 3]> = members.iter().filter_map(|i| truth[*i]).collect();
        let guesses: Vec<[f64; 3]> = members.iter().filter_map(|i| estimated[*i]).collect();
        let mut best: Option<(f64, Vec<f64>)> = None;
        permutations(guesses.len(), &mut |order| {
            let pairs: Vec<f64> = truths
                .iter()
                .zip(order)
                .map(|(t, g)| distance(*t, guesses[*g]))
                .collect();
            let total: f64 = pairs.iter().sum();
            if best.as_ref().is_none_or(|(b, _)| total < *b) {
                best = Some((total, pairs));
            }
        });
        errors.extend(best.map(|(_, pairs)| pairs).unwrap_or_default());
    }
    errors.sort_by(f64::total_cmp);
    errors.get(errors.len() / 2).copied().unwrap_or(0.0)
}

fn permutations(n: usize, visit: &mut impl FnMut(&[usize])) {
    fn recurse(order: &mut Vec<usize>, used: &mut Vec<bool>, visit: &mut impl FnMut(&[usize])) {
        if order.len() == used.len() {
            visit(order);
            return;
        }
        for i in 0..used.len() {
            if !used[i] {
                used[i] = true;
                order.push(i);
                recurse(order, used, visit);
                order.pop();
                used[i] = false;
            }
        }
    }
    recurse(&mut Vec::new(), &mut vec![false; n], visit);
}
