//! Estimation: the posterior over graph classes, the MAP graph with its poses and their spread,
//! and the convergence test; the MAP state as a scene graph, ready to write as PDDL axioms.

use super::fit::Fit;
use super::hypotheses::{ClassKey, Parent, Structure};
use super::model::Model;
use super::resample::normalized;
use super::GraphBelief;
use crate::scene::{Pose2, Relation, SceneGraph};
use serde::Serialize;

/// One graph class's share of the belief.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct GraphPosterior {
    /// The class key (the structure with identical objects interchangeable).
    pub class: ClassKey,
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
    /// The covariance of its world position (x, y) over the more likely half of the MAP
    /// graph's particles: `[var x, cov xy, var y]`, m², with a floor of (1.5 mm)² per axis for
    /// what the particles cannot resolve.
    pub covariance: [f64; 3],
    /// √(var x + var y), metres.
    pub spread: f64,
    /// The circular standard deviation of its yaw over the same particles, radians, with a
    /// floor of 0.01 rad; `None` where yaw is not estimated (turned off, or a round object).
    pub yaw_spread: Option<f64>,
}

impl ObjectEstimate {
    /// Whether the world point (x, y) lies in the estimate's 95% interval: the ellipse of
    /// squared Mahalanobis distance χ²₂(0.95) = 5.991 around its position.
    pub fn interval_covers(&self, x: f64, y: f64) -> bool {
        let [a, b, c] = self.covariance;
        let det = a * c - b * b;
        if det <= 0.0 {
            return false;
        }
        let (dx, dy) = (x - self.world[0], y - self.world[1]);
        (c * dx * dx - 2.0 * b * dx * dy + a * dy * dy) / det <= 5.991
    }
}

/// The variance floor per axis, m²: what diffusion's 1 mm steps and the renderer's pixels leave.
const VARIANCE_FLOOR: f64 = 0.0015 * 0.0015;

/// The yaw spread's floor, radians: what diffusion's smallest steps (0.02 rad) leave unresolved.
const YAW_FLOOR: f64 = 0.01;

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
    /// How well the MAP estimate explains the observation.
    pub fit: Fit,
    /// Whether the belief has settled: the MAP class probable and every spread small.
    pub settled: bool,
    /// Whether the convergence test holds (the MAP class probable, every spread small, and the
    /// fit good).
    pub converged: bool,
    /// What the estimate shows of itself, once calibrated ([`super::calibration`]); `None`
    /// while the posterior is the search's own (a running belief's).
    pub verdict: Option<super::calibration::Verdict>,
    /// The probability that the scene is none of the graphs listed in `posterior` (0 before
    /// calibration).
    pub unlisted: f64,
    /// Whether the run stopped at [`super::FilterConfig::time_limit`] before it converged or
    /// finished its search.
    pub out_of_time: bool,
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

/// The largest position spread among the objects `structure` places in the scene (not held,
/// not absent).
pub fn largest_spread(objects: &[ObjectEstimate], structure: &Structure) -> f64 {
    objects
        .iter()
        .zip(&structure.parents)
        .filter(|(_, p)| matches!(p, Parent::Table | Parent::On(_) | Parent::In(_)))
        .map(|(o, _)| o.spread)
        .fold(0.0, f64::max)
}

