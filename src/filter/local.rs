//! Local re-estimation: a big belief's estimate mended where it fails, with the rest of the
//! scene held fixed.
//!
//! Ten objects touching on a table form one group ([`super::groups`]): its belief's graphs are
//! too many to enumerate and its particles live in thirty dimensions, so the search settles
//! with most objects right and one or two stacks wrong — a can put on a box where the box
//! stands alone and the can beside it. Yet pixels interact only where objects do: the
//! objects near what the estimate leaves unexplained (the residual, as [`super::fit`] finds
//! it), with whatever stands on or under them, are a small problem of their own once every
//! other object stays where the estimate has it. So the residual's stacks get a belief of
//! their own over the other objects drawn into the background ([`Model::around`]: they hide
//! and are hidden as in the image, and the moving objects may not enter them), whose graphs
//! are few enough to enumerate and weigh; its best sample, put back into the whole scene and
//! polished, replaces the estimate's wherever it explains the image better. The belief of
//! the whole stays the judge: the mended sample enters it as a graph like any move's.

use super::belief::Belief;
use super::factored::IDLE_PIXELS;
use super::fit::residual_pixels;
use super::hypotheses::{Parent, Structure};
use super::model::{FilterConfig, Model};
use super::polish::polish;
use super::refine::{score_particles, Search};
use super::Particle;
use nalgebra::Point2;

/// A belief of at least this many objects mends its estimate locally.
pub(super) const LOCAL_MIN: usize = 3;

/// Objects a local re-estimate moves at most (a single stack may exceed it).
const MOVING: usize = 4;

/// A residual of fewer pixels is noise along edges, not a misplaced object.
const MIN_PIXELS: usize = 8;

/// An object is near a residual point within this distance (m) beyond half its footprint's
/// diagonal.
const NEAR: f64 = 0.02;

