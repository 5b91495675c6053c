//! Graph moves from the MAP: a local search over scene graphs that every belief runs once it
//! has settled, at every scene size.
//!
//! A belief over many graphs spends its particles thinly: the true graph's cloud may not have
//! found all its objects before a wrong graph, whose cloud did, outscores it and the true one is
//! pruned. Most such misses are one move from the truth (an object parked on a stack or in a
//! container while its real pixels on the table go unexplained; a stack's order turned
//! over). So once settled, each graph one move away ([`hypotheses::neighbours`]) starts from
//! the MAP's best particle — the objects the move leaves in place keep their poses; the moved
//! ones, in half the particles, stay where they stood in the world (a stack turned over keeps
//! its column, an object dropped from a stack lands below where it was), in the others are
//! drawn afresh from the observed points (where the image shows them), and what they rested on
//! or in is drawn afresh too in a quarter (a container that held a moved object was placed to
//! explain it); a container whose contents the move changes also starts where its walls are
//! seen ([`super::rim`]) — and runs a short local search of its own. Neighbours whose best particle
//! beats the MAP's best, or comes within a few tempered log-units of it (the image cannot tell
//! them apart), enter the belief, to be weighed against it by evidence like any graph.
//!
//! [`hypotheses::neighbours`]: super::hypotheses::neighbours

use super::hypotheses::{exchanged, swapped, ClassKey, Parent, Structure};
use super::initialize::{redraw_object, ObservedPoints};
use super::likelihood::Likelihood;
use super::model::{FilterConfig, Model, SHOWN_DEPTH};
use super::polish::polish;
use super::{diffuse, Particle};
use crate::scene::Pose2;
use nalgebra::{Isometry3, Point3};
use rand::rngs::ChaCha8Rng;
use rand::{RngExt, SeedableRng};
use rayon::prelude::*;
use std::collections::HashSet;

/// Neighbours entering the belief at most per search.
const ENTRANTS: usize = 3;

/// Particles each neighbour's local search holds.
const PARTICLES: usize = 24;

/// Neighbours whose local search goes on past its start: those whose best start is likeliest.
/// A start already stands the moved objects where the image shows them or where they stood,
/// and the search's steps (6 mm and finer) cannot carry an object far, so a neighbour whose
/// start trails these many others' is not the one to find; at ten objects, a hundred and fifty
/// neighbours would each cost a whole search and a polish.
const SEARCHED: usize = 24;

/// Neighbours of the MAP whose best particle, with the prior's odds against the MAP's
/// ([`Structure::log_prior`]), comes within this many tempered log-units of the MAP's enter
/// the belief.
const MOVE_MARGIN: f64 = 3.0;

/// Draws of a pose for a hidden object where the rest of the scene hides it
/// ([`Search::hide`]).
const HIDING_DRAWS: usize = 48;

/// Draws per object when [`Search::relocate`] moves it to unexplained points.
const RELOCATIONS: usize = 12;

/// Diffusion steps of a local search (metres): coarse to fine, one round each.
const STEPS: [f64; 4] = [0.006, 0.004, 0.002, 0.001];

/// Renders and scores particles of `structure` against the observation (in parallel); a sample
/// that is not admissible scores −∞.
pub fn score_particles(
    model: &Model,
    likelihood: &Likelihood,
    structure: &Structure,
    particles: &mut [Particle],
) {
    particles.par_iter_mut().for_each_init(
        || (model.renderer.workspace(), Vec::new(), Vec::new()),
        |(workspace, world, placements), particle: &mut Particle| {
            model.world_poses(structure, &particle.poses, world);
            if !model.admissible(world) {
                particle.log_likelihood = f64::NEG_INFINITY;
                return;
            }
            model.placements(world, placements);
            model.renderer.render(placements, workspace);
            particle.log_likelihood = likelihood.score(workspace);
        },
    );
}

/// What the local search needs of a belief.
pub struct Search<'a> {
    /// The fixed world.
    pub model: &'a Model,
    /// The measurement.
    pub likelihood: &'a Likelihood,
    /// The observed points the moved objects are drawn from.
    pub points: &'a ObservedPoints,
    /// The filter's settings (initialization, yaw).
    pub config: &'a FilterConfig,
}

