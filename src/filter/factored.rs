//! The factored belief: one belief per group of objects that can interact, combined as a
//! product — what keeps scenes of many objects tractable.
//!
//! The image is split into groups ([`super::groups`]: connected regions of readings above the
//! table, grown by a margin, merged where they touch). A hypothesis is then an *assignment* of
//! every known object to a group (or absent, for optional objects; held objects are in the
//! hand), and per group a scene graph with poses of its objects. Each group's objects are scored
//! on the image as the group sees it (its own pixels observed, all others the empty table), so
//! for hypotheses whose objects render inside their group's mask the joint log-likelihood is a
//! sum over groups and the posterior a product: exact, at a cost that grows with the largest
//! group, not with the scene. Per group and multiset of geometries, a [`Belief`] runs to
//! convergence (cached: identical objects are interchangeable, so the multiset is what counts);
//! its tempered marginal likelihood scores the assignment. The assignment starts from the
//! observed volume of each group (big objects to big groups), then — while the combined estimate
//! does not explain the image — improves by moving one object to another group or swapping two
//! of different geometry, while the total evidence rises. The
//! posterior over the assignments explored, times each group's posterior over its graphs, is
//! the reported belief; the fit of the combined MAP is measured on the whole image.

use super::belief::IterationStats;
use super::deadline::Deadline;
use super::estimate::{Estimate, GraphPosterior, ObjectEstimate};
use super::fit::{orphan_pixels, Fit};
use super::groups::{find_groups, Group};
use super::hypotheses::{ClassKey, Parent, Structure};
use super::initialize::ObservedPoints;
use super::likelihood::{Likelihood, LikelihoodError};
use super::model::{FilterConfig, Model};
use super::plausible::HeightBounds;
use super::resample::normalized;
use super::rim::RimPose;
use super::Belief;
use crate::geometry::Geometry;
use crate::sensor::DepthImage;
use nalgebra::Point3;
use std::collections::HashMap;
use std::sync::Arc;
use std::time::Instant;

/// More runs of a group's belief, from other seeds, while its estimate does not explain the
/// group's image.
const RESTARTS: usize = 2;

/// An object the combined estimate shows fewer pixels of than this (at the working
/// resolution; a 6 cm block's top is about 60) is a first candidate to move to another group.
pub(super) const IDLE_PIXELS: usize = 16;

/// A group seeing fewer pixels above the table than this may be left empty by an estimate
/// that explains the image (noise, a sliver of a neighbour's edge).
const SEEN_PIXELS: usize = 30;

/// Where an assignment puts an object.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Slot {
    /// In group `g`.
    Group(usize),
    /// Not in the scene (optional objects only).
    Absent,
    /// In a hand (known from proprioception).
    Held,
}

/// One group's belief for one multiset of geometries.
struct Evaluated {
    belief: Belief,
    estimate: Estimate,
    /// Per graph of the belief, its log evidence's gain over the empty group (untempered).
    gains: Vec<f64>,
    /// The correlation factor the group's belief measured on its own MAP.
    temperature: f64,
}

impl Evaluated {
    /// The group's log evidence gain at `temperature`: its graphs' tempered gains, averaged.
    fn evidence(&self, temperature: f64) -> f64 {
        let tempered: Vec<f64> = self.gains.iter().map(|x| x / temperature).collect();
        log_sum_exp(&tempered) - (tempered.len().max(1) as f64).ln()
    }
}

/// The belief over scene graphs, factored over groups.
pub struct FactoredBelief {
    model: Model,
    config: FilterConfig,
    observation: DepthImage,
    /// The likelihood of the whole image (for the spreads of the combined estimate).
    whole: Likelihood,
    groups: Vec<Group>,
    regions: Vec<Arc<Vec<bool>>>,
    assignment: Vec<Slot>,
    /// Per group and sorted geometry list, the evaluated belief.
    cache: HashMap<(usize, Vec<String>), Evaluated>,
    /// Every assignment explored (canonical: per group, its sorted geometries).
    explored: Vec<(Vec<Vec<String>>, Vec<Slot>)>,
    /// Each group's log-likelihood with no object in it.
    empty: Vec<f64>,
    /// What each group's observed heights allow ([`HeightBounds::admits_objects`]).
    bounds: Vec<Option<HeightBounds>>,
    history: Vec<IterationStats>,
    estimate: Option<Estimate>,
    /// When the current run must stop, and whether it (a search or a group's belief) had to.
    deadline: Deadline,
}