/// The posterior over graphs: each graph's evidence divided by `temperature`, times its
/// prior ([`Structure::log_prior`]), normalized.
pub fn graph_masses(graphs: &[GraphBelief], temperature: f64) -> Vec<f64> {
    normalized(
        &graphs
            .iter()
            .map(|g| g.log_evidence / temperature.max(1e-9) + g.structure.log_prior())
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
    estimate_yaw: bool,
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
    // The mean is the estimate, under the tempered likelihood. The covariance is the cloud's
    // own, over its more likely half: one image's many pixels make a measurement's weights
    // nearly degenerate (a weighted spread would be the floor from the start and end the
    // iterations at once), and the less likely half holds the particles just drawn afresh.
    let weights = normalized(
        &map.particles
            .iter()
            .map(|p| p.log_likelihood / temperature.max(1e-9))
            .collect::<Vec<_>>(),
    );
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
    let n = model.objects.len();
    let mut mean = vec![Pose2::default(); n];
    let mut world_mean = vec![[0.0f64; 3]; n];
    let mut cloud = vec![[0.0f64; 2]; n];
    let mut square = vec![[0.0f64; 3]; n];
    // Yaw is an angle modulo the geometry's symmetry: averaged as a unit vector of yaw turned
    // to a full circle per period, for the mean (weighted) and the spread (the likelier half).
    let periods: Vec<Option<f64>> = (0..n)
        .map(|i| model.geometries[i].yaw_period().filter(|_| estimate_yaw))
        .collect();
    let mut yaw_cloud = vec![nalgebra::Vector2::<f64>::zeros(); n];
    // The mean yaw is taken about the likeliest particle's, not wrapped into one period, and
    // for every object that carries another: a support turned by its symmetry (a can by any
    // angle) is the same object, but what rests on it off its centre — a block at one end of
    // a toothpaste box, a box on a can placed with the can's frame turned — turns with it.
    let reference: Vec<f64> = map
        .particles
        .iter()
        .zip(&weights)
        .max_by(|a, b| a.1.total_cmp(b.1))
        .map(|(p, _)| p.poses.iter().map(|pose| pose.yaw).collect())
        .unwrap_or_else(|| vec![0.0; n]);
    let carries: Vec<bool> = (0..n)
        .map(|i| map.structure.children(i).next().is_some())
        .collect();
    let frame_periods: Vec<Option<f64>> = (0..n)
        .map(|i| {
            if carries[i] {
                Some(periods[i].unwrap_or(std::f64::consts::TAU))
            } else {
                periods[i]
            }
        })
        .collect();
    let mut yaw_frame = vec![nalgebra::Vector2::<f64>::zeros(); n];
    let mut world = Vec::new();
    for (particle, w) in map.particles.iter().zip(&weights) {
        let share = if particle.log_likelihood >= cut {
            1.0 / bulk
        } else {
            0.0
        };
        model.world_poses(&map.structure, &particle.poses, &mut world);
        for i in 0..n {
            mean[i].x += w * particle.poses[i].x;
            mean[i].y += w * particle.poses[i].y;
            let turned = |period: f64| {
                let turn = (particle.poses[i].yaw - reference[i]) * std::f64::consts::TAU / period;
                nalgebra::Vector2::new(turn.cos(), turn.sin())
            };
            if let Some(period) = frame_periods[i] {
                yaw_frame[i] += *w * turned(period);
            }
            if let Some(period) = periods[i] {
                yaw_cloud[i] += share * turned(period);
            }
            if let Some(pose) = world[i] {
                let t = pose.translation.vector;
                world_mean[i][0] += w * t.x;
                world_mean[i][1] += w * t.y;
                world_mean[i][2] += w * t.z;
                cloud[i][0] += share * t.x;
                cloud[i][1] += share * t.y;
                square[i][0] += share * t.x * t.x;
                square[i][1] += share * t.x * t.y;
                square[i][2] += share * t.y * t.y;
            }
        }
    }
    let objects: Vec<ObjectEstimate> = (0..n)
        .map(|i| {
            let [mx, my] = cloud[i];
            let covariance = [
                (square[i][0] - mx * mx).max(0.0) + VARIANCE_FLOOR,
                square[i][1] - mx * my,
                (square[i][2] - my * my).max(0.0) + VARIANCE_FLOOR,
            ];
            let (parent, relation) = match map.structure.parents[i] {
                Parent::Absent => (None, None),
                Parent::Table => (Some("table".to_string()), Some(Relation::On)),
                Parent::On(p) => (Some(model.objects[p].name.clone()), Some(Relation::On)),
                Parent::In(p) => (Some(model.objects[p].name.clone()), Some(Relation::In)),
                Parent::Held(r) => (Some(model.robots[r].clone()), Some(Relation::Has)),
            };
            let mut pose = mean[i];
            if let Some(period) = frame_periods[i] {
                let back = period / std::f64::consts::TAU;
                pose.yaw = reference[i] + yaw_frame[i].y.atan2(yaw_frame[i].x) * back;
                if !carries[i] {
                    // Alone, every turn by its symmetry is the same: the one nearest 0.
                    pose.yaw -= period * (pose.yaw / period).round();
                }
            }
            let yaw_spread = periods[i].map(|period| {
                let back = period / std::f64::consts::TAU;
                let length = yaw_cloud[i].norm().clamp(1e-12, 1.0);
                ((-2.0 * length.ln()).sqrt() * back).max(YAW_FLOOR)
            });
            ObjectEstimate {
                name: model.objects[i].name.clone(),
                parent,
                relation,
                pose,
                world: world_mean[i],
                covariance,
                spread: (covariance[0] + covariance[2]).sqrt(),
                yaw_spread,
            }
        })
        .collect();
    let spread = largest_spread(&objects, &map.structure);
    let probability = posterior[0].1.probability;
    Estimate {
        posterior: posterior.into_iter().map(|(_, g)| g).collect(),
        objects,
        structure: map.structure.clone(),
        spread,
        fit: Fit::unknown(),
        settled: probability >= map_mass && spread <= pose_std,
        converged: probability >= map_mass && spread <= pose_std,
        verdict: None,
        out_of_time: false,
        unlisted: 0.0,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::filter::{FilterConfig, KnownObject, Particle};
    use crate::geometry::GeometryDb;
    use crate::sensor::Camera;

    /// A block resting off the centre of a can whose frame the particles hold turned: the can
    /// has no yaw of its own to estimate, yet the estimate must keep its frame's turn, or the
    /// block's reported pose (in that frame) puts it elsewhere in the world.
    #[test]
    fn a_support_without_a_yaw_of_its_own_keeps_its_frame_for_what_rests_on_it() {
        let database = GeometryDb::bundled();
        let objects = vec![
            KnownObject::from_spec("can1:can-330ml", &database).expect("known"),
            KnownObject::from_spec("block1:block-6cm", &database).expect("known"),
        ];
        let config = FilterConfig::default();
        let model = Model::working(
            objects.clone(),
            vec![],
            &database,
            "table-top",
            &Camera::kinect_pr2(),
            &config,
        )
        .expect("model");
        let structure = Structure {
            parents: vec![Parent::Table, Parent::On(0)],
        };
        let particles: Vec<Particle> = (0..10)
            .map(|k| Particle {
                poses: vec![
                    Pose2::new(0.1, -0.1, 0.8 + 0.001 * k as f64),
                    Pose2::new(0.012, 0.0, 0.2),
                ],
                log_likelihood: -(k as f64),
            })
            .collect();
        let graphs = vec![GraphBelief {
            class: structure.class_key(&objects),
            structure: structure.clone(),
            particles: particles.clone(),
            log_evidence: 0.0,
        }];
        let found = estimate(&graphs, &model, 0.9, 0.01, 1.0, true);
        let poses: Vec<Pose2> = found.objects.iter().map(|o| o.pose).collect();
        let (mut reported, mut best) = (Vec::new(), Vec::new());
        model.world_poses(&structure, &poses, &mut reported);
        model.world_poses(&structure, &particles[0].poses, &mut best);
        let (Some(reported), Some(best)) = (reported[1], best[1]) else {
            panic!("the block is placed");
        };
        let off = (reported.translation.vector - best.translation.vector).norm();
        assert!(
            off < 1e-3,
            "the block is reported {off} m from where it stands"
        );
        let turn = reported.rotation.angle_to(&best.rotation);
        assert!(turn < 0.01, "the block is reported turned by {turn} rad");
    }
}
