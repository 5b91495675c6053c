//! Initialization: the first particles of a graph hypothesis, uniform (the paper's) or drawn
//! from the observed points above the table.

use super::heights::{smallest_rectangle, HeightMap, Plateau};
use super::hypotheses::{Parent, Structure};
use super::model::{Initialization, Model};
use super::rim::{rim_poses, RimPose};
use super::Particle;
use crate::scene::Pose2;
use crate::sensor::DepthImage;
use nalgebra::{Isometry3, Point3};
use rand::{Rng, RngExt};

/// Containers at most this tall (metres) are placed from the floor plateaus they show.
const SHALLOW: f64 = 0.04;

/// Wall-traced poses kept per container geometry ([`super::rim`]).
const RIM_POSES: usize = 4;

/// Readings above the table plane, in the world frame: what the data-driven start samples.
#[derive(Clone, Debug)]
pub struct ObservedPoints {
    /// By height, lowest first: the readings at a height are one slice.
    points: Vec<Point3<f64>>,
    image: DepthImage,
    /// Low flat regions: where a tray's or a bowl's floor is seen.
    plateaus: Vec<Plateau>,
    /// Per container geometry of the model (by name), where its walls are seen standing on
    /// the table, best first.
    rims: Vec<(String, Vec<RimPose>)>,
    /// [`ObservedPoints::yaw_around`]'s answers so far.
    yaws: YawCache,
}

/// What [`ObservedPoints::yaw_around`] answered, by its arguments' bits: the data-driven start
/// asks it of the same readings by the thousand, and a rectangle per ask was a tenth of a
/// ten-object estimate. A clone starts empty, since the answers hold only for these points.
#[derive(Debug, Default)]
struct YawCache(std::sync::Mutex<std::collections::HashMap<[u64; 7], Option<f64>>>);

impl Clone for YawCache {
    fn clone(&self) -> YawCache {
        YawCache::default()
    }
}

impl ObservedPoints {
    /// The observation's points more than 5 mm above the table top and over it — where the
    /// model holds objects fixed ([`Model::around`]), only those its background does not
    /// explain: what the modelled objects must.
    pub fn new(observation: &DepthImage, model: &Model) -> ObservedPoints {
        let camera = model.renderer.camera();
        let mut all = ObservedPoints::by_height(
            observation
                .back_project(camera)
                .into_iter()
                .filter(|p| p.z > 0.005 && model.table.overshoot(&p.xy()) == 0.0)
                .collect(),
            observation.clone(),
            HeightMap::new(observation, camera, &model.table).plateaus(),
        );
        for geometry in model.geometries.iter().filter(|g| g.cavity.is_some()) {
            if all.rims.iter().all(|(name, _)| *name != geometry.name) {
                let poses = rim_poses(&all.points, geometry, RIM_POSES);
                all.rims.push((geometry.name.clone(), poses));
            }
        }
        if model.fixed.is_empty() {
            return all;
        }
        let background = model.renderer.background();
        let mut rest = all
            .unexplained(background, model)
            .unwrap_or(ObservedPoints {
                points: Vec::new(),
                ..all.clone()
            });
        rest.plateaus = all.plateaus;
        rest.rims = all.rims;
        rest
    }

    fn by_height(
        mut points: Vec<Point3<f64>>,
        image: DepthImage,
        plateaus: Vec<Plateau>,
    ) -> ObservedPoints {
        points.sort_by(|a, b| a.z.total_cmp(&b.z));
        ObservedPoints {
            points,
            image,
            plateaus,
            rims: Vec::new(),
            yaws: YawCache::default(),
        }
    }

    /// Where a container of geometry `name` standing on the table shows its walls, best
    /// first (empty for a solid).
    pub fn rims(&self, name: &str) -> &[RimPose] {
        self.rims
            .iter()
            .find(|(n, _)| n == name)
            .map_or(&[], |(_, poses)| poses.as_slice())
    }