impl FactoredBelief {
    /// The belief over `model`'s objects given `observation` (at the working resolution).
    pub fn new(
        model: Model,
        config: FilterConfig,
        observation: DepthImage,
    ) -> Result<FactoredBelief, LikelihoodError> {
        // The whole image's likelihood checks the observation once, for every group.
        let whole = Likelihood::new(config.likelihood, observation.clone(), &model.renderer)?;
        let mut groups = find_groups(whole.observation(), &model);
        if groups.is_empty() {
            // Nothing above the table: whatever is there is hidden or absent; one group over
            // the whole image keeps every reading.
            groups.push(Group {
                mask: vec![true; observation.data().len()],
                object_pixels: 0,
                volume: 0.0,
                height: 0.0,
            });
        }
        let regions: Vec<Arc<Vec<bool>>> =
            groups.iter().map(|g| Arc::new(g.mask.clone())).collect();
        let background = model.renderer.background();
        let empty = groups
            .iter()
            .map(|g| {
                let seen = g.observation(&observation, background);
                Likelihood::new(config.likelihood, seen, &model.renderer)
                    .map(|l| l.background_total())
                    .unwrap_or(0.0)
            })
            .collect();
        let bounds: Vec<Option<HeightBounds>> = groups
            .iter()
            .map(|g| {
                let seen = g.observation(whole.observation(), background);
                HeightBounds::of(&model, &ObservedPoints::new(&seen, &model))
            })
            .collect();
        let seen = ObservedPoints::new(whole.observation(), &model);
        let at_rims = rim_groups(&model, &groups, &seen);
        let assignment = initial_assignment(&model, &groups, &bounds, &at_rims);
        Ok(FactoredBelief {
            bounds,
            model,
            config,
            observation,
            whole,
            groups,
            regions,
            assignment,
            cache: HashMap::new(),
            explored: Vec::new(),
            empty,
            history: Vec::new(),
            estimate: None,
            deadline: Deadline::default(),
        })
    }

    /// The fixed part of the world.
    pub fn model(&self) -> &Model {
        &self.model
    }

    /// The settings.
    pub fn config(&self) -> &FilterConfig {
        &self.config
    }

    /// The groups found in the image.
    pub fn groups(&self) -> &[Group] {
        &self.groups
    }

    /// The current assignment of objects to groups.
    pub fn assignment(&self) -> &[Slot] {
        &self.assignment
    }

    /// One record per step of the search (each assignment evaluated), the combined estimate's
    /// statistics at that step.
    pub fn history(&self) -> &[IterationStats] {
        &self.history
    }

    /// Filter iterations run in all groups' beliefs.
    pub fn iterations(&self) -> usize {
        self.cache
            .values()
            .map(|e| e.belief.history().len().saturating_sub(1))
            .sum()
    }

    /// Graph hypotheses held in all groups' beliefs for the current assignment.
    pub fn graphs(&self) -> usize {
        self.members_by_group()
            .iter()
            .enumerate()
            .filter_map(|(g, members)| self.cache.get(&self.key(g, members)))
            .map(|e| e.belief.graphs().len())
            .sum()
    }

    /// The observation, at the working resolution.
    pub fn observation(&self) -> &DepthImage {
        &self.observation
    }

