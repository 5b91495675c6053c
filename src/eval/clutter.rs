//! A broad generator of cluttered tabletop scenes for evaluating the filter on data it was not
//! tuned to: every geometry of the database (blocks, boxes, cans, bowls, trays, cereal boxes),
//! 3–10 objects, stacks up to four high, objects in containers, touching pairs, objects partly
//! or wholly hidden behind tall ones, yaw. Every scene it returns is valid by
//! [`crate::scene::violations`], and says which arrangements it holds ([`Arrangement`]).

use crate::geometry::{Geometry, GeometryDb, Rect2};
use crate::render::Renderer;
use crate::scene::{violations, NodeId, Pose2, Relation, SceneGraph, ValidityOptions};
use crate::sensor::Camera;
use nalgebra::{Point2, Point3, Vector2};
use rand::{Rng, RngExt};
use serde::Serialize;
use std::collections::BTreeMap;

/// One kind of arrangement a scene may hold; the evaluation reports by each.
#[derive(
    Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, serde::Deserialize,
)]
#[serde(rename_all = "kebab-case")]
pub enum Arrangement {
    /// An object rests on another object.
    Stack,
    /// A stack three or four objects high.
    TallStack,
    /// An object is inside a container.
    Contained,
    /// Two objects on the same support touch (within 3 mm).
    Touching,
    /// An object is partly hidden (10–90% of its pixels seen, as rendered alone).
    PartlyHidden,
    /// An object is wholly hidden from the camera (under 10% of its pixels seen).
    Hidden,
    /// An object is turned about the vertical.
    Yawed,
}

impl Arrangement {
    /// Every kind, in report order.
    pub const ALL: [Arrangement; 7] = [
        Arrangement::Stack,
        Arrangement::TallStack,
        Arrangement::Contained,
        Arrangement::Touching,
        Arrangement::PartlyHidden,
        Arrangement::Hidden,
        Arrangement::Yawed,
    ];

    /// The name the tables use.
    pub fn name(self) -> &'static str {
        match self {
            Arrangement::Stack => "stack",
            Arrangement::TallStack => "stack of 3-4",
            Arrangement::Contained => "in a container",
            Arrangement::Touching => "touching",
            Arrangement::PartlyHidden => "partly hidden",
            Arrangement::Hidden => "wholly hidden",
            Arrangement::Yawed => "yawed",
        }
    }
}

/// What to draw.
#[derive(Clone, Debug)]
pub struct ClutterScene {
    /// How many objects (the scene may fall short when no valid spot is found).
    pub objects: usize,
    /// Geometries and their relative weights.
    pub geometries: Vec<(String, f64)>,
    /// Where on the table objects may stand (the part the camera sees well).
    pub region: Rect2,
    /// Chance that an object is turned, and the largest turn (radians, either way).
    pub yaw_probability: f64,
    /// The largest turn.
    pub max_yaw: f64,
    /// Relative weights of the placement moves: free on the table, touching another, on top
    /// of another, in a container, behind a tall object.
    pub moves: [f64; 5],
    /// Stacks are at most this many objects high.
    pub max_stack: usize,
}

impl Default for ClutterScene {
    fn default() -> ClutterScene {
        ClutterScene {
            objects: 5,
            geometries: [
                ("block-6cm", 3.0),
                ("colgate-box", 1.5),
                ("can-330ml", 1.5),
                ("bowl-16cm", 1.0),
                ("tray-30cm", 0.5),
                ("cereal-box", 0.8),
            ]
            .map(|(g, w)| (g.to_string(), w))
            .to_vec(),
            region: Rect2::new(Point2::new(0.0, 0.0), Vector2::new(0.26, 0.2)),
            yaw_probability: 0.35,
            max_yaw: 0.5,
            moves: [2.0, 2.0, 2.0, 1.5, 1.0],
            max_stack: 4,
        }
    }
}

/// At most this many of a geometry in one scene (big ones crowd the visible table).
fn cap(geometry: &str) -> usize {
    match geometry {
        "tray-30cm" => 1,
        "bowl-16cm" | "cereal-box" => 2,
        _ => usize::MAX,
    }
}

/// Whether other objects may go on top of a geometry (not on cereal boxes: a stack on a 27 cm
/// tower leaves the camera's view of the table).
fn stackable(geometry: &Geometry) -> bool {
    geometry.top.is_some() && geometry.size.z < 0.2
}

/// Whether a geometry may rest on another object rather than the table or a floor.
fn may_climb(geometry: &Geometry) -> bool {
    !geometry.is_container() && geometry.size.z < 0.2
}

