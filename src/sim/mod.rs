//! A simulated table-top world: the ground-truth scene, the simulated Kinect, and a robot that
//! executes picks and places on the ground truth with configurable placement noise, grasp
//! failures and scripted surprises (an object appearing mid-task, like the paper's bowl).

use crate::agent::{PlaceTarget, Proprioception, RobotAction, World};
use crate::geometry::{collision, GeometryDb};
use crate::render::Renderer;
use crate::scene::{NodeId, NodeKind, Pose2, Relation, SceneGraph};
use crate::sensor::{Camera, DepthImage, KinectNoise};
use nalgebra::Point3;
use rand::rngs::ChaCha8Rng;
use rand::{RngExt, SeedableRng};
use rand_distr::{Distribution, Normal};
use serde::Serialize;

/// An object that appears in the world before observation `step` (0 = the first).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Surprise {
    /// Before which observation it appears.
    pub step: usize,
    /// Its name.
    pub name: String,
    /// Its geometry.
    pub geometry: String,
    /// Where it appears on the table.
    pub pose: Pose2,
}

/// How the simulated robot and world behave.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SimConfig {
    /// Standard deviation of where a placed object lands, metres.
    pub placement_noise: f64,
    /// Probability that a grasp fails: the object slips and drops to a random free spot.
    pub failure_rate: f64,
    /// Objects that appear mid-task.
    pub surprises: Vec<Surprise>,
    /// The seed of the noise, the failures and the Kinect.
    pub seed: u64,
    /// The sensor.
    pub sensor: KinectNoise,
}

impl Default for SimConfig {
    fn default() -> SimConfig {
        SimConfig {
            placement_noise: 0.002,
            failure_rate: 0.0,
            surprises: Vec::new(),
            seed: 0,
            sensor: KinectNoise::default(),
        }
    }
}

/// The simulated world.
pub struct SimWorld {
    truth: SceneGraph,
    database: GeometryDb,
    camera: Camera,
    renderer: Renderer,
    config: SimConfig,
    rng: ChaCha8Rng,
    observations: usize,
    /// What happened, action by action, for the report.
    pub events: Vec<String>,
    /// The events since [`World::events`] last took them.
    pending: Vec<String>,
    /// Grasps that failed by the configured failure rate (not for want of an object).
    failed_grasps: usize,
}

/// How far (metres) a commanded grasp point may be from an object's true base centre.
const GRASP_REACH: f64 = 0.05;

impl SimWorld {
    /// A world whose ground truth is `truth`, seen by `camera`.
    pub fn new(
        truth: SceneGraph,
        database: GeometryDb,
        camera: Camera,
        config: SimConfig,
    ) -> Result<SimWorld, crate::render::RenderError> {
        let table = truth
            .geometry_name(truth.table())
            .unwrap_or("table-top")
            .to_string();
        let renderer = Renderer::new(camera, &database, &table)?;
        Ok(SimWorld {
            rng: ChaCha8Rng::seed_from_u64(config.seed ^ 0x5151),
            truth,
            database,
            camera,
            renderer,
            config,
            observations: 0,
            events: Vec::new(),
            pending: Vec::new(),
            failed_grasps: 0,
        })
    }

    /// The ground truth.
    pub fn truth(&self) -> &SceneGraph {
        &self.truth
    }

    /// Grasps so far that failed by [`SimConfig::failure_rate`] (the object dropped to a free
    /// spot), not for want of an object where the robot grasped.
    pub fn failed_grasps(&self) -> usize {
        self.failed_grasps
    }

    fn robot(&self) -> Option<NodeId> {
        self.truth.robots().next()
    }

    fn held(&self) -> Option<NodeId> {
        self.robot()
            .and_then(|r| self.truth.children(r).first().map(|(id, _)| *id))
    }