    /// Searches assignments and runs every group's belief to convergence; `progress` sees each
    /// step. Returns the combined estimate.
    pub fn run(&mut self, mut progress: impl FnMut(&IterationStats)) -> Estimate {
        let start = Instant::now();
        self.deadline = Deadline::start(self.config.time_limit);
        self.total_evidence(&self.assignment.clone());
        self.record(start, &mut progress);
        let budget = 4 + 2 * self.model.objects.len();
        let mut evaluations = 0;
        'search: while evaluations < budget && !self.deadline.passed() {
            // An assignment whose combined estimate explains the image needs no search: a
            // better one could only explain the same pixels. What the fit does not count is
            // the exception (`sees_more`): a tray's walls, thin enough for the fit to call
            // their pixels slivers, are an object missing all the same.
            if self.estimate.as_ref().is_some_and(|e| e.fit.good) && !self.sees_more() {
                break;
            }
            for candidate in self.neighbours() {
                let fresh = self.unevaluated(&candidate);
                let evidence = self.total_evidence(&candidate);
                evaluations += fresh;
                // Evaluating a group may move the common temperature: the current
                // assignment's evidence is read again, in the same units.
                if evidence > self.evidence_of(&self.assignment) + 1e-9 {
                    self.assignment = candidate;
                    self.record(start, &mut progress);
                    continue 'search;
                }
                if evaluations >= budget || self.deadline.passed() {
                    break 'search;
                }
            }
            break;
        }
        self.explore_hidden();
        self.take_best_explored();
        self.record(start, &mut progress);
        self.estimate.clone().unwrap_or_else(|| self.combine())
    }

    /// Whether the image shows something the estimate leaves out that its fit does not
    /// count: a group the assignment leaves empty that sees something above the table, or
    /// readings no estimated object is near (at least [`SEEN_PIXELS`] either way).
    fn sees_more(&self) -> bool {
        let empty_sees = self
            .members_by_group()
            .iter()
            .zip(&self.groups)
            .any(|(members, group)| members.is_empty() && group.object_pixels >= SEEN_PIXELS);
        empty_sees
            || self.estimate.as_ref().is_some_and(|estimate| {
                let poses: Vec<_> = estimate.objects.iter().map(|o| o.pose).collect();
                let rendered = self.model.render_poses(&estimate.structure, &poses);
                let orphans = orphan_pixels(
                    &self.observation,
                    rendered.depth(),
                    self.model.renderer.background(),
                    self.model.renderer.camera(),
                    self.config.likelihood.model_sigma(),
                );
                orphans >= SEEN_PIXELS
            })
    }

    /// An object the estimate shows nowhere (wholly hidden) could be hidden in another group as
    /// well — behind a tall box as much as inside a bowl — and the image cannot tell: every such
    /// reading enters the explored assignments, so the posterior splits between them instead
    /// of crediting the one the search happened to find; the best becomes the assignment.
    fn explore_hidden(&mut self) {
        let Some(estimate) = self.estimate.clone() else {
            return;
        };
        if self.deadline.passed() {
            return;
        }
        for i in self.hidden_objects(&estimate) {
            let Slot::Group(from) = self.assignment[i] else {
                continue;
            };
            for to in (0..self.groups.len()).filter(|g| *g != from) {
                let mut candidate = self.assignment.clone();
                candidate[i] = Slot::Group(to);
                if !self.admits(&candidate) {
                    continue;
                }
                let evidence = self.total_evidence(&candidate);
                if evidence > self.evidence_of(&self.assignment) {
                    self.assignment = candidate;
                }
            }
        }
    }

    /// The explored assignment of the highest evidence becomes the assignment: evaluating
    /// groups moves the common temperature, so the search's running comparisons may have
    /// kept one that, in the final units, another beats.
    fn take_best_explored(&mut self) {
        let best = self
            .explored
            .iter()
            .map(|(_, a)| (self.evidence_of(a), a))
            .max_by(|x, y| x.0.total_cmp(&y.0))
            .map(|(_, a)| a.clone());
        if let Some(best) = best {
            self.assignment = best;
        }
    }

    /// The objects whose removal from the estimate changes no pixel of its rendering.
    fn hidden_objects(&self, estimate: &Estimate) -> Vec<usize> {
        self.visible_pixels(estimate)
            .iter()
            .enumerate()
            .filter(|(_, v)| **v == Some(0))
            .map(|(i, _)| i)
            .collect()
    }

    /// Per object of the estimate, the pixels its removal changes (`None`: not placed).
    fn visible_pixels(&self, estimate: &Estimate) -> Vec<Option<usize>> {
        let poses: Vec<_> = estimate.objects.iter().map(|o| o.pose).collect();
        let mut world = Vec::new();
        self.model
            .world_poses(&estimate.structure, &poses, &mut world);
        self.model.shown_pixels(&world)
    }

    /// The current estimate.
    pub fn estimate(&self) -> Estimate {
        self.estimate.clone().unwrap_or_else(|| self.combine())
    }

    fn record(&mut self, start: Instant, progress: &mut impl FnMut(&IterationStats)) {
        let estimate = self.combine();
        let stats = IterationStats {
            iteration: self.history.len(),
            map_class: estimate.map_class().to_string(),
            map_probability: estimate.map_probability(),
            spread: estimate.spread,
            graphs: self.graphs(),
            particles: self.graphs() * self.config.particles_per_graph,
            diffusion: 0.0,
            seconds: start.elapsed().as_secs_f64(),
        };
        progress(&stats);
        self.history.push(stats);
        self.estimate = Some(estimate);
    }

    /// Each group's members (global indices, sorted by geometry then index) under the current
    /// assignment.
    fn members_by_group(&self) -> Vec<Vec<usize>> {
        members(&self.assignment, self.groups.len(), &self.model)
    }

    fn key(&self, group: usize, members: &[usize]) -> (usize, Vec<String>) {
        (
            group,
            members
                .iter()
                .map(|i| self.model.objects[*i].geometry.clone())
                .collect(),
        )
    }

    /// Whether every group's observed heights allow the objects an assignment puts there
    /// (an empty group is allowed: what it sees may be no known object).
    fn admits(&self, assignment: &[Slot]) -> bool {
        members(assignment, self.groups.len(), &self.model)
            .iter()
            .zip(&self.bounds)
            .all(|(members, bounds)| match bounds {
                Some(bounds) if !members.is_empty() => {
                    let heights: Vec<f64> = members
                        .iter()
                        .map(|i| self.model.geometries[*i].size.z)
                        .collect();
                    bounds.admits_objects(&heights)
                }
                _ => true,
            })
    }

    /// How many group beliefs an assignment needs that are not evaluated yet.
    fn unevaluated(&self, assignment: &[Slot]) -> usize {
        members(assignment, self.groups.len(), &self.model)
            .iter()
            .enumerate()
            .filter(|(g, m)| !m.is_empty() && !self.cache.contains_key(&self.key(*g, m)))
            .count()
    }

    /// The total evidence of an assignment, evaluating the group beliefs it needs.
    fn total_evidence(&mut self, assignment: &[Slot]) -> f64 {
        let by_group = members(assignment, self.groups.len(), &self.model);
        for (g, members) in by_group.iter().enumerate() {
            self.evaluate_group(g, members);
        }
        let canonical: Vec<Vec<String>> = by_group
            .iter()
            .enumerate()
            .map(|(g, m)| self.key(g, m).1)
            .collect();
        if !self.explored.iter().any(|(c, _)| *c == canonical) {
            self.explored.push((canonical, assignment.to_vec()));
        }
        self.evidence_of(assignment)
    }

    /// The total evidence of an assignment whose groups are evaluated (−∞ where one is not, or
    /// failed): the sum of its groups' tempered log marginal likelihoods.
    fn evidence_of(&self, assignment: &[Slot]) -> f64 {
        let temperature = self.common_temperature();
        members(assignment, self.groups.len(), &self.model)
            .iter()
            .enumerate()
            .filter(|(_, m)| !m.is_empty())
            .map(|(g, m)| {
                self.cache
                    .get(&self.key(g, m))
                    .map_or(f64::NEG_INFINITY, |e| e.evidence(temperature))
            })
            .sum()
    }

    /// The one temperature every group's evidence is divided by, so that assignments compare
    /// in the same units: the median of the correlation factors the group beliefs measured on
    /// their MAPs where those explain their images (a residual of sensor noise, not of a
    /// missing object, whose misfit would inflate it), else of all. A group tempered by its
    /// own factor would make a hypothesis that leaves pixels unexplained cheaper for it.
    fn common_temperature(&self) -> f64 {
        if let Some(t) = self.config.temperature {
            return t.max(1e-9);
        }
        let of = |good_only: bool| {
            let mut values: Vec<f64> = self
                .cache
                .values()
                .filter(|e| !good_only || e.estimate.fit.good)
                .map(|e| e.temperature)
                .collect();
            values.sort_by(f64::total_cmp);
            values.get(values.len() / 2).copied()
        };
        of(true).or_else(|| of(false)).unwrap_or(1.0).max(1e-9)
    }

    /// Runs (once) the belief of `members` in `group`; a group that cannot be set up stays
    /// unevaluated (its assignments score −∞).
    fn evaluate_group(&mut self, group: usize, members: &[usize]) {
        let key = self.key(group, members);
        if members.is_empty() || self.cache.contains_key(&key) {
            return;
        }
        let Some((belief, estimate)) = self.run_group(group, members) else {
            return;
        };
        if estimate.out_of_time {
            self.deadline.mark_reached();
        }
        let gains = belief
            .graphs()
            .iter()
            .map(|g| g.log_evidence - self.empty[group])
            .collect();
        let temperature = belief.temperature().max(1e-9);
        self.cache.insert(
            key,
            Evaluated {
                belief,
                estimate,
                gains,
                temperature,
            },
        );
    }

    /// A group's belief over `members`, run to convergence; while its estimate does not explain
    /// the group's image, up to [`RESTARTS`] more runs from other seeds (a cloud or a pruned
    /// graph that missed the truth is a matter of the draw), keeping the run whose estimate
    /// explains the image best.
    fn run_group(&self, group: usize, members: &[usize]) -> Option<(Belief, Estimate)> {
        let observation =
            self.groups[group].observation(&self.observation, self.model.renderer.background());
        let mut best: Option<(Belief, Estimate, f64)> = None;
        for attempt in 0..=RESTARTS {
            let model = self.model.restricted(members, self.regions[group].clone());
            let config = FilterConfig {
                seed: self.config.seed
                    ^ (group as u64 + 1).wrapping_mul(0x9E37_79B9_7F4A_7C15)
                    ^ (attempt as u64).wrapping_mul(0xD1B5_4A32_D192_ED03),
                time_limit: self.deadline.left(),
                ..self.config.clone()
            };
            let mut belief = Belief::new(model, config, observation.clone()).ok()?;
            let estimate = belief.run(|_| {});
            // The run whose estimate is likeliest: that estimate is what the group reports
            // (a cloud's mean evidence depends on its spread; its best particle may sit in
            // a graph the estimate does not take).
            let good = estimate.fit.good;
            let poses: Vec<_> = estimate.objects.iter().map(|o| o.pose).collect();
            let explains = belief
                .likelihood()
                .score(&belief.model().render_poses(&estimate.structure, &poses));
            if best.as_ref().is_none_or(|(_, _, b)| explains > *b) {
                best = Some((belief, estimate, explains));
            }
            if good || self.deadline.left().is_some_and(|t| t <= 0.0) {
                break;
            }
        }
        best.map(|(belief, estimate, _)| (belief, estimate))
    }

    /// Assignments one step away, most promising first: an object moved to a group whose
    /// estimate leaves an object's pixels unexplained, the more so when the estimate shows
    /// little of the object where it is (hidden in a bowl or behind a box: the cheap place to
    /// park an object whose real pixels are elsewhere); then by volume, from a group with more
    /// object than its observed volume needs to one with less; two objects of different
    /// geometry swapped; optional objects added or removed. (Volumes are under 0.01 m³, so
    /// the unit steps of those two reasons order first.)
    fn neighbours(&self) -> Vec<Vec<Slot>> {
        let (wants, idle) = self.wants_and_idle();
        let volumes: Vec<f64> = (0..self.model.objects.len())
            .map(|i| object_volume(&self.model, i))
            .collect();
        let mut deficit: Vec<f64> = self.groups.iter().map(|g| g.volume).collect();
        for (i, slot) in self.assignment.iter().enumerate() {
            if let Slot::Group(g) = slot {
                deficit[*g] -= volumes[i];
            }
        }
        let mut scored: Vec<(f64, Vec<Slot>)> = Vec::new();
        let groups = self.groups.len();
        for (i, slot) in self.assignment.iter().enumerate() {
            let Slot::Group(from) = *slot else {
                if *slot == Slot::Absent {
                    for (to, room) in deficit.iter().enumerate() {
                        let mut next = self.assignment.clone();
                        next[i] = Slot::Group(to);
                        scored.push((wants[to] as u8 as f64 + room - volumes[i], next));
                    }
                }
                continue;
            };
            for to in 0..groups {
                if to != from {
                    let mut next = self.assignment.clone();
                    next[i] = Slot::Group(to);
                    let next = self.completed(next, from, to);
                    let tier = wants[to] as u8 + idle[i] as u8;
                    scored.push((
                        tier as f64 + (deficit[to] - deficit[from] - volumes[i]),
                        next,
                    ));
                }
            }
            if self.model.objects[i].optional {
                let mut next = self.assignment.clone();
                next[i] = Slot::Absent;
                scored.push((-deficit[from] - volumes[i], next));
            }
            for (j, other) in self.assignment.iter().enumerate().skip(i + 1) {
                let Slot::Group(to) = *other else { continue };
                if to == from || self.model.objects[i].geometry == self.model.objects[j].geometry {
                    continue;
                }
                let mut next = self.assignment.clone();
                next.swap(i, j);
                let change = (volumes[i] - volumes[j]).abs();
                scored.push((
                    (deficit[to] - deficit[from]).abs().min(change) - change / 2.0,
                    next,
                ));
            }
        }
        scored.sort_by(|a, b| b.0.total_cmp(&a.0));
        let mut seen = Vec::new();
        scored
            .into_iter()
            .map(|(_, a)| a)
            .filter(|a| {
                let canonical: Vec<Vec<String>> = members(a, groups, &self.model)
                    .iter()
                    .enumerate()
                    .map(|(g, m)| self.key(g, m).1)
                    .collect();
                let fresh = !seen.contains(&canonical)
                    && !self.explored.iter().any(|(c, _)| *c == canonical);
                seen.push(canonical);
                fresh && self.admits(a)
            })
            .collect()
    }

    /// `candidate` (an object moved from group `from` to `to`) with more of `from`'s objects
    /// moved along, tallest first, while `to`'s observed heights want taller stacks than it
    /// holds: a group seen two blocks high takes no single block, and without this no
    /// sequence of single moves could fill it.
    fn completed(&self, mut candidate: Vec<Slot>, from: usize, to: usize) -> Vec<Slot> {
        let Some(bounds) = &self.bounds[to] else {
            return candidate;
        };
        let height = |i: usize| self.model.geometries[i].size.z;
        loop {
            let members = members(&candidate, self.groups.len(), &self.model);
            if bounds.reaches(members[to].iter().map(|i| height(*i)).sum()) {
                return candidate;
            }
            let Some(next) = members[from]
                .iter()
                .copied()
                .filter(|i| bounds.below(height(*i)))
                .max_by(|a, b| height(*a).total_cmp(&height(*b)))
            else {
                return candidate;
            };
            candidate[next] = Slot::Group(to);
        }
    }

    /// Per group, whether its estimate leaves an object's pixels unexplained (a group that
    /// sees objects and holds none does); per object, whether the combined estimate shows
    /// fewer than [`IDLE_PIXELS`] of it.
    fn wants_and_idle(&self) -> (Vec<bool>, Vec<bool>) {
        let wants = self
            .members_by_group()
            .iter()
            .enumerate()
            .map(|(g, m)| {
                if m.is_empty() {
                    return self.groups[g].object_pixels > 0;
                }
                self.cache.get(&self.key(g, m)).is_some_and(|e| {
                    e.estimate
                        .fit
                        .residual
                        .as_ref()
                        .is_some_and(|r| r.missing_object)
                })
            })
            .collect();
        let idle = match &self.estimate {
            Some(estimate) => self
                .visible_pixels(estimate)
                .iter()
                .map(|v| v.is_some_and(|p| p < IDLE_PIXELS))
                .collect(),
            None => vec![false; self.model.objects.len()],
        };
        (wants, idle)
    }

    /// The combined estimate of the current assignment: the product of the groups' beliefs,
    /// weighed by the posterior over the assignments explored.
    fn combine(&self) -> Estimate {
        let n = self.model.objects.len();
        let by_group = self.members_by_group();
        let totals: Vec<f64> = self
            .explored
            .iter()
            .map(|(_, a)| self.evidence_of(a))
            .collect();
        let masses = normalized(&totals);
        let current: Vec<Vec<String>> = by_group
            .iter()
            .enumerate()
            .map(|(g, m)| self.key(g, m).1)
            .collect();
        let assignment_mass = self
            .explored
            .iter()
            .zip(&masses)
            .find(|((c, _), _)| *c == current)
            .map_or(1.0, |(_, m)| *m);
        let mut parents = vec![Parent::Absent; n];
        let mut objects: Vec<ObjectEstimate> = self
            .model
            .objects
            .iter()
            .map(|o| ObjectEstimate {
                name: o.name.clone(),
                parent: None,
                relation: None,
                pose: Default::default(),
                world: [0.0; 3],
                covariance: [0.0; 3],
                spread: 0.0,
                yaw_spread: None,
            })
            .collect();
        for (i, object) in self.model.objects.iter().enumerate() {
            if let Some(robot) = &object.held_by {
                let r = self
                    .model
                    .robots
                    .iter()
                    .position(|x| x == robot)
                    .unwrap_or(0);
                parents[i] = Parent::Held(r);
                objects[i].parent = Some(robot.clone());
                objects[i].relation = Some(crate::scene::Relation::Has);
            }
        }
        let mut probability = assignment_mass;
        let mut converged = true;
        // Per group: its MAP class's probability and its runner-up (probability, structure).
        let mut alternatives: Vec<Alternative> = Vec::new();
        let temperature = self.common_temperature();
        for (g, members) in by_group.iter().enumerate() {
            let Some(evaluated) = self.cache.get(&self.key(g, members)) else {
                continue;
            };
            let local = &evaluated.estimate;
            probability *= local.map_probability();
            converged &= local.settled;
            let map = |parent: Parent| to_global(parent, members);
            for (k, &global) in members.iter().enumerate() {
                parents[global] = map(local.structure.parents[k]);
                let mut object = local.objects[k].clone();
                object.name = self.model.objects[global].name.clone();
                object.parent = match parents[global] {
                    Parent::Table => Some("table".into()),
                    Parent::On(p) | Parent::In(p) => Some(self.model.objects[p].name.clone()),
                    _ => None,
                };
                objects[global] = object;
            }
            let graph_of = |class: &ClassKey| {
                evaluated
                    .belief
                    .graphs()
                    .iter()
                    .find(|graph| &graph.class == class)
            };
            if let (Some(first), Some(second)) = (local.posterior.first(), local.posterior.get(1)) {
                if let (Some(_), Some(graph)) = (graph_of(&first.class), graph_of(&second.class)) {
                    let gain = (graph.log_evidence - self.empty[g]) / temperature;
                    alternatives.push(Alternative {
                        map_probability: local.map_probability(),
                        probability: second.probability,
                        evidence_shift: gain - evaluated.evidence(temperature),
                        parents: members
                            .iter()
                            .zip(&graph.structure.parents)
                            .map(|(global, p)| (*global, map(*p)))
                            .collect(),
                    });
                }
            }
        }
        let structure = Structure { parents };
        let class = structure.class_key(&self.model.objects);
        let log_evidence = self.evidence_of(&self.assignment);
        let mut posterior = vec![GraphPosterior {
            class,
            probability,
            log_evidence,
            particles: self.graphs() * self.config.particles_per_graph,
        }];
        // Runner-ups: one group's second graph with every other group's first.
        for alternative in alternatives {
            let mut parents = structure.parents.clone();
            for (global, parent) in alternative.parents {
                parents[global] = parent;
            }
            let runner_up = Structure { parents };
            posterior.push(GraphPosterior {
                class: runner_up.class_key(&self.model.objects),
                probability: probability / alternative.map_probability.max(1e-300)
                    * alternative.probability,
                log_evidence: log_evidence + alternative.evidence_shift,
                particles: 0,
            });
        }
        // The other assignments explored, each with its groups' MAP graphs.
        for (((canonical, assignment), mass), total) in
            self.explored.iter().zip(&masses).zip(&totals)
        {
            if *canonical == current {
                continue;
            }
            let Some((alternative, within)) = self.map_structure(assignment) else {
                continue;
            };
            let class = alternative.class_key(&self.model.objects);
            let probability = mass * within;
            match posterior.iter_mut().find(|g| g.class == class) {
                Some(entry) => entry.probability += probability,
                None => posterior.push(GraphPosterior {
                    class,
                    probability,
                    log_evidence: *total,
                    particles: 0,
                }),
            }
        }
        posterior.sort_by(|a, b| b.probability.total_cmp(&a.probability));
        let spread = super::estimate::largest_spread(&objects, &structure);
        let mut estimate = Estimate {
            posterior,
            objects,
            structure,
            spread,
            fit: Fit::unknown(),
            settled: false,
            converged: false,
            verdict: None,
            out_of_time: self.deadline.reached(),
            unlisted: 0.0,
        };
        estimate.fit = Fit::of_estimate(
            &self.model,
            &estimate,
            &self.observation,
            self.config.likelihood.model_sigma(),
        );
        estimate.settled =
            converged && estimate.map_probability() >= self.config.convergence.map_mass;
        estimate.converged = estimate.settled && estimate.fit.good && !self.deadline.reached();
        super::calibration::calibrate(&mut estimate, self.model.objects.len());
        let temperature = self.config.temperature.unwrap_or_else(|| {
            let poses: Vec<_> = estimate.objects.iter().map(|o| o.pose).collect();
            let rendered = self.model.render_poses(&estimate.structure, &poses);
            self.whole.correlation_factor(&rendered)
        });
        super::spread::widen(&mut estimate, &self.model, &self.whole, temperature);
        estimate
    }
}

