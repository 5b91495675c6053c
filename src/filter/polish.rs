//! Polish: coordinate ascent on one particle's poses, so that graphs are compared at their
//! optimum and not at whatever their clouds happened to reach.
//!
//! A graph move ([`super::refine`]) asks whether a neighbour explains the image better than
//! the MAP. Both answers come from short stochastic searches, and a neighbour's cloud that
//! stopped a few millimetres off its optimum loses by hundreds of log-units to a wrong graph
//! whose cloud has settled: a stack turned over is found, then lost to the graph it should
//! have replaced. Polishing both best particles — objects on the same support trading places
//! (two stacks each standing where the other should), then each object in turn stepped along
//! x, y and (where it has one) yaw, from coarse to fine steps, and each support stepped alone
//! too, what rests on it kept where it stands in the world (a box a few centimetres off under
//! a can the image pins cannot move with its load), sweeping again while a step moved
//! something (up to a few sweeps a step size), keeping every step that raises the
//! likelihood — costs a few hundred renders and makes the comparison one of optima.

use super::hypotheses::Structure;
use super::likelihood::Likelihood;
use super::model::Model;
use super::Particle;

/// Steps in x and y (metres) and yaw (radians), coarse to fine.
const STEPS: [(f64, f64); 4] = [(0.008, 0.08), (0.004, 0.04), (0.002, 0.02), (0.001, 0.01)];

/// Sweeps over the objects at most per step size, while one still moves: a start a few
/// centimetres or a tenth of a turn off climbs all the way.
const SWEEPS: usize = 4;

/// Raises `particle`'s likelihood under `structure` by coordinate ascent (see the module's
/// documentation); its `log_likelihood` is kept current. A particle that is not admissible
/// stays as it is.
pub fn polish(
    model: &Model,
    likelihood: &Likelihood,
    structure: &Structure,
    particle: &mut Particle,
    estimate_yaw: bool,
) {
    let mut workspace = model.renderer.workspace();
    let (mut world, mut placements) = (Vec::new(), Vec::new());
    let mut score = |poses: &[crate::scene::Pose2]| {
        model.world_poses(structure, poses, &mut world);
        if !model.admissible(&world) {
            return f64::NEG_INFINITY;
        }
        model.placements(&world, &mut placements);
        model.renderer.render(&placements, &mut workspace);
        likelihood.score(&workspace)
    };
    particle.log_likelihood = score(&particle.poses);
    if !particle.log_likelihood.is_finite() {
        return;
    }
    let placed = model.placed(structure);
    // Two stacks of the same graph stood in each other's places is a whole-stack error no
    // small step mends: objects on the same support trade places first.
    for (k, &i) in placed.iter().enumerate() {
        for &j in &placed[k + 1..] {
            if structure.parents[i] != structure.parents[j] {
                continue;
            }
            let mut poses = particle.poses.clone();
            poses.swap(i, j);
            model.clamp(i, structure.parents[i], &mut poses[i]);
            model.clamp(j, structure.parents[j], &mut poses[j]);
            let value = score(&poses);
            if value > particle.log_likelihood {
                particle.poses = poses;
                particle.log_likelihood = value;
            }
        }
    }
    // A support under a column the image pins (a box under a can whose top is seen) is
    // stepped on its own too, what rests on it held where it stands: stepping it with its
    // load moves the column off its pixels, so a box a few centimetres off under a
    // well-placed stack is a local optimum no carried step leaves.
    let steps: Vec<(usize, bool)> = placed
        .iter()
        .map(|&i| (i, false))
        .chain(
            placed
                .iter()
                .filter(|&&i| structure.children(i).next().is_some())
                .map(|&i| (i, true)),
        )
        .collect();
    for (step, turn) in STEPS {
        // A turn of 0 steps no yaw: where yaw is not estimated.
        let turn = if estimate_yaw { turn } else { 0.0 };
        for _ in 0..SWEEPS {
            let mut moved = false;
            for &(i, alone) in &steps {
                moved |= step_object(
                    model,
                    likelihood,
                    structure,
                    particle,
                    i,
                    (step, turn),
                    alone,
                );
            }
            if !moved {
                break;
            }
        }
    }
    particle.log_likelihood = score(&particle.poses);
}