    /// The object of `geometry` standing nearest `at`, within reach.
    fn object_at(&self, at: &Point3<f64>, geometry: &str) -> Option<NodeId> {
        self.truth
            .objects()
            .filter(|id| {
                !self.truth.is_held(*id) && self.truth.geometry_name(*id) == Some(geometry)
            })
            .filter_map(|id| {
                let t = self
                    .truth
                    .world_pose(id, &self.database)?
                    .translation
                    .vector;
                let distance = (Point3::from(t) - at).norm();
                (distance <= GRASP_REACH).then_some((id, distance))
            })
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .map(|(id, _)| id)
    }

    fn event(&mut self, text: impl Into<String>) {
        let text = text.into();
        self.events.push(text.clone());
        self.pending.push(text);
    }

    fn noise(&mut self) -> (f64, f64) {
        let Ok(normal) = Normal::new(0.0, self.config.placement_noise.max(1e-12)) else {
            return (0.0, 0.0);
        };
        (normal.sample(&mut self.rng), normal.sample(&mut self.rng))
    }

    fn collides(&self, id: NodeId) -> bool {
        let Some(geometry) = self
            .truth
            .geometry_name(id)
            .and_then(|g| self.database.get(g))
        else {
            return true;
        };
        let Some(pose) = self.truth.world_pose(id, &self.database) else {
            return true;
        };
        self.truth
            .objects()
            .filter(|o| *o != id && !self.truth.is_held(*o))
            .any(|other| {
                match (
                    self.truth
                        .geometry_name(other)
                        .and_then(|g| self.database.get(g)),
                    self.truth.world_pose(other, &self.database),
                ) {
                    (Some(g), Some(p)) => collision::penetrates(&pose, geometry, &p, g, 0.001),
                    _ => false,
                }
            })
    }

    /// Moves `id` to a random free spot on the table, in the camera's view.
    fn drop_somewhere(&mut self, id: NodeId) {
        let table = self.truth.table();
        for _ in 0..200 {
            let pose = Pose2::new(
                self.rng.random_range(-0.25..0.25),
                self.rng.random_range(-0.15..0.2),
                0.0,
            );
            if self.truth.move_to(id, table, Relation::On, pose).is_ok() && !self.collides(id) {
                return;
            }
        }
    }

    fn place(&mut self, id: NodeId, target: &PlaceTarget) -> bool {
        let (dx, dy) = self.noise();
        let table = self.truth.table();
        let (parent, relation, pose) = match target {
            PlaceTarget::Table { x, y } => (table, Relation::On, Pose2::new(x + dx, y + dy, 0.0)),
            PlaceTarget::On { at, geometry } => {
                // `at` is the support's top centre; find the object whose top that is.
                let height = self.database.get(geometry).map_or(0.0, |g| g.size.z);
                match self.object_at(&Point3::new(at.x, at.y, at.z - height), geometry) {
                    Some(support) => (support, Relation::On, Pose2::new(dx, dy, 0.0)),
                    None => (table, Relation::On, Pose2::new(at.x + dx, at.y + dy, 0.0)),
                }
            }
            PlaceTarget::In { at, geometry, spot } => {
                let found = self.object_at(at, geometry).and_then(|container| {
                    let frame = self.truth.world_pose(container, &self.database)?;
                    Some((container, frame.inverse_transform_point(spot)))
                });
                match found {
                    Some((container, local)) => (
                        container,
                        Relation::In,
                        Pose2::new(local.x + dx, local.y + dy, 0.0),
                    ),
                    None => (
                        table,
                        Relation::On,
                        Pose2::new(spot.x + dx, spot.y + dy, 0.0),
                    ),
                }
            }
        };
        if self.truth.move_to(id, parent, relation, pose).is_err() {
            return false;
        }
        let supported = crate::scene::violations(&self.truth, &self.database, &Default::default()).iter().all(|v| {
            !matches!(v, crate::scene::Violation::NotSupported { object, .. } | crate::scene::Violation::NotInside { object, .. } if object == self.truth.name(id))
        });
        let landed = match relation {
            Relation::In => format!("in `{}`", self.truth.name(parent)),
            _ if parent == table => "on the table".to_string(),
            _ => format!("on `{}`", self.truth.name(parent)),
        };
        let name = self.truth.name(id).to_string();
        if !supported || self.collides(id) {
            // It does not stay there: it tumbles to a free spot on the table.
            self.drop_somewhere(id);
            self.event(format!(
                "placed `{name}` {landed}: it did not stay there and fell to the table"
            ));
        } else {
            self.event(format!("placed `{name}` {landed}"));
        }
        true
    }
}