impl FactoredBelief {
    /// An evaluated assignment's structure from its groups' MAP graphs, and the product of
    /// their MAP probabilities; `None` when a group of it is not evaluated.
    fn map_structure(&self, assignment: &[Slot]) -> Option<(Structure, f64)> {
        let mut parents: Vec<Parent> = self
            .model
            .objects
            .iter()
            .map(|o| match &o.held_by {
                Some(robot) => Parent::Held(
                    self.model
                        .robots
                        .iter()
                        .position(|x| x == robot)
                        .unwrap_or(0),
                ),
                None => Parent::Absent,
            })
            .collect();
        let mut within = 1.0;
        for (g, members) in members(assignment, self.groups.len(), &self.model)
            .iter()
            .enumerate()
        {
            if members.is_empty() {
                continue;
            }
            let local = &self.cache.get(&self.key(g, members))?.estimate;
            within *= local.map_probability();
            for (k, &global) in members.iter().enumerate() {
                parents[global] = to_global(local.structure.parents[k], members);
            }
        }
        Some((Structure { parents }, within))
    }
}

/// A group's runner-up graph, to be listed with every other group's MAP graph.
struct Alternative {
    /// The group's MAP class's probability.
    map_probability: f64,
    /// The runner-up class's probability.
    probability: f64,
    /// Its tempered log evidence less the group's (over all its graphs): what listing it
    /// instead of the group's whole belief changes in the assignment's evidence.
    evidence_shift: f64,
    /// The parents it gives the group's members (global indices).
    parents: Vec<(usize, Parent)>,
}