impl Search<'_> {
    /// The candidates whose local search's best particle comes within [`MOVE_MARGIN`]
    /// tempered log-units (at `temperature`, prior odds counted) of `best` — the MAP graph
    /// `from`'s best particle — or beats it, best first, at most [`ENTRANTS`], each with its
    /// particles (most likely first). Every candidate's starts are scored; the [`SEARCHED`]
    /// with the likeliest search on. A neighbour as good as the MAP enters too: the image
    /// cannot tell them apart (a block on one of two stacks hidden behind a box), and the
    /// posterior must say so.
    pub fn good_moves(
        &self,
        from: &Structure,
        best: &Particle,
        candidates: Vec<Structure>,
        temperature: f64,
        seed: u64,
    ) -> Vec<(Structure, Vec<Particle>)> {
        let mut world = Vec::new();
        self.model.world_poses(from, &best.poses, &mut world);
        let hidden: Vec<bool> = self
            .model
            .shown_pixels(&world)
            .iter()
            .map(|shown| *shown == Some(0))
            .collect();
        let mut started: Vec<(Structure, Vec<Particle>, ChaCha8Rng)> = candidates
            .into_par_iter()
            .enumerate()
            .map(|(k, candidate)| {
                let mut rng = ChaCha8Rng::seed_from_u64(seed ^ (k as u64 + 1));
                let mut particles = self.starts(from, best, &candidate, &hidden, &mut rng);
                score_particles(self.model, self.likelihood, &candidate, &mut particles);
                (candidate, particles, rng)
            })
            .collect();
        let top = |particles: &[Particle]| {
            particles
                .iter()
                .map(|p| p.log_likelihood)
                .fold(f64::NEG_INFINITY, f64::max)
        };
        started.sort_by(|a, b| top(&b.1).total_cmp(&top(&a.1)));
        // Identical objects are interchangeable, so a class is searched once — but which of
        // them moves decides where its search starts (the block that stands where the image
        // shows a box's top, not the first block), so each labelling's start was scored and
        // the class's best goes on.
        let mut classes: HashSet<ClassKey> = HashSet::new();
        started
            .retain(|(candidate, _, _)| classes.insert(candidate.class_key(&self.model.objects)));
        started.truncate(SEARCHED);
        // Compared as tempered log-posteriors: what the prior adds, in likelihood units.
        let odds = |s: &Structure| (s.log_prior() - from.log_prior()) * temperature;
        let margin = MOVE_MARGIN * temperature;
        let mut found: Vec<(Structure, Vec<Particle>)> = started
            .into_par_iter()
            .map(|(candidate, particles, mut rng)| {
                let particles = self.local_search(&candidate, particles, &mut rng);
                (candidate, particles)
            })
            .filter(|(candidate, particles)| {
                particles.first().is_some_and(|p| {
                    p.log_likelihood + odds(candidate) > best.log_likelihood - margin
                })
            })
            .collect();
        let posterior = |(s, p): &(Structure, Vec<Particle>)| p[0].log_likelihood + odds(s);
        found.sort_by(|a, b| posterior(b).total_cmp(&posterior(a)));
        found.truncate(ENTRANTS);
        found
    }

    /// `best` (a particle of `structure`) with one object moved to where the image shows
    /// something `best` does not explain, when that explains the image better: an object
    /// parked where nothing sees it (behind a tall box, past the table's far edge in view)
    /// while its real pixels go unexplained is a local optimum no small step leaves. Each
    /// object in turn is drawn [`RELOCATIONS`] times from the unexplained points, the best draw
    /// polished; the best improvement, if any, is returned.
    pub fn relocate(&self, structure: &Structure, best: &Particle, seed: u64) -> Option<Particle> {
        let rendered = self.model.render_poses(structure, &best.poses);
        let unexplained = self.points.unexplained(rendered.depth(), self.model)?;
        let mut found: Vec<Particle> = self
            .model
            .placed(structure)
            .into_par_iter()
            .enumerate()
            .filter_map(|(k, i)| {
                let mut rng = ChaCha8Rng::seed_from_u64(seed ^ (k as u64 + 1));
                let draws: Vec<Particle> = (0..RELOCATIONS)
                    .map(|_| {
                        let mut particle = best.clone();
                        self.redraw(&mut particle, structure, i, &unexplained, &mut rng);
                        particle
                    })
                    .collect();
                self.better_polished(structure, draws, best)
            })
            .collect();
        found.extend(self.replace_containers(structure, best));
        found.sort_by(|a, b| b.log_likelihood.total_cmp(&a.log_likelihood));
        found.into_iter().next()
    }

    /// `best` with a container standing on the table moved to where its walls are seen,
    /// holding what it holds where that stands, polished, when that explains the image
    /// better (a tray left where it is not, its walls' pixels unexplained, is a thin
    /// residual that no small step mends).
    fn replace_containers(&self, structure: &Structure, best: &Particle) -> Option<Particle> {
        let mut world = Vec::new();
        self.model.world_poses(structure, &best.poses, &mut world);
        let placed: Vec<Particle> = self
            .model
            .placed(structure)
            .into_iter()
            .filter(|c| structure.parents[*c] == Parent::Table)
            .flat_map(|c| self.rim_placements(structure, best, c, &world))
            .collect();
        self.better_polished(structure, placed, best)
    }

    /// The likeliest of `draws` (particles of `structure`), polished, when it beats `best`.
    fn better_polished(
        &self,
        structure: &Structure,
        mut draws: Vec<Particle>,
        best: &Particle,
    ) -> Option<Particle> {
        score_particles(self.model, self.likelihood, structure, &mut draws);
        let mut top = draws
            .into_iter()
            .max_by(|a, b| a.log_likelihood.total_cmp(&b.log_likelihood))?;
        polish(
            self.model,
            self.likelihood,
            structure,
            &mut top,
            self.config.estimate_yaw,
        );
        (top.log_likelihood > best.log_likelihood).then_some(top)
    }

    /// A short search of `candidate`'s poses from its scored starts ([`Search::starts`]): rounds
    /// of keeping the better half and diffusing, the best polished.
    fn local_search(
        &self,
        candidate: &Structure,
        mut particles: Vec<Particle>,
        rng: &mut ChaCha8Rng,
    ) -> Vec<Particle> {
        for sigma in STEPS {
            particles.sort_by(|a, b| b.log_likelihood.total_cmp(&a.log_likelihood));
            let half = PARTICLES / 2;
            for k in half..PARTICLES {
                let mut copy = particles[k - half].clone();
                diffuse::diffuse(
                    &mut copy,
                    candidate,
                    self.model,
                    sigma,
                    self.config.estimate_yaw,
                    rng,
                );
                particles[k] = copy;
            }
            score_particles(
                self.model,
                self.likelihood,
                candidate,
                &mut particles[half..],
            );
        }
        particles.sort_by(|a, b| b.log_likelihood.total_cmp(&a.log_likelihood));
        if let Some(first) = particles.first_mut() {
            polish(
                self.model,
                self.likelihood,
                candidate,
                first,
                self.config.estimate_yaw,
            );
        }
        particles
    }

    /// The local search's first particles, copies of `best` with the objects whose parent
    /// changed placed anew: in even ones where they stood in the world (or, for two objects
    /// trading places, where the other stood); in odd ones drawn from the observed points — in
    /// every other odd one with what they rested on or in before drawn afresh too, in the rest
    /// from the points `best` leaves unexplained (where a moved object is seen and `best` has
    /// nothing).
    fn starts(
        &self,
        from: &Structure,
        best: &Particle,
        candidate: &Structure,
        hidden: &[bool],
        rng: &mut ChaCha8Rng,
    ) -> Vec<Particle> {
        let moved: Vec<usize> = self
            .model
            .placed(candidate)
            .into_iter()
            .filter(|i| candidate.parents[*i] != from.parents[*i])
            .collect();
        let mut target = Vec::new();
        self.model.world_poses(from, &best.poses, &mut target);
        // A stack turned over also starts as one column under the old top's centre: a top
        // is seen, the object under it often only at its edges.
        let mut column = None;
        if let [a, b] = moved[..] {
            if swapped(from, a, b) == *candidate {
                let rests_on = |over: usize, under: usize| matches!(from.parents[over], Parent::On(p) | Parent::In(p) if p == under);
                let top = [(b, a), (a, b)]
                    .into_iter()
                    .find(|(over, under)| rests_on(*over, *under))
                    .map(|(over, _)| over);
                if let Some(seen) = top.and_then(|t| target[t]) {
                    let mut under = target.clone();
                    for i in [a, b] {
                        if let Some(pose) = &mut under[i] {
                            pose.translation.vector.x = seen.translation.vector.x;
                            pose.translation.vector.y = seen.translation.vector.y;
                        }
                    }
                    column = Some(under);
                }
                target.swap(a, b);
            } else if exchanged(from, a, b).as_ref() == Some(candidate) {
                target.swap(a, b);
            }
        }
        let mut former: Vec<usize> = moved
            .iter()
            .filter_map(|i| match from.parents[*i] {
                Parent::On(p) | Parent::In(p) => Some(p),
                _ => None,
            })
            .filter(|p| !moved.contains(p))
            .collect();
        former.sort_unstable();
        former.dedup();
        let rendered = self.model.render_poses(from, &best.poses);
        let unexplained = self.points.unexplained(rendered.depth(), self.model);
        let slide = self.slide_under(from, candidate, &moved, &target);
        let hide = match moved[..] {
            [i] if hidden[i] && candidate.parents[i] == Parent::Table => Some(i),
            _ => None,
        };
        let mut starts: Vec<Particle> = (0..PARTICLES)
            .map(|k| {
                let mut particle = best.clone();
                if let (Some((i, j)), 4) = (slide, k % 8) {
                    self.under(&mut particle, candidate, (i, j), &target, k / 8, rng);
                    return particle;
                }
                if let (Some(i), 4) = (hide, k % 8) {
                    if self.hide(&mut particle, candidate, i, rng) {
                        return particle;
                    }
                }
                if k % 2 == 0 {
                    let target = match &column {
                        Some(column) if k % 4 == 2 => column,
                        _ => &target,
                    };
                    for &i in &moved {
                        if !self.keep_in_place(&mut particle, candidate, target, i, rng) {
                            self.redraw(&mut particle, candidate, i, self.points, rng);
                        }
                    }
                    return particle;
                }
                let mut redrawn = moved.clone();
                let mut points = self.points;
                if k % 4 == 1 {
                    redrawn.extend(&former);
                } else if let Some(unexplained) = &unexplained {
                    points = unexplained;
                }
                for i in candidate
                    .order()
                    .into_iter()
                    .filter(|i| redrawn.contains(i))
                {
                    self.redraw(&mut particle, candidate, i, points, rng);
                }
                particle
            })
            .collect();
        // A container that gains or loses what it holds is rarely right where it stood: it
        // was placed to hold what it held. In every fourth start from the third (kept in place
        // otherwise) it stands where its walls are seen instead, holding what it holds where
        // that stood.
        let refilled = self.model.placed(candidate).into_iter().filter(|c| {
            !moved.contains(c)
                && candidate.parents[*c] == Parent::Table
                && moved.iter().any(|i| {
                    let holds = |s: &Structure| s.parents[*i] == Parent::In(*c);
                    holds(from) != holds(candidate)
                })
        });
        let slots: Vec<usize> = (2..PARTICLES).step_by(4).collect();
        let placed = refilled
            .flat_map(|c| self.rim_placements(candidate, &starts[0], c, &target))
            .take(slots.len())
            .collect::<Vec<_>>();
        for (slot, particle) in slots.into_iter().zip(placed) {
            starts[slot] = particle;
        }
        starts
    }

    /// `(i, j)` when the move sets one object `i`, placed in `target`, onto (or into) an
    /// object `j` standing on the table and not already under it: then `j` may belong slid
    /// under `i` — a can read as standing on the table where it stands on a box, the box
    /// parked out of sight meanwhile — which no start that keeps `j` where it stood finds.
    fn slide_under(
        &self,
        from: &Structure,
        candidate: &Structure,
        moved: &[usize],
        target: &[Option<Isometry3<f64>>],
    ) -> Option<(usize, usize)> {
        let [i] = moved[..] else { return None };
        let (Parent::On(j) | Parent::In(j)) = candidate.parents[i] else {
            return None;
        };
        let beside = from.parents[j] == Parent::Table && from.parents[i] != Parent::On(j);
        (beside && target[i].is_some()).then_some((i, j))
    }

    /// `particle` with `j` (and what it carries) moved on the table so that it stands under
    /// where `i` stood in `target`, and `i` on it there. `j`'s yaw is the first of a turn
    /// that keeps the scene admissible (a long box slid under a can must not pierce its
    /// neighbours): in the `nth` start, from its own yaw, `i`'s, or a random one, then in
    /// eighths of a turn; `particle` is left as it is when none is.
    fn under(
        &self,
        particle: &mut Particle,
        candidate: &Structure,
        (i, j): (usize, usize),
        target: &[Option<Isometry3<f64>>],
        nth: usize,
        rng: &mut ChaCha8Rng,
    ) {
        let (mut world, Some(stood)) = (Vec::new(), target[i]) else {
            return;
        };
        self.model
            .world_poses(candidate, &particle.poses, &mut world);
        let Some(table) = self.model.support_frame(Parent::Table, &world) else {
            return;
        };
        let centre = stood.translation.vector;
        let local = table.inverse_transform_point(&Point3::new(
            centre.x,
            centre.y,
            table.translation.vector.z,
        ));
        let first = match nth {
            0 => particle.poses[j].yaw,
            1 => stood.rotation.euler_angles().2 - table.rotation.euler_angles().2,
            _ => rng.random_range(-std::f64::consts::PI..std::f64::consts::PI),
        };
        for turn in 0..8 {
            let mut start = particle.clone();
            let yaw = first + turn as f64 * std::f64::consts::FRAC_PI_4;
            let mut pose = Pose2::new(local.x, local.y, yaw);
            self.model.clamp(j, Parent::Table, &mut pose);
            start.poses[j] = pose;
            if !self.keep_in_place(&mut start, candidate, target, i, rng) {
                continue;
            }
            self.model.world_poses(candidate, &start.poses, &mut world);
            if self.model.admissible(&world) {
                *particle = start;
                return;
            }
        }
    }

    /// `particle` with object `i` (standing on the table in `candidate`) moved to where the
    /// rest of the scene hides it wholly: an object the MAP shows nowhere — in a bowl, on a
    /// stack behind a box — may as well stand on the table behind something, which no start
    /// drawn where the image shows objects reaches. Up to [`HIDING_DRAWS`] draws around the
    /// other objects (any yaw); whether one hid it (else `particle` is left as it is).
    fn hide(
        &self,
        particle: &mut Particle,
        candidate: &Structure,
        i: usize,
        rng: &mut ChaCha8Rng,
    ) -> bool {
        let mut world = Vec::new();
        self.model
            .world_poses(candidate, &particle.poses, &mut world);
        let Some(table) = self.model.support_frame(Parent::Table, &world) else {
            return false;
        };
        let carried = candidate.carried(i);
        let mut rest = world.clone();
        for &m in &carried {
            rest[m] = None;
        }
        let others: Vec<(usize, Isometry3<f64>)> = rest
            .iter()
            .enumerate()
            .filter_map(|(k, pose)| pose.map(|p| (k, p)))
            .collect();
        if others.is_empty() {
            return false;
        }
        let base = self.model.render_world(&rest);
        let (mut layer, mut placements) = (base.layer(), Vec::new());
        let own = self.model.geometries[i].size.xy().norm() / 2.0;
        for _ in 0..HIDING_DRAWS {
            let (k, at) = others[rng.random_range(0..others.len())];
            let reach = self.model.geometries[k].size.xy().norm() / 2.0 + own + 0.02;
            let centre = Point3::new(
                at.translation.vector.x + rng.random_range(-reach..reach),
                at.translation.vector.y + rng.random_range(-reach..reach),
                table.translation.vector.z,
            );
            let local = table.inverse_transform_point(&centre);
            let yaw = rng.random_range(-std::f64::consts::PI..std::f64::consts::PI);
            let mut poses = particle.poses.clone();
            poses[i] = Pose2::new(local.x, local.y, yaw);
            self.model.clamp(i, Parent::Table, &mut poses[i]);
            self.model.world_poses(candidate, &poses, &mut world);
            if !self.model.admissible(&world) {
                continue;
            }
            self.model.placements_of(&carried, &world, &mut placements);
            self.model
                .renderer
                .render_over(&base, &placements, &mut layer);
            if shows_nothing(&base, &layer) {
                particle.poses = poses;
                return true;
            }
        }
        false
    }

    /// `particle` (of `structure`) with container `c`, standing on the table, moved to each
    /// pose where its walls are seen ([`super::rim`]), what it holds kept where `held` says
    /// it stands in the world (and clamped inside).
    fn rim_placements(
        &self,
        structure: &Structure,
        particle: &Particle,
        c: usize,
        held: &[Option<Isometry3<f64>>],
    ) -> Vec<Particle> {
        let mut world = Vec::new();
        self.model
            .world_poses(structure, &particle.poses, &mut world);
        let Some(table) = self.model.support_frame(Parent::Table, &world) else {
            return Vec::new();
        };
        let contents: Vec<usize> = structure
            .children(c)
            .filter(|j| structure.parents[*j] == Parent::In(c))
            .collect();
        self.points
            .rims(&self.model.geometries[c].name)
            .iter()
            .filter_map(|rim| {
                let mut moved = particle.clone();
                let centre = Point3::new(rim.centre.x, rim.centre.y, table.translation.vector.z);
                let local = table.inverse_transform_point(&centre);
                let yaw = rim.yaw - table.rotation.euler_angles().2;
                // Not clamped onto the table: a tray may overhang its edge, and its walls
                // say where it stands better than the table's outline does.
                moved.poses[c] = Pose2::new(local.x, local.y, yaw);
                self.model.world_poses(structure, &moved.poses, &mut world);
                let floor = self.model.support_frame(Parent::In(c), &world)?;
                for &j in &contents {
                    let Some(stood) = held[j] else { continue };
                    let at = floor.inverse_transform_point(&Point3::from(stood.translation.vector));
                    let turn = stood.rotation.euler_angles().2 - floor.rotation.euler_angles().2;
                    let mut pose = Pose2::new(at.x, at.y, turn);
                    self.model.clamp(j, Parent::In(c), &mut pose);
                    moved.poses[j] = pose;
                }
                Some(moved)
            })
            .collect()
    }

    /// Object `i` of `particle` drawn afresh from `points`.
    fn redraw(
        &self,
        particle: &mut Particle,
        candidate: &Structure,
        i: usize,
        points: &ObservedPoints,
        rng: &mut ChaCha8Rng,
    ) {
        redraw_object(
            particle,
            candidate,
            self.model,
            i,
            self.config.initialization,
            self.config.estimate_yaw,
            points,
            rng,
        );
    }

    /// Object `i`'s pose under `candidate` that puts it where `target` says it stood in the
    /// world, on its new parent as placed so far, a few millimetres' jitter apart and kept
    /// on the support; `false` (the pose untouched) where it stood nowhere (an optional object
    /// added) or its new parent has no frame.
    fn keep_in_place(
        &self,
        particle: &mut Particle,
        candidate: &Structure,
        target: &[Option<Isometry3<f64>>],
        i: usize,
        rng: &mut ChaCha8Rng,
    ) -> bool {
        let Some(old) = target[i] else { return false };
        let mut world = Vec::new();
        self.model
            .world_poses(candidate, &particle.poses, &mut world);
        let Some(frame) = self.model.support_frame(candidate.parents[i], &world) else {
            return false;
        };
        let centre = old.translation.vector;
        let local = frame.inverse_transform_point(&Point3::new(
            centre.x,
            centre.y,
            frame.translation.vector.z,
        ));
        let jitter = |rng: &mut ChaCha8Rng| rng.random_range(-0.003..0.003);
        let yaw = old.rotation.euler_angles().2 - frame.rotation.euler_angles().2;
        let mut pose = Pose2::new(local.x + jitter(rng), local.y + jitter(rng), yaw);
        self.model.clamp(i, candidate.parents[i], &mut pose);
        particle.poses[i] = pose;
        true
    }
}

/// Whether `layer`, drawn over `base`, changes none of its pixels (the test of
/// [`Model::shown_pixels`], over the layer's region only).
fn shows_nothing(base: &crate::render::Workspace, layer: &crate::render::Workspace) -> bool {
    let roi = layer.roi();
    if roi.is_empty() {
        return true;
    }
    let width = base.depth().width() as usize;
    let (under, over) = (base.depth().data(), layer.depth().data());
    (roi.v0 as usize..roi.v1 as usize).all(|v| {
        let span = v * width + roi.u0 as usize..v * width + roi.u1 as usize;
        under[span.clone()]
            .iter()
            .zip(&over[span])
            .all(|(a, b)| (a - b).abs() < SHOWN_DEPTH)
    })
}