impl World for SimWorld {
    fn camera(&self) -> Camera {
        self.camera
    }

    fn observe(&mut self) -> DepthImage {
        let step = self.observations;
        let arriving: Vec<Surprise> = self
            .config
            .surprises
            .iter()
            .filter(|s| s.step == step)
            .cloned()
            .collect();
        for surprise in arriving {
            let table = self.truth.table();
            let added = self.truth.add_object(
                &surprise.name,
                &surprise.geometry,
                table,
                Relation::On,
                surprise.pose,
            );
            if let Ok(id) = added {
                if self.collides(id) {
                    // Its scripted spot is taken: it appears at a free one.
                    self.drop_somewhere(id);
                    self.event(format!(
                        "observation {step}: `{}` appears (its scripted spot was taken: elsewhere)",
                        surprise.name
                    ));
                } else {
                    self.event(format!("observation {step}: `{}` appears", surprise.name));
                }
            }
        }
        self.observations += 1;
        let ideal = self.renderer.render_scene(&self.truth, &self.database);
        self.config.sensor.apply(
            &ideal,
            &self.camera,
            self.config
                .seed
                .wrapping_mul(1000)
                .wrapping_add(step as u64),
        )
    }

    fn events(&mut self) -> Vec<String> {
        std::mem::take(&mut self.pending)
    }

    fn execute(&mut self, action: &RobotAction) -> Proprioception {
        match action {
            RobotAction::Pick { at, geometry } => {
                let Some(robot) = self.robot() else {
                    return Proprioception { holding: false };
                };
                if self.held().is_some() {
                    self.event("pick refused: the hand is full");
                    return Proprioception { holding: true };
                }
                let Some(id) = self
                    .object_at(at, geometry)
                    .filter(|id| self.truth.is_clear(*id))
                else {
                    self.event(format!(
                        "pick of a {geometry} at ({:.3}, {:.3}) found nothing to grasp",
                        at.x, at.y
                    ));
                    return Proprioception { holding: false };
                };
                let name = self.truth.name(id).to_string();
                if self
                    .rng
                    .random_bool(self.config.failure_rate.clamp(0.0, 1.0))
                {
                    self.drop_somewhere(id);
                    self.failed_grasps += 1;
                    self.event(format!(
                        "grasp of `{name}` failed: it dropped to a free spot"
                    ));
                    return Proprioception { holding: false };
                }
                let moved = self
                    .truth
                    .move_to(id, robot, Relation::Has, Pose2::default());
                self.event(format!("picked `{name}`"));
                Proprioception {
                    holding: moved.is_ok(),
                }
            }
            RobotAction::Place { target } => {
                let Some(id) = self.held() else {
                    self.event("place with an empty hand");
                    return Proprioception { holding: false };
                };
                let placed = self.place(id, target);
                Proprioception { holding: !placed }
            }
        }
    }
}

/// The objects of a scene that stand in it (not held), by geometry name.
pub fn standing(scene: &SceneGraph) -> Vec<(String, String)> {
    scene
        .objects()
        .filter(|id| !scene.is_held(*id))
        .filter_map(|id| match &scene.node(id).kind {
            NodeKind::Object { geometry, .. } => {
                Some((scene.name(id).to_string(), geometry.clone()))
            }
            _ => None,
        })
        .collect()
}
