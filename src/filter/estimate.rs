//! Estimation: the posterior over graph classes, the MAP graph with its poses and their spread,
//! and the convergence test; the MAP state as a scene graph, ready to write as PDDL axioms.

use super::hypotheses::{Parent, Structure};
use super::model::Model;
use super::resample::normalized;
use super::GraphBelief;
use crate::scene::{Pose2, Relation, SceneGraph};
use serde::Serialize;

/// One graph class's share of the belief.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct GraphPosterior {
    /// The class key (the structure with identical objects interchangeable).
    pub class: String,
    /// Its posterior probability.
    pub probability: f64,
    /// Its log evidence: the log mean likelihood of its particles.
    pub log_evidence: f64,
    /// How many particles it holds.
    pub particles: usize,
}

/// One object of the MAP estimate.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ObjectEstimate {
    /// Its name.
    pub name: String,
    /// Its parent's name (`table`, an object, a robot), `None` when absent.
    pub parent: Option<String>,
    /// The relation to the parent.
    pub relation: Option<Relation>,
    /// The weighted mean pose in the parent's support frame.
    pub pose: Pose2,
    /// The mean world position of its base (metres).
    pub world: [f64; 3],
    /// The spread of its world position over the more likely half of the MAP graph's
    /// particles: √(var x + var y), metres.
    pub spread: f64,
}

/// The filter's answer.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Estimate {
    /// Every graph class, most probable first.
    pub posterior: Vec<GraphPosterior>,
    /// The MAP class's objects.
    pub objects: Vec<ObjectEstimate>,
    /// The MAP structure.
    #[serde(skip)]
    pub structure: Structure,
    /// The largest object spread (metres).
    pub spread: f64,
    /// Whether the convergence test holds.
    pub converged: bool,
}

impl Estimate {
    /// The MAP class's probability.
    pub fn map_probability(&self) -> f64 {
        self.posterior.first().map_or(0.0, |g| g.probability)
    }

    /// The MAP class key.
    pub fn map_class(&self) -> &str {
        self.posterior.first().map_or("", |g| g.class.as_str())
    }

    /// The MAP state as a scene graph: table `table`, the robots, the present objects at their
    /// mean poses.
    pub fn scene_graph(&self, model: &Model) -> SceneGraph {
        let mut scene = SceneGraph::new("table", &model.table_geometry);
        for robot in &model.robots {
            // Names are unique by construction of the model.
            let _ = scene.add_robot(robot);
        }
        for i in self.structure.order() {
            let object = &self.objects[i];
            let (parent, relation) = match self.structure.parents[i] {
                Parent::Table => (scene.table(), Relation::On),
                Parent::On(p) => match scene.find(&model.objects[p].name) {
                    Some(id) => (id, Relation::On),
                    None => continue,
                },
                Parent::In(p) => match scene.find(&model.objects[p].name) {
                    Some(id) => (id, Relation::In),
                    None => continue,
                },
                Parent::Held(r) => match scene.find(&model.robots[r]) {
                    Some(id) => (id, Relation::Has),
                    None => continue,
                },
                Parent::Absent => continue,
            };
            let _ = scene.add_object(
                &object.name,
                &model.objects[i].geometry,
                parent,
                relation,
                object.pose,
            );
        }
        scene
    }
}

/// The posterior over graphs: each graph's evidence divided by `temperature`, normalized (a
/// uniform prior over classes).
pub fn graph_masses(graphs: &[GraphBelief], temperature: f64) -> Vec<f64> {
    normalized(
        &graphs
            .iter()
            .map(|g| g.log_evidence / temperature.max(1e-9))
            .collect::<Vec<_>>(),
    )
}