impl ClutterScene {
    /// Draws a valid scene on the table `table-top`, with robot `pr2`; objects are named after
    /// their geometry's first word (`block1`, `cereal1`, ...).
    pub fn draw(&self, database: &GeometryDb, camera: &Camera, rng: &mut impl Rng) -> SceneGraph {
        let mut scene = SceneGraph::new("table", "table-top");
        let _ = scene.add_robot("pr2");
        let mut counts: BTreeMap<String, usize> = BTreeMap::new();
        let toward_camera = (camera.centre().xy() - self.region.centre).normalize();
        let options = ValidityOptions::default();
        for _ in 0..self.objects {
            let Some(geometry_name) = self.pick_geometry(&counts, rng) else {
                break;
            };
            let Some(geometry) = database.get(&geometry_name) else {
                continue;
            };
            let stem = geometry_name.split('-').next().unwrap_or(&geometry_name);
            let number = counts.get(&geometry_name).copied().unwrap_or(0) + 1;
            let name = format!("{stem}{number}");
            for _attempt in 0..60 {
                let Some((parent, relation, pose)) =
                    self.propose(&scene, database, geometry, toward_camera, rng)
                else {
                    continue;
                };
                let Ok(id) = scene.add_object(&name, &geometry_name, parent, relation, pose) else {
                    break;
                };
                if violations(&scene, database, &options).is_empty()
                    && in_view(&scene, database, camera, id)
                {
                    counts.insert(geometry_name.clone(), number);
                    break;
                }
                let _ = scene.remove(id);
            }
        }
        scene
    }

    fn pick_geometry(
        &self,
        counts: &BTreeMap<String, usize>,
        rng: &mut impl Rng,
    ) -> Option<String> {
        let open: Vec<&(String, f64)> = self
            .geometries
            .iter()
            .filter(|(g, _)| counts.get(g).copied().unwrap_or(0) < cap(g))
            .collect();
        pick_weighted(&open.iter().map(|(_, w)| *w).collect::<Vec<_>>(), rng)
            .map(|i| open[i].0.clone())
    }

    /// A parent, relation and pose for a new object by one of the placement moves.
    fn propose(
        &self,
        scene: &SceneGraph,
        database: &GeometryDb,
        geometry: &Geometry,
        toward_camera: Vector2<f64>,
        rng: &mut impl Rng,
    ) -> Option<(NodeId, Relation, Pose2)> {
        let yaw = if rng.random_bool(self.yaw_probability) {
            rng.random_range(-self.max_yaw..=self.max_yaw)
        } else {
            0.0
        };
        let table = scene.table();
        let on_table: Vec<NodeId> = scene
            .children(table)
            .into_iter()
            .map(|(id, _)| id)
            .collect();
        let geometry_of = |id: NodeId| scene.geometry_name(id).and_then(|g| database.get(g));
        match pick_weighted(&self.moves, rng)? {
            // Beside an object on the table, touching it: along one of its sides.
            1 if !on_table.is_empty() => {
                let other = on_table[rng.random_range(0..on_table.len())];
                let (pose, size) = (scene.pose(other)?, geometry_of(other)?.size);
                let angle = pose.yaw + rng.random_range(0..4) as f64 * std::f64::consts::FRAC_PI_2;
                let direction = Vector2::new(angle.cos(), angle.sin());
                let reach = |s: Vector2<f64>, a: f64| {
                    let local = Vector2::new(a.cos(), a.sin());
                    (local.x.abs() * s.x + local.y.abs() * s.y) / 2.0
                };
                let gap = rng.random_range(0.0..0.003);
                let distance = reach(size.xy(), angle - pose.yaw)
                    + reach(geometry.size.xy(), angle - yaw)
                    + gap;
                let slide = rng.random_range(-0.3..0.3) * size.x.min(size.y);
                let along = Vector2::new(-direction.y, direction.x) * slide;
                let at = pose.position() + direction * distance + along;
                Some((table, Relation::On, Pose2::new(at.x, at.y, yaw)))
            }
            // On top of an object with a top, below the height limit.
            2 if may_climb(geometry) => {
                let supports: Vec<NodeId> = scene
                    .objects()
                    .filter(|id| {
                        geometry_of(*id).is_some_and(stackable)
                            && scene.is_clear(*id)
                            && height_in_stack(scene, *id) < self.max_stack
                    })
                    .collect();
                let parent = *supports.get(rng.random_range(0..supports.len().max(1)))?;
                let top = geometry_of(parent)?.top?;
                let spread = top.area.half * 0.7;
                let x = rng.random_range(-spread.x..=spread.x);
                let y = rng.random_range(-spread.y..=spread.y);
                Some((parent, Relation::On, Pose2::new(x, y, yaw)))
            }
            // Inside a container.
            3 if may_climb(geometry) => {
                let containers: Vec<NodeId> = scene
                    .objects()
                    .filter(|id| geometry_of(*id).is_some_and(|g| g.is_container()))
                    .collect();
                let parent = *containers.get(rng.random_range(0..containers.len().max(1)))?;
                let floor = geometry_of(parent)?.cavity?;
                let x = rng.random_range(-floor.area.half.x..=floor.area.half.x);
                let y = rng.random_range(-floor.area.half.y..=floor.area.half.y);
                Some((parent, Relation::In, Pose2::new(x, y, yaw)))
            }
            // Behind a tall object, as the camera sees it, so it is partly or wholly hidden.
            4 => {
                let tall: Vec<NodeId> = on_table
                    .iter()
                    .copied()
                    .filter(|id| geometry_of(*id).is_some_and(|g| g.size.z >= 0.1))
                    .collect();
                let other = *tall.get(rng.random_range(0..tall.len().max(1)))?;
                let (pose, size) = (scene.pose(other)?, geometry_of(other)?.size);
                let distance = (size.x.max(size.y) + geometry.size.x.max(geometry.size.y)) / 2.0
                    + rng.random_range(0.0..0.04);
                let sideways =
                    Vector2::new(-toward_camera.y, toward_camera.x) * rng.random_range(-0.06..0.06);
                let at = pose.position() - toward_camera * distance + sideways;
                Some((table, Relation::On, Pose2::new(at.x, at.y, yaw)))
            }
            // Anywhere on the visible part of the table.
            _ => {
                let half = self.region.half;
                let at = self.region.centre
                    + Vector2::new(
                        rng.random_range(-half.x..=half.x),
                        rng.random_range(-half.y..=half.y),
                    );
                Some((table, Relation::On, Pose2::new(at.x, at.y, yaw)))
            }
        }
    }