/// Object `i`, with what it carries (or, when `alone`, by itself: what rests on it directly
/// keeps its place in the world, as far as its support allows), stepped by ±`step` in x and y
/// and (where it has one, and `turn` is not 0) ±`turn` in yaw, each step that raises the
/// likelihood kept; whether one did. The other objects do not move, so they are drawn once, as
/// the base the moving ones are drawn and scored over ([`crate::render::Renderer::render_over`]): a step costs the moving objects'
/// pixels, not the scene's.
fn step_object(
    model: &Model,
    likelihood: &Likelihood,
    structure: &Structure,
    particle: &mut Particle,
    i: usize,
    (step, turn): (f64, f64),
    alone: bool,
) -> bool {
    let moving = structure.carried(i);
    let children: Vec<usize> = if alone {
        structure.children(i).collect()
    } else {
        Vec::new()
    };
    let mut world = Vec::new();
    model.world_poses(structure, &particle.poses, &mut world);
    let mut fixed = world.clone();
    for &m in &moving {
        fixed[m] = None;
    }
    let base = model.render_world(&fixed);
    let base_score = likelihood.score(&base);
    let (mut layer, mut placements) = (base.layer(), Vec::new());
    let mut score = |world: &[Option<nalgebra::Isometry3<f64>>]| {
        if !moving.iter().all(|&m| model.may_stand(m, world)) {
            return f64::NEG_INFINITY;
        }
        model.placements_of(&moving, world, &mut placements);
        model.renderer.render_over(&base, &placements, &mut layer);
        likelihood.score_over(&base, base_score, &layer)
    };
    let mut current = score(&world);
    let start = current;
    // Where the particle stands: what a support stepped alone holds in place.
    let mut standing = if alone { world.clone() } else { Vec::new() };
    let turns = turn != 0.0 && model.geometries[i].yaw_period().is_some();
    let moves = [
        (step, 0.0, 0.0),
        (-step, 0.0, 0.0),
        (0.0, step, 0.0),
        (0.0, -step, 0.0),
        (0.0, 0.0, turn),
        (0.0, 0.0, -turn),
    ];
    for (dx, dy, dyaw) in moves {
        if dyaw != 0.0 && !turns {
            continue;
        }
        let mut poses = particle.poses.clone();
        poses[i].x += dx;
        poses[i].y += dy;
        poses[i].yaw += dyaw;
        model.clamp(i, structure.parents[i], &mut poses[i]);
        hold(model, structure, &mut poses, i, &children, &standing);
        model.world_poses(structure, &poses, &mut world);
        let value = score(&world);
        if value > current {
            particle.poses = poses;
            current = value;
            if alone {
                standing.clone_from(&world);
            }
        }
    }
    current > start
}

/// `poses` with each of `children` (resting on object `i`, whose pose in `poses` has moved)
/// given the pose on `i`'s new support frame that keeps it where `world` has it, clamped to
/// the support.
fn hold(
    model: &Model,
    structure: &Structure,
    poses: &mut [crate::scene::Pose2],
    i: usize,
    children: &[usize],
    world: &[Option<nalgebra::Isometry3<f64>>],
) {
    if children.is_empty() {
        return;
    }
    let mut moved = world.to_vec();
    moved[i] = model.rest(structure.parents[i], &poses[i], world);
    for &c in children {
        let (Some(old), Some(frame)) =
            (world[c], model.support_frame(structure.parents[c], &moved))
        else {
            continue;
        };
        let local = frame.inverse() * old;
        let t = local.translation.vector;
        poses[c] = crate::scene::Pose2::new(t.x, t.y, local.rotation.euler_angles().2);
        model.clamp(c, structure.parents[c], &mut poses[c]);
    }
}