    /// The readings less than `tolerance` from height `z`.
    fn at_height(&self, z: f64, tolerance: f64) -> &[Point3<f64>] {
        let low = self.points.partition_point(|p| p.z <= z - tolerance);
        let high = self.points.partition_point(|p| p.z < z + tolerance);
        &self.points[low..high.max(low)]
    }

    /// Whether an object whose top centre is at `top` agrees with the observation: the reading
    /// at its pixel is its top (seen) or something nearer (hidden behind it); readings farther
    /// than its top, where it would have been seen, refute it.
    fn consistent(&self, top: &Point3<f64>, camera: &crate::sensor::Camera) -> bool {
        let Some((u, v, depth)) = camera.project(top) else {
            return false;
        };
        let (u, v) = (u.round(), v.round());
        if u < 0.0 || v < 0.0 {
            return false;
        }
        match self.image.get(u as u32, v as u32) {
            Some(observed) => (observed as f64) < depth + 0.015,
            None => true,
        }
    }

    /// The yaw (world frame, modulo `period`) of the top seen around `point`: the orientation
    /// of the smallest rectangle bounding the readings within `reach` of it at its height
    /// (±8 mm), chosen among 18 turns of a quarter turn and, for an oblong footprint, the half
    /// turn whose long side agrees with `half`'s. `None` with fewer than 6 readings there.
    fn yaw_around(
        &self,
        point: &Point3<f64>,
        reach: f64,
        half: nalgebra::Vector2<f64>,
        period: f64,
    ) -> Option<f64> {
        let key = [point.x, point.y, point.z, reach, half.x, half.y, period].map(f64::to_bits);
        let cached = self.yaws.0.lock().ok().and_then(|c| c.get(&key).copied());
        if let Some(yaw) = cached {
            return yaw;
        }
        let yaw = self.outline_yaw(point, reach, half, period);
        if let Ok(mut cache) = self.yaws.0.lock() {
            cache.insert(key, yaw);
        }
        yaw
    }

    /// What [`ObservedPoints::yaw_around`] answers, measured.
    fn outline_yaw(
        &self,
        point: &Point3<f64>,
        reach: f64,
        half: nalgebra::Vector2<f64>,
        period: f64,
    ) -> Option<f64> {
        let near: Vec<nalgebra::Point2<f64>> = self
            .at_height(point.z, 0.008)
            .iter()
            .filter(|p| (p.xy() - point.xy()).norm() < reach)
            .map(|p| p.xy())
            .collect();
        if near.len() < 6 {
            return None;
        }
        let (rectangle, angle) = smallest_rectangle(&near)?;
        let (size, quarter) = (rectangle.half, std::f64::consts::FRAC_PI_2);
        let oblong = (half.x - half.y).abs() > 0.1 * half.x.max(half.y);
        // The rectangle's sides along `angle`: its long side must lie along the footprint's.
        let turned = oblong && (size.x >= size.y) != (half.x >= half.y);
        let yaw = if turned { angle + quarter } else { angle };
        Some(yaw.rem_euclid(period))
    }

    /// A plateau whose rectangle fits in a container floor of half sides `floor` (with 2 cm
    /// to spare: noise and the window's blur), at random; `None` when none does.
    fn plateau_within(
        &self,
        floor: nalgebra::Vector2<f64>,
        rng: &mut impl Rng,
    ) -> Option<&Plateau> {
        let (long, short) = (floor.x.max(floor.y) + 0.02, floor.x.min(floor.y) + 0.02);
        let fitting: Vec<&Plateau> = self
            .plateaus
            .iter()
            .filter(|p| {
                p.area.half.x.max(p.area.half.y) <= long
                    && p.area.half.x.min(p.area.half.y) <= short
            })
            .collect();
        (!fitting.is_empty()).then(|| fitting[rng.random_range(0..fitting.len())])
    }

    /// The height above the table of the third-highest reading (two outliers aside); `None`
    /// when fewer than three readings are above the table.
    pub fn highest(&self) -> Option<f64> {
        let third = self.points.len().checked_sub(3)?;
        Some(self.points[third].z)
    }