    /// The arrangements `scene` holds (`camera`: for what is hidden).
    pub fn arrangements(
        scene: &SceneGraph,
        database: &GeometryDb,
        camera: &Camera,
    ) -> Vec<Arrangement> {
        let mut found = Vec::new();
        let objects: Vec<NodeId> = scene.objects().collect();
        for &id in &objects {
            if let Some((parent, relation)) = scene.parent(id) {
                if relation == Relation::In {
                    found.push(Arrangement::Contained);
                } else if relation == Relation::On && parent != scene.table() {
                    found.push(Arrangement::Stack);
                }
            }
            if height_in_stack(scene, id) >= 3 {
                found.push(Arrangement::TallStack);
            }
            if scene.pose(id).is_some_and(|p| p.yaw.abs() > 0.05) {
                found.push(Arrangement::Yawed);
            }
        }
        for (k, &a) in objects.iter().enumerate() {
            for &b in &objects[k + 1..] {
                if scene.parent(a).map(|p| p.0) == scene.parent(b).map(|p| p.0)
                    && gap(scene, database, a, b).is_some_and(|g| g < 0.003)
                {
                    found.push(Arrangement::Touching);
                }
            }
        }
        for share in seen_shares(scene, database, camera) {
            if share < 0.1 {
                found.push(Arrangement::Hidden);
            } else if share < 0.9 {
                found.push(Arrangement::PartlyHidden);
            }
        }
        found.sort();
        found.dedup();
        found
    }
}

/// How many objects high `id` stands (1 on the table or a container's floor).
fn height_in_stack(scene: &SceneGraph, id: NodeId) -> usize {
    let mut height = 1;
    let mut node = id;
    while let Some((parent, Relation::On)) = scene.parent(node) {
        if parent == scene.table() {
            break;
        }
        height += 1;
        node = parent;
    }
    height
}

/// The gap between two objects' footprints (their world bounding rectangles), metres.
fn gap(scene: &SceneGraph, database: &GeometryDb, a: NodeId, b: NodeId) -> Option<f64> {
    let outline = |id: NodeId| -> Option<Vec<Point2<f64>>> {
        let geometry = database.get(scene.geometry_name(id)?)?;
        let pose = scene.world_pose(id, database)?;
        Some(
            geometry
                .footprint
                .corners()
                .iter()
                .map(|c| (pose * Point3::new(c.x, c.y, 0.0)).xy())
                .collect(),
        )
    };
    let (pa, pb) = (outline(a)?, outline(b)?);
    Some(polygon_gap(&pa, &pb))
}

