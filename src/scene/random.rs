//! Random valid scenes: stacks, containers, touching neighbours and held objects, drawn from a
//! seed. Property tests and the filter's synthetic experiments start from these.

use crate::geometry::{collision, GeometryDb, Rect2};
use crate::scene::{NodeId, Pose2, Relation, SceneGraph};
use nalgebra::{Point2, Vector2};
use rand::{Rng, RngExt};

/// What to draw.
#[derive(Clone, Debug)]
pub struct RandomScene {
    /// How many objects (each placed if any valid spot is found in `attempts` tries).
    pub objects: usize,
    /// The geometries to draw from, with replacement.
    pub geometries: Vec<String>,
    /// Where on the table objects may stand (table frame), e.g. what the camera sees.
    pub region: Rect2,
    /// Whether yaw is drawn (else every object is axis-aligned with its parent).
    pub random_yaw: bool,
    /// Chance that an object goes on or in another object rather than on the table.
    pub stack_probability: f64,
    /// Chance that the robot holds an object, while its hand is empty.
    pub hold_probability: f64,
    /// Tries per object before it is left out.
    pub attempts: usize,
}

impl Default for RandomScene {
    fn default() -> RandomScene {
        RandomScene {
            objects: 4,
            geometries: [
                "block-6cm",
                "block-6cm",
                "colgate-box",
                "bowl-16cm",
                "can-330ml",
            ]
            .map(String::from)
            .to_vec(),
            region: Rect2::new(Point2::origin(), Vector2::new(0.25, 0.2)),
            random_yaw: true,
            stack_probability: 0.5,
            hold_probability: 0.1,
            attempts: 200,
        }
    }
}

impl RandomScene {
    /// Draws a valid scene: a table `table`, a robot `pr2`, objects named after their geometry's
    /// first word (`block1`, `block2`, `colgate1`, ...). Objects that find no free, supported spot are left
    /// out, so the count can fall short of `objects` in crowded settings.
    pub fn draw(&self, database: &GeometryDb, rng: &mut impl Rng) -> SceneGraph {
        let mut scene = SceneGraph::new("table", "table-top");
        let robot = scene
            .add_robot("pr2")
            .unwrap_or_else(|_| unreachable!("a fresh scene has no robot"));
        let mut counts = std::collections::BTreeMap::<&str, usize>::new();
        for _ in 0..self.objects {
            if self.geometries.is_empty() {
                break;
            }
            let geometry_name = &self.geometries[rng.random_range(0..self.geometries.len())];
            if database.get(geometry_name).is_none() {
                continue;
            }
            // `block-6cm` gives `block1`, `block2`, ...: object names must differ from geometry
            // names, which share PDDL's one namespace.
            let stem = geometry_name.split('-').next().unwrap_or(geometry_name);
            let count = counts.entry(stem).or_default();
            *count += 1;
            let name = format!("{stem}{count}");
            if scene.is_clear(robot) && rng.random_bool(self.hold_probability) {
                let added =
                    scene.add_object(&name, geometry_name, robot, Relation::Has, Pose2::default());
                debug_assert!(added.is_ok());
                continue;
            }
            for _ in 0..self.attempts {
                let Some((parent, relation, pose)) =
                    self.propose(&scene, database, geometry_name, rng)
                else {
                    continue;
                };
                let Ok(id) = scene.add_object(&name, geometry_name, parent, relation, pose) else {
                    break;
                };
                if collides(&scene, database, id) {
                    let removed = scene.remove(id);
                    debug_assert!(removed.is_ok());
                } else {
                    break;
                }
            }
        }
        scene
    }

    fn propose(
        &self,
        scene: &SceneGraph,
        database: &GeometryDb,
        geometry_name: &str,
        rng: &mut impl Rng,
    ) -> Option<(NodeId, Relation, Pose2)> {
        let geometry = database.get(geometry_name)?;
        let supports: Vec<(NodeId, Relation)> = scene
            .objects()
            .filter(|id| !scene.is_held(*id))
            .filter_map(|id| {
                let parent = database.get(scene.geometry_name(id)?)?;
                if parent.is_container() {
                    Some((id, Relation::In))
                } else {
                    parent.top.map(|_| (id, Relation::On))
                }
            })
            .collect();
        let (parent, relation) = if !supports.is_empty() && rng.random_bool(self.stack_probability)
        {
            supports[rng.random_range(0..supports.len())]
        } else {
            (scene.table(), Relation::On)
        };
        let yaw = if self.random_yaw {
            rng.random_range(-std::f64::consts::PI..std::f64::consts::PI)
        } else {
            0.0
        };
        let surface = database
            .get(scene.geometry_name(parent)?)?
            .support(relation == Relation::In)?;
        let (centre, half) = if parent == scene.table() {
            (self.region.centre, self.region.half)
        } else {
            (Point2::origin(), surface.area.half)
        };
        let position = Point2::new(
            centre.x + rng.random_range(-half.x..=half.x),
            centre.y + rng.random_range(-half.y..=half.y),
        );
        let fits = match relation {
            // The whole outline inside the walls, with a millimetre to spare.
            Relation::In => {
                surface
                    .outline
                    .shrunk(0.001)
                    .overhang(&geometry.outline, position, yaw)
                    == 0.0
            }
            // On the table the outline stays on the table top; on an object the centre is over
            // its top (static stability; a can's lid is round).
            _ if parent == scene.table() => {
                surface.outline.overhang(&geometry.outline, position, yaw) == 0.0
            }
            _ => surface.outline.overshoot(&position) == 0.0,
        };
        fits.then_some((parent, relation, Pose2::new(position.x, position.y, yaw)))
    }
}

fn collides(scene: &SceneGraph, database: &GeometryDb, id: NodeId) -> bool {
    let (Some(geometry), Some(pose)) = (
        scene.geometry_name(id).and_then(|g| database.get(g)),
        scene.world_pose(id, database),
    ) else {
        return true;
    };
    scene
        .objects()
        .filter(|other| *other != id && !scene.is_held(*other))
        .any(|other| {
            let other_geometry = scene.geometry_name(other).and_then(|g| database.get(g));
            let other_pose = scene.world_pose(other, database);
            match (other_geometry, other_pose) {
                // Half the validity tolerance, so drawn scenes are valid with room to spare.
                (Some(g), Some(p)) => collision::penetrates(&pose, geometry, &p, g, 0.0005),
                _ => true,
            }
        })
}