    /// The points `rendered` (a hypothesis's depth image) does not explain: readings nearer
    /// than it by more than 3σ of the Kinect's noise and 1 cm — where an object the hypothesis
    /// lacks, or misplaces, is seen. `None` when fewer than 6 are.
    pub fn unexplained(&self, rendered: &DepthImage, model: &Model) -> Option<ObservedPoints> {
        let camera = model.renderer.camera();
        let kinect = crate::sensor::KinectNoise::default();
        let width = self.image.width() as usize;
        let points: Vec<Point3<f64>> = self
            .image
            .data()
            .iter()
            .zip(rendered.data())
            .enumerate()
            .filter(|(_, (z, r))| {
                let (z, r) = (**z as f64, **r as f64);
                z > 0.0 && (r <= 0.0 || z < r - (3.0 * kinect.sigma(r)).max(0.01))
            })
            .map(|(index, (z, _))| {
                camera.back_project((index % width) as f64, (index / width) as f64, *z as f64)
            })
            .filter(|p| p.z > 0.005 && model.table.overshoot(&p.xy()) == 0.0)
            .collect();
        (points.len() >= 6).then(|| ObservedPoints {
            rims: self.rims.clone(),
            ..ObservedPoints::by_height(points, self.image.clone(), self.plateaus.clone())
        })
    }

    /// How many there are.
    pub fn len(&self) -> usize {
        self.points.len()
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }

    /// A random point within `tolerance` of height `z`.
    fn near_height(&self, z: f64, tolerance: f64, rng: &mut impl Rng) -> Option<Point3<f64>> {
        let matching = self.at_height(z, tolerance);
        (!matching.is_empty()).then(|| matching[rng.random_range(0..matching.len())])
    }
}

/// `count` particles for `structure`. Each object is placed in parent-first order and drawn
/// again while it interpenetrates one placed before it or its top is out of view (up to 20
/// times, then kept: measurement will judge it).
pub fn initial_particles(
    structure: &Structure,
    model: &Model,
    count: usize,
    initialization: Initialization,
    estimate_yaw: bool,
    points: &ObservedPoints,
    rng: &mut impl Rng,
) -> Vec<Particle> {
    let n = model.objects.len();
    let order = structure.order();
    (0..count)
        .map(|_| {
            let mut poses = vec![Pose2::default(); n];
            let mut world = vec![None; n];
            for &i in &order {
                for _attempt in 0..20 {
                    poses[i] = sample_pose(
                        structure,
                        model,
                        i,
                        &world,
                        initialization,
                        estimate_yaw,
                        points,
                        rng,
                    );
                    world[i] = model.rest(structure.parents[i], &poses[i], &world);
                    if model.may_stand(i, &world) {
                        break;
                    }
                }
            }
            Particle {
                poses,
                log_likelihood: f64::NEG_INFINITY,
            }
        })
        .collect()
}

/// The heights above object `i`'s base of its own top and of the top of everything resting on
/// or in it (stacked straight up), own top first.
fn tops_above_base(structure: &Structure, model: &Model, i: usize) -> Vec<f64> {
    let mut tops = vec![model.geometries[i].size.z];
    let mut stack = vec![(i, 0.0)];
    while let Some((node, base)) = stack.pop() {
        for child in structure.children(node) {
            let Some(surface) = model.support(structure.parents[child]) else {
                continue;
            };
            let child_base = base + surface.z;
            tops.push(child_base + model.geometries[child].size.z);
            stack.push((child, child_base));
        }
    }
    tops
}

/// A partial reset: object `i` of a particle drawn afresh (what rests on it moves along),
/// the others kept; left as it was when 10 draws all interpenetrate.
#[allow(clippy::too_many_arguments)]
pub fn redraw_object(
    particle: &mut Particle,
    structure: &Structure,
    model: &Model,
    i: usize,
    initialization: Initialization,
    estimate_yaw: bool,
    points: &ObservedPoints,
    rng: &mut impl Rng,
) {
    let before = particle.poses[i];
    let mut world = Vec::with_capacity(particle.poses.len());
    model.world_poses(structure, &particle.poses, &mut world);
    let below = world.clone();
    for _ in 0..10 {
        particle.poses[i] = sample_pose(
            structure,
            model,
            i,
            &below,
            initialization,
            estimate_yaw,
            points,
            rng,
        );
        model.world_poses(structure, &particle.poses, &mut world);
        if model.admissible(&world) {
            return;
        }
    }
    particle.poses[i] = before;
}