/// A group belief's parent link in the whole model's indices (`members`: the group's objects).
fn to_global(parent: Parent, members: &[usize]) -> Parent {
    match parent {
        Parent::On(p) => Parent::On(members[p]),
        Parent::In(p) => Parent::In(members[p]),
        other => other,
    }
}

/// Each group's members (global indices, sorted by geometry then index).
fn members(assignment: &[Slot], groups: usize, model: &Model) -> Vec<Vec<usize>> {
    let mut out = vec![Vec::new(); groups];
    for (i, slot) in assignment.iter().enumerate() {
        if let Slot::Group(g) = slot {
            out[*g].push(i);
        }
    }
    for members in &mut out {
        members.sort_by(|a, b| {
            (&model.objects[*a].geometry, a).cmp(&(&model.objects[*b].geometry, b))
        });
    }
    out
}

/// What an object adds to the observed volume under the surface seen from above (m³).
fn object_volume(model: &Model, i: usize) -> f64 {
    let geometry = &model.geometries[i];
    match geometry.cavity {
        Some(floor) => {
            (geometry.footprint.area() - floor.area.area()) * geometry.size.z
                + floor.area.area() * floor.z
        }
        None => {
            let fill = if geometry.kind == crate::geometry::ShapeKind::Mesh {
                std::f64::consts::FRAC_PI_4
            } else {
                1.0
            };
            geometry.footprint.area() * geometry.size.z * fill
        }
    }
}