/// The posterior over the graphs and the MAP estimate.
pub fn estimate(
    graphs: &[GraphBelief],
    model: &Model,
    map_mass: f64,
    pose_std: f64,
    temperature: f64,
) -> Estimate {
    let masses = graph_masses(graphs, temperature);
    let mut posterior: Vec<(usize, GraphPosterior)> = graphs
        .iter()
        .zip(&masses)
        .enumerate()
        .map(|(index, (graph, mass))| {
            (
                index,
                GraphPosterior {
                    class: graph.class.clone(),
                    probability: *mass,
                    log_evidence: graph.log_evidence,
                    particles: graph.particles.len(),
                },
            )
        })
        .collect();
    posterior.sort_by(|a, b| b.1.probability.total_cmp(&a.1.probability));
    let map = &graphs[posterior[0].0];
    let weights = normalized(
        &map.particles
            .iter()
            .map(|p| p.log_likelihood)
            .collect::<Vec<_>>(),
    );
    let n = model.objects.len();
    let mut mean = vec![Pose2::default(); n];
    // The weighted mean is the estimate. The spread is the cloud's own, over its more likely
    // half: an image's many pixels make one measurement's weights nearly degenerate (a
    // weighted spread would be zero from the start), and the less likely half holds the
    // particles just drawn afresh to explore.
    let mut ranked: Vec<f64> = map.particles.iter().map(|p| p.log_likelihood).collect();
    ranked.sort_by(|a, b| b.total_cmp(a));
    let cut = ranked
        .get(ranked.len().saturating_sub(1) / 2)
        .copied()
        .unwrap_or(f64::NEG_INFINITY);
    let bulk = map
        .particles
        .iter()
        .filter(|p| p.log_likelihood >= cut)
        .count()
        .max(1) as f64;
    let shares: Vec<f64> = map
        .particles
        .iter()
        .map(|p| {
            if p.log_likelihood >= cut {
                1.0 / bulk
            } else {
                0.0
            }
        })
        .collect();
    let mut world_mean = vec![[0.0f64; 3]; n];
    let mut cloud_mean = vec![[0.0f64; 2]; n];
    let mut cloud_square = vec![[0.0f64; 2]; n];
    let mut world = Vec::new();
    for ((particle, w), share) in map.particles.iter().zip(&weights).zip(&shares) {
        model.world_poses(&map.structure, &particle.poses, &mut world);
        for i in 0..n {
            mean[i].x += w * particle.poses[i].x;
            mean[i].y += w * particle.poses[i].y;
            mean[i].yaw += w * particle.poses[i].yaw;
            if let Some(pose) = world[i] {
                let t = pose.translation.vector;
                world_mean[i][0] += w * t.x;
                world_mean[i][1] += w * t.y;
                world_mean[i][2] += w * t.z;
                cloud_mean[i][0] += *share * t.x;
                cloud_mean[i][1] += *share * t.y;
                cloud_square[i][0] += *share * t.x * t.x;
                cloud_square[i][1] += *share * t.y * t.y;
            }
        }
    }
    let objects: Vec<ObjectEstimate> = (0..n)
        .map(|i| {
            let [mx, my] = cloud_mean[i];
            let variance =
                (cloud_square[i][0] - mx * mx).max(0.0) + (cloud_square[i][1] - my * my).max(0.0);
            let (parent, relation) = match map.structure.parents[i] {
                Parent::Absent => (None, None),
                Parent::Table => (Some("table".to_string()), Some(Relation::On)),
                Parent::On(p) => (Some(model.objects[p].name.clone()), Some(Relation::On)),
                Parent::In(p) => (Some(model.objects[p].name.clone()), Some(Relation::In)),
                Parent::Held(r) => (Some(model.robots[r].clone()), Some(Relation::Has)),
            };
            ObjectEstimate {
                name: model.objects[i].name.clone(),
                parent,
                relation,
                pose: mean[i],
                world: world_mean[i],
                spread: variance.sqrt(),
            }
        })
        .collect();
    let spread = objects
        .iter()
        .zip(&map.structure.parents)
        .filter(|(_, p)| matches!(p, Parent::Table | Parent::On(_) | Parent::In(_)))
        .map(|(o, _)| o.spread)
        .fold(0.0, f64::max);
    let probability = posterior[0].1.probability;
    Estimate {
        posterior: posterior.into_iter().map(|(_, g)| g).collect(),
        objects,
        structure: map.structure.clone(),
        spread,
        converged: probability >= map_mass && spread <= pose_std,
    }
}