/// A container's pose in its support frame `frame` where its walls are seen: the
/// best-supported of `rims` in half the draws, any of them in the rest, a few millimetres and
/// hundredths of a radian apart.
fn at_rim<R: Rng>(
    rims: &[RimPose],
    frame: &Isometry3<f64>,
    period: Option<f64>,
    rng: &mut R,
) -> Pose2 {
    let k = if rng.random_bool(0.5) {
        0
    } else {
        rng.random_range(0..rims.len())
    };
    let jitter = |rng: &mut R| rng.random_range(-0.004..0.004);
    let centre = Point3::new(
        rims[k].centre.x + jitter(rng),
        rims[k].centre.y + jitter(rng),
        frame.translation.vector.z,
    );
    let local = frame.inverse_transform_point(&centre);
    let mut pose = Pose2::new(local.x, local.y, 0.0);
    if let Some(period) = period {
        let parent_yaw = frame.rotation.euler_angles().2;
        let yaw = rims[k].yaw - parent_yaw + rng.random_range(-0.03..0.03);
        pose.yaw = (yaw + period / 2.0).rem_euclid(period) - period / 2.0;
    }
    pose
}

#[allow(clippy::too_many_arguments)]
fn sample_pose<R: Rng>(
    structure: &Structure,
    model: &Model,
    i: usize,
    world: &[Option<Isometry3<f64>>],
    initialization: Initialization,
    estimate_yaw: bool,
    points: &ObservedPoints,
    rng: &mut R,
) -> Pose2 {
    let parent = structure.parents[i];
    let Some(surface) = model.support(parent) else {
        return Pose2::default();
    };
    let period = model.geometries[i].yaw_period().filter(|_| estimate_yaw);
    let yaw = period.map_or(0.0, |period| rng.random_range(-period / 2.0..period / 2.0));
    let mut pose = Pose2::new(0.0, 0.0, yaw);
    // The parent's support frame, for the data-driven start's conversion into it.
    let frame = model.support_frame(parent, world);
    let half = match parent {
        Parent::Table | Parent::In(_) => {
            (surface.area.half - model.geometries[i].outline.rotated_half(yaw)).map(|h| h.max(0.0))
        }
        _ => surface.area.half,
    };
    let uniform = |rng: &mut R, pose: &mut Pose2| {
        pose.x = rng.random_range(-half.x..=half.x);
        pose.y = rng.random_range(-half.y..=half.y);
    };
    if let (Initialization::DataDriven, Some(frame), Some(floor)) =
        (initialization, frame, model.geometries[i].cavity)
    {
        let rims = points.rims(&model.geometries[i].name);
        if parent == Parent::Table && !rims.is_empty() && rng.random_bool(0.5) {
            let mut pose = at_rim(rims, &frame, period, rng);
            model.clamp(i, parent, &mut pose);
            return pose;
        }
        // A shallow container's floor, seen from above, is a low plateau: half the draws
        // centre the container on one that fits in it, turned as its rectangle is. (A deep
        // one's walls hide the near part of its floor: what is seen of it lies off-centre, and
        // its rim is the better cue.)
        let shallow = model.geometries[i].size.z <= SHALLOW;
        if shallow && rng.random_bool(0.5) {
            if let Some(plateau) = points.plateau_within(floor.area.half, rng) {
                let jitter = |rng: &mut R| rng.random_range(-0.01..0.01);
                let centre = Point3::new(
                    plateau.area.centre.x + jitter(rng),
                    plateau.area.centre.y + jitter(rng),
                    frame.translation.vector.z,
                );
                let local = frame.inverse_transform_point(&centre);
                pose.x = local.x;
                pose.y = local.y;
                if let Some(period) = period {
                    // The plateau's long side lies along the floor's long side.
                    let turned = (plateau.area.half.x >= plateau.area.half.y)
                        != (floor.area.half.x >= floor.area.half.y);
                    let world_yaw = plateau.yaw
                        + if turned {
                            std::f64::consts::FRAC_PI_2
                        } else {
                            0.0
                        }
                        + rng.random_range(-0.05..0.05);
                    let parent_yaw = frame.rotation.euler_angles().2;
                    pose.yaw =
                        (world_yaw - parent_yaw + period / 2.0).rem_euclid(period) - period / 2.0;
                }
                model.clamp(i, parent, &mut pose);
                return pose;
            }
        }
    }
    match (initialization, frame) {
        // A quarter of data-driven draws are uniform where the object would be seen at its top
        // or hidden behind something: readings show where objects are, but not where hidden
        // ones are.
        (Initialization::DataDriven, Some(frame)) if rng.random_bool(0.25) || points.is_empty() => {
            let camera = model.renderer.camera();
            for _ in 0..50 {
                uniform(rng, &mut pose);
                let top = frame * Point3::new(pose.x, pose.y, model.geometries[i].size.z);
                if points.consistent(&top, camera) {
                    break;
                }
            }
        }
        (Initialization::DataDriven, Some(frame)) => {
            // Readings of the object's own top, or — when that is hidden, as under a stack —
            // of the top of something resting on it, which lies over its support.
            let tops = tops_above_base(structure, model, i);
            let base_z = frame.translation.vector.z;
            let first = if tops.len() > 1 && rng.random_bool(0.5) {
                rng.random_range(1..tops.len())
            } else {
                0
            };
            let found = std::iter::once(first)
                .chain(0..tops.len())
                .find_map(|k| Some((k, points.near_height(base_z + tops[k], 0.008, rng)?)));
            if let (Some(period), Some((_, point))) = (period, found) {
                // The object's own top is seen — or, under a stack, the top over it, which
                // people stack in line more often than not: the outline there says its yaw, in
                // half the draws (the others keep the uniform yaw, for tops that mislead).
                let footprint = model.geometries[i].footprint.half;
                let seen = rng
                    .random_bool(0.5)
                    .then(|| points.yaw_around(&point, 2.0 * footprint.norm(), footprint, period))
                    .flatten();
                if let Some(world_yaw) = seen {
                    let parent_yaw = frame.rotation.euler_angles().2;
                    let noise: f64 = rng.random_range(-0.05..0.05);
                    pose.yaw = (world_yaw - parent_yaw + noise + period / 2.0).rem_euclid(period)
                        - period / 2.0;
                }
            }
            let found = found.map(|(_, point)| point);
            let half = model.geometries[i].outline.rotated_half(pose.yaw);
            match found {
                Some(point) => {
                    // The reading is somewhere on the object's top (or over it): its centre is
                    // within most of half a footprint of it.
                    let spread = half * 0.8;
                    let centre = Point3::new(
                        point.x + rng.random_range(-spread.x..=spread.x),
                        point.y + rng.random_range(-spread.y..=spread.y),
                        frame.translation.vector.z,
                    );
                    let local = frame.inverse_transform_point(&centre);
                    pose.x = local.x;
                    pose.y = local.y;
                }
                None => uniform(rng, &mut pose),
            }
        }
        _ => uniform(rng, &mut pose),
    }
    if parent == Parent::Table {
        // Keep objects on the part of the table the camera sees.
        let camera = model.renderer.camera();
        for _ in 0..20 {
            let seen = camera
                .project(&Point3::new(pose.x, pose.y, 0.0))
                .is_some_and(|(u, v, _)| {
                    u >= 0.0
                        && v >= 0.0
                        && u < camera.intrinsics.width as f64
                        && v < camera.intrinsics.height as f64
                });
            if seen {
                break;
            }
            uniform(rng, &mut pose);
        }
    }
    model.clamp(i, parent, &mut pose);
    pose
}