/// The first assignment: held objects in the hand; containers whose walls the image shows
/// ([`rim_groups`]) in the group they are seen in; the rest, largest first, each to the group
/// whose observed volume is least explained so far among those seen as high as the object
/// stands (any group where none is).
fn initial_assignment(
    model: &Model,
    groups: &[Group],
    bounds: &[Option<HeightBounds>],
    at_rims: &[Option<usize>],
) -> Vec<Slot> {
    let n = model.objects.len();
    let mut assignment = vec![Slot::Held; n];
    let mut deficit: Vec<f64> = groups.iter().map(|g| g.volume).collect();
    let mut order: Vec<usize> = Vec::new();
    for i in (0..n).filter(|i| model.objects[*i].held_by.is_none()) {
        match at_rims[i] {
            Some(g) => {
                assignment[i] = Slot::Group(g);
                deficit[g] -= object_volume(model, i);
            }
            None => order.push(i),
        }
    }
    order.sort_by(|a, b| object_volume(model, *b).total_cmp(&object_volume(model, *a)));
    for i in order {
        let height = model.geometries[i].size.z;
        let fits = |g: usize| bounds[g].is_none_or(|b| b.below(height));
        let any_fits = (0..groups.len()).any(fits);
        let (g, _) = deficit
            .iter()
            .enumerate()
            .filter(|(g, _)| !any_fits || fits(*g))
            .max_by(|a, b| a.1.total_cmp(b.1))
            .unwrap_or((0, &0.0));
        assignment[i] = Slot::Group(g);
        deficit[g] -= object_volume(model, i);
    }
    assignment
}