/// Separation of two convex polygons along their edge normals (≤ 0 when they overlap).
fn polygon_gap(a: &[Point2<f64>], b: &[Point2<f64>]) -> f64 {
    let mut best = f64::NEG_INFINITY;
    for (p, q) in [(a, b), (b, a)] {
        for k in 0..p.len() {
            let edge = p[(k + 1) % p.len()] - p[k];
            let normal = Vector2::new(edge.y, -edge.x).normalize();
            let project = |poly: &[Point2<f64>]| {
                poly.iter()
                    .map(|v| v.coords.dot(&normal))
                    .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), x| {
                        (lo.min(x), hi.max(x))
                    })
            };
            let ((plo, phi), (qlo, qhi)) = (project(p), project(q));
            best = best.max((qlo - phi).max(plo - qhi));
        }
    }
    best
}

/// Whether object `id`'s base centre is in the camera's image.
fn in_view(scene: &SceneGraph, database: &GeometryDb, camera: &Camera, id: NodeId) -> bool {
    let Some(pose) = scene.world_pose(id, database) else {
        return false;
    };
    let centre = Point3::from(pose.translation.vector);
    camera.project(&centre).is_some_and(|(u, v, _)| {
        let margin = 0.05 * camera.intrinsics.width as f64;
        u >= margin
            && v >= margin
            && u < camera.intrinsics.width as f64 - margin
            && v < camera.intrinsics.height as f64 - margin
    })
}

/// For every object, the share of the pixels it covers when drawn alone that it still shows
/// in the whole scene (a coarse camera, one in four pixels a side).
pub fn seen_shares(scene: &SceneGraph, database: &GeometryDb, camera: &Camera) -> Vec<f64> {
    let camera = camera.downsampled(4);
    let Ok(renderer) = Renderer::new(camera, database, "table-top") else {
        return Vec::new();
    };
    let all = renderer.placements(scene, database);
    let mut workspace = renderer.workspace();
    renderer.render(&all, &mut workspace);
    let whole = workspace.depth().clone();
    let background = renderer.background();
    let mut shares = Vec::new();
    for object in &all {
        renderer.render(std::slice::from_ref(object), &mut workspace);
        let alone = workspace.depth().data();
        let (mut drawn, mut seen) = (0usize, 0usize);
        for ((a, w), b) in alone.iter().zip(whole.data()).zip(background.data()) {
            if *a > 0.0 && (*b <= 0.0 || *a < *b - 0.002) {
                drawn += 1;
                if (*a - *w).abs() < 0.002 {
                    seen += 1;
                }
            }
        }
        shares.push(if drawn == 0 {
            0.0
        } else {
            seen as f64 / drawn as f64
        });
    }
    shares
}

/// An index drawn with probability proportional to its weight; `None` when all are zero.
fn pick_weighted(weights: &[f64], rng: &mut impl Rng) -> Option<usize> {
    let total: f64 = weights.iter().sum();
    if total <= 0.0 {
        return None;
    }
    let mut draw = rng.random_range(0.0..total);
    for (i, w) in weights.iter().enumerate() {
        if draw < *w {
            return Some(i);
        }
        draw -= w;
    }
    Some(weights.len() - 1)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn drawn_scenes_are_valid_and_cover_every_arrangement() {
        let database = GeometryDb::bundled();
        let camera = Camera::kinect_pr2();
        let mut seen = std::collections::BTreeSet::new();
        let mut geometries = std::collections::BTreeSet::new();
        for seed in 0..40 {
            let generator = ClutterScene {
                objects: 3 + (seed as usize % 8),
                ..ClutterScene::default()
            };
            let mut rng = rand::rngs::ChaCha8Rng::seed_from_u64(seed);
            let scene = generator.draw(&database, &camera, &mut rng);
            assert!(scene.object_count() >= 3, "seed {seed}");
            assert!(violations(&scene, &database, &ValidityOptions::default()).is_empty());
            seen.extend(ClutterScene::arrangements(&scene, &database, &camera));
            geometries.extend(
                scene
                    .objects()
                    .filter_map(|id| scene.geometry_name(id).map(String::from)),
            );
        }
        for kind in Arrangement::ALL {
            assert!(seen.contains(&kind), "no scene with {kind:?}: {seen:?}");
        }
        assert_eq!(geometries.len(), 6, "{geometries:?}");
    }
}