impl Search<'_> {
    /// `best` (a particle of `structure`) with part of its scene re-estimated around the rest,
    /// when that explains the image better. Where the estimate leaves part of the image
    /// unexplained, the part is the stacks nearest its residual and the object it shows least
    /// of; where it explains the image (`good`), the next stacks of [`Search::second_looks`]
    /// none of whose objects is in `looked` (which gains them). `None` when there is nothing
    /// to move, every object would move, or no better reading was found. `left`: seconds the
    /// caller may still spend.
    pub fn mend(
        &self,
        structure: &Structure,
        best: &Particle,
        good: bool,
        looked: &mut Vec<usize>,
        left: Option<f64>,
        seed: u64,
    ) -> Option<(Structure, Particle)> {
        let mut world = Vec::new();
        self.model.world_poses(structure, &best.poses, &mut world);
        let moving = if good {
            let moving = self.second_looks(structure, &world, looked)?;
            looked.extend(&moving);
            moving
        } else {
            self.moving(structure, &world)?
        };
        self.reestimate(structure, best, &world, &moving, left, seed)
    }

    /// The stacks an estimate that explains the image may still have wrong, in the order they
    /// are looked at again, none holding an object of `looked`: first those of the containers
    /// that hold something — a box beside a tray read as in it, the tray moved to hold it (its
    /// floor lifts the box by 5 mm), shows no residual — then, apart, every stack of two or
    /// more objects, with the stack of the object the estimate shows least of (an object
    /// hidden somewhere may belong under or on one): from above, a box lying on a block and a
    /// block standing on a box show tops at one height, and a stack's order or which stack a
    /// hidden block tops leaves no residual either. The first stacks of one kind while they
    /// number at most [`MOVING`] objects; `None` when there are none or they are every object.
    fn second_looks(
        &self,
        structure: &Structure,
        world: &[Option<nalgebra::Isometry3<f64>>],
        looked: &[usize],
    ) -> Option<Vec<usize>> {
        let placed = self.model.placed(structure);
        let stacks: Vec<Vec<usize>> = stacks(structure, &placed)
            .into_iter()
            .filter(|s| !s.iter().any(|i| looked.contains(i)))
            .collect();
        let holding = |stack: &Vec<usize>| {
            stack
                .iter()
                .any(|i| matches!(structure.parents[*i], Parent::In(_)))
        };
        let containers: Vec<&Vec<usize>> = stacks.iter().filter(|s| holding(s)).collect();
        let kind: Vec<&Vec<usize>> = if containers.is_empty() {
            let mut towers: Vec<&Vec<usize>> = stacks.iter().filter(|s| s.len() > 1).collect();
            if towers.is_empty() {
                return None;
            }
            // The least-seen object alone on its support goes with the first tower.
            let hidden = least_seen(world, self.model);
            if let Some(alone) = stacks.iter().find(|s| s.len() == 1 && Some(s[0]) == hidden) {
                towers.insert(1, alone);
            }
            towers
        } else {
            containers
        };
        let mut moving: Vec<usize> = Vec::new();
        for stack in kind {
            if moving.is_empty() || moving.len() + stack.len() <= MOVING {
                moving.extend(stack);
            }
        }
        moving.sort_unstable();
        (!moving.is_empty() && moving.len() < placed.len()).then_some(moving)
    }

    /// `best` with the `moving` objects re-estimated by a belief of their own around the rest
    /// of `world`, polished in the whole scene; `None` unless that is better.
    fn reestimate(
        &self,
        structure: &Structure,
        best: &Particle,
        world: &[Option<nalgebra::Isometry3<f64>>],
        moving: &[usize],
        left: Option<f64>,
        seed: u64,
    ) -> Option<(Structure, Particle)> {
        let around = self.model.around(moving, world);
        let config = FilterConfig {
            seed,
            time_limit: left,
            ..self.config.clone()
        };
        let mut local = Belief::new(around, config, self.likelihood.observation().clone()).ok()?;
        local.run(|_| {});
        let (part, sample) = local.best_particle()?;
        let mut mended = structure.clone();
        let mut particle = best.clone();
        for (k, &i) in moving.iter().enumerate() {
            mended.parents[i] = match part.parents[k] {
                Parent::On(j) => Parent::On(moving[j]),
                Parent::In(j) => Parent::In(moving[j]),
                other => other,
            };
            particle.poses[i] = sample.poses[k];
        }
        score_particles(
            self.model,
            self.likelihood,
            &mended,
            std::slice::from_mut(&mut particle),
        );
        if !particle.log_likelihood.is_finite() {
            return None;
        }
        polish(
            self.model,
            self.likelihood,
            &mended,
            &mut particle,
            self.config.estimate_yaw,
        );
        (particle.log_likelihood > best.log_likelihood).then_some((mended, particle))
    }

    /// The objects to re-estimate: whole stacks (an object with all it stands on and all that
    /// stands on it), those with the most residual points near them first, while they number
    /// at most [`MOVING`]; `None` when the residual is too small or every object would move.
    fn moving(
        &self,
        structure: &Structure,
        world: &[Option<nalgebra::Isometry3<f64>>],
    ) -> Option<Vec<usize>> {
        let rendered = self.model.render_world(world);
        let observed = self.likelihood.observation();
        let residual = residual_pixels(
            observed,
            rendered.depth(),
            self.config.likelihood.model_sigma(),
        );
        if residual.len() < MIN_PIXELS {
            return None;
        }
        let camera = self.model.renderer.camera();
        let width = observed.width() as usize;
        let points: Vec<Point2<f64>> = residual
            .iter()
            .map(|&index| {
                let z = observed.data()[index] as f64;
                camera
                    .back_project((index % width) as f64, (index / width) as f64, z)
                    .xy()
            })
            .collect();
        let placed = self.model.placed(structure);
        let mut near = vec![0usize; self.model.objects.len()];
        for &i in &placed {
            let Some(pose) = world[i] else { continue };
            let centre = Point2::from(pose.translation.vector.xy());
            let reach = self.model.geometries[i].size.xy().norm() / 2.0 + NEAR;
            near[i] = points
                .iter()
                .filter(|p| (*p - centre).norm() < reach)
                .count();
        }
        let stacks = stacks(structure, &placed);
        let mut scored: Vec<(usize, &Vec<usize>)> = stacks
            .iter()
            .map(|s| (s.iter().map(|i| near[*i]).sum(), s))
            .filter(|(n, _)| *n > 0)
            .collect();
        scored.sort_by_key(|s| std::cmp::Reverse(s.0));
        let mut moving: Vec<usize> = Vec::new();
        // What the estimate shows least of may be what belongs where its residual is: an
        // object parked out of sight while its real pixels go unexplained.
        if let Some(idle) = least_seen(world, self.model) {
            moving.extend(
                stacks
                    .iter()
                    .find(|s| s.contains(&idle))
                    .into_iter()
                    .flatten(),
            );
        }
        for (_, stack) in scored {
            if moving.is_empty()
                || (moving.len() + stack.len() <= MOVING && !moving.contains(&stack[0]))
            {
                moving.extend(stack);
            }
        }
        moving.sort_unstable();
        (!moving.is_empty() && moving.len() < placed.len()).then_some(moving)
    }
}

/// The placed object the estimate shows fewest pixels of, if fewer than [`IDLE_PIXELS`].
fn least_seen(world: &[Option<nalgebra::Isometry3<f64>>], model: &Model) -> Option<usize> {
    model
        .shown_pixels(world)
        .into_iter()
        .enumerate()
        .filter_map(|(i, shown)| shown.filter(|s| *s < IDLE_PIXELS).map(|s| (s, i)))
        .min()
        .map(|(_, i)| i)
}

/// The placed objects of `structure` grouped by the object on the table under them.
fn stacks(structure: &Structure, placed: &[usize]) -> Vec<Vec<usize>> {
    let root = |mut i: usize| {
        while let Parent::On(p) | Parent::In(p) = structure.parents[i] {
            i = p;
        }
        i
    };
    let mut stacks: Vec<(usize, Vec<usize>)> = Vec::new();
    for &i in placed {
        let r = root(i);
        match stacks.iter_mut().find(|(s, _)| *s == r) {
            Some((_, members)) => members.push(i),
            None => stacks.push((r, vec![i])),
        }
    }
    stacks.into_iter().map(|(_, m)| m).collect()
}