/// Per object, the group a container of its geometry is seen standing in: the image's rims of
/// that geometry ([`ObservedPoints::rims`], most votes first, each footprint once) go to its
/// free objects in turn, each to the group its walls fall in ([`group_at_rim`]). A tray's
/// walls are too thin for the volume the first assignment otherwise goes by, so without this
/// it may start in a group it can hide in, and an estimate that explains the image stops the
/// search before it is moved.
fn rim_groups(model: &Model, groups: &[Group], seen: &ObservedPoints) -> Vec<Option<usize>> {
    let mut at = vec![None; model.objects.len()];
    let mut done: Vec<&str> = Vec::new();
    for (i, geometry) in model.geometries.iter().enumerate() {
        if geometry.cavity.is_none() || done.contains(&geometry.name.as_str()) {
            continue;
        }
        done.push(&geometry.name);
        let free = (i..model.objects.len())
            .filter(|j| model.geometries[*j].name == geometry.name)
            .filter(|j| model.objects[*j].held_by.is_none());
        let mut used: Vec<&RimPose> = Vec::new();
        let apart = 0.5 * geometry.size.x.min(geometry.size.y);
        let rims = seen.rims(&geometry.name).iter().filter(|rim| {
            let fresh = used.iter().all(|u| (u.centre - rim.centre).norm() > apart);
            if fresh {
                used.push(rim);
            }
            fresh
        });
        for (j, rim) in free.zip(rims) {
            at[j] = group_at_rim(model, groups, geometry, rim);
        }
    }
    at
}

/// The group whose pixels hold most of a container's walls standing at `rim` (points around
/// its footprint at half its height, projected), if it holds at least a quarter of them.
fn group_at_rim(
    model: &Model,
    groups: &[Group],
    geometry: &Geometry,
    rim: &RimPose,
) -> Option<usize> {
    const SAMPLES: usize = 16;
    let camera = model.renderer.camera();
    let (width, height) = (camera.intrinsics.width, camera.intrinsics.height);
    let (c, s) = (rim.yaw.cos(), rim.yaw.sin());
    let mut hits = vec![0usize; groups.len()];
    for k in 0..SAMPLES {
        let angle = k as f64 / SAMPLES as f64 * std::f64::consts::TAU;
        let x = 0.5 * geometry.size.x * angle.cos();
        let y = 0.5 * geometry.size.y * angle.sin();
        let wall = Point3::new(
            rim.centre.x + c * x - s * y,
            rim.centre.y + s * x + c * y,
            0.5 * geometry.size.z,
        );
        let Some((u, v, _)) = camera.project(&wall) else {
            continue;
        };
        if u < 0.0 || v < 0.0 || u >= width as f64 || v >= height as f64 {
            continue;
        }
        let pixel = v as usize * width as usize + u as usize;
        for (g, group) in groups.iter().enumerate() {
            hits[g] += usize::from(group.mask[pixel]);
        }
    }
    hits.iter()
        .enumerate()
        .max_by_key(|(_, h)| **h)
        .filter(|(_, h)| **h >= SAMPLES / 4)
        .map(|(g, _)| g)
}

fn log_sum_exp(values: &[f64]) -> f64 {
    let max = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    if max == f64::NEG_INFINITY {
        return f64::NEG_INFINITY;
    }
    max + values.iter().map(|v| (v - max).exp()).sum::<f64>().ln()
}
