//! The belief and its loop: measure every particle, weigh the graphs, test convergence, then
//! resample and diffuse — until converged; predict applies an action, observe takes a new image.

use super::deadline::Deadline;
use super::estimate::{estimate, graph_masses, Estimate};
use super::fit::Fit;
use super::hypotheses::{
    enumerate, flat, neighbours, propose, relabelling, ClassKey, Parent, Structure,
};
use super::initialize::{initial_particles, redraw_object, ObservedPoints};
use super::likelihood::{Likelihood, LikelihoodError};
use super::local::LOCAL_MIN;
use super::model::{FilterConfig, Model};
use super::plausible::admitted;
use super::polish::polish;
use super::predict::{predict_particle, predict_structure, Action};
use super::refine::{score_particles, Search};
use super::resample::{allocate, effective_sample_size, normalized, systematic};
use super::{diffuse, GraphBelief, Particle};
use crate::sensor::DepthImage;
use rand::rngs::ChaCha8Rng;
use rand::{RngExt, SeedableRng};
use rayon::prelude::*;
use serde::Serialize;
use std::collections::BTreeSet;
use std::time::Instant;

/// The temperature before the first measurement, when it is measured.
const INITIAL_TEMPERATURE: f64 = 10.0;

/// Iterations during which every graph keeps `particles_per_graph` particles.
const BURN_IN: usize = 5;

/// Graphs whose tempered log-evidence trails the best by more than this are dropped after
/// burn-in.
const PRUNE: f64 = 30.0;

/// During burn-in, graphs whose best particle trails the best graph's by more than this
/// (tempered) are dropped.
const PRUNE_EARLY: f64 = 300.0;

/// Particles a belief holds at most before graphs get fewer than `particles_per_graph` each.
const PARTICLE_BUDGET: usize = 4000;

/// Particles per graph at least.
const MIN_PER_GRAPH: usize = 20;

/// Iterations run at least after a new observation.
const AFTER_OBSERVATION: usize = 3;

/// Graphs proposed per iteration, at most, when graphs are sampled.
const MCMC_PROPOSALS: usize = 8;

/// Iterations run at least when graphs are sampled.
const MCMC_MIN_ITERATIONS: usize = 12;

/// Graph moves taken from the MAP at most per run ([`super::refine`]).
const MAX_MOVES: usize = 4;

/// Local re-estimates ([`super::local`]) a run takes at most while its estimate does not
/// explain the image.
const MENDS: usize = 3;

/// Iterations after a move, at least, to weigh the newcomer against the old MAP.
const AFTER_MOVE: usize = 3;

/// Iterations after a move, at most. A belief whose estimate never settles (an object hidden
/// for good keeps its spread wide) would otherwise iterate to `max_iterations` after every
/// move: at ten objects, 30 iterations of 3,500 particles each time, for newcomers that are
/// weighed within a few.
const AFTER_MOVE_MOST: usize = 2 * AFTER_MOVE;

/// What one iteration did.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct IterationStats {
    /// 1 for the first iteration after initialization (0 is the initialization itself).
    pub iteration: usize,
    /// The MAP class.
    pub map_class: String,
    /// Its probability.
    pub map_probability: f64,
    /// The largest object position spread in the MAP graph (metres).
    pub spread: f64,
    /// Graph hypotheses alive.
    pub graphs: usize,
    /// Particles in all.
    pub particles: usize,
    /// The diffusion's σ this iteration (metres).
    pub diffusion: f64,
    /// Wall-clock seconds the iteration took.
    pub seconds: f64,
}

/// The belief over scene graphs.
pub struct Belief {
    model: Model,
    config: FilterConfig,
    likelihood: Likelihood,
    points: ObservedPoints,
    graphs: Vec<GraphBelief>,
    sampled: bool,
    rng: ChaCha8Rng,
    iteration: usize,
    /// Iterations `run` does before it trusts the convergence test again (after a new
    /// observation the old convergence means nothing).
    pending: usize,
    /// The convergence test of the last recorded estimate, while nothing has changed since.
    converged: Option<bool>,
    history: Vec<IterationStats>,
    /// What log-likelihoods are divided by (see [`FilterConfig::temperature`]).
    temperature: f64,
    /// MAP classes whose neighbours were searched and found no better (until the next
    /// observation).
    searched: Vec<ClassKey>,
    /// When the current run must stop, and whether it had to.
    deadline: Deadline,
    /// Whether every particle's likelihood is its score against the current observation:
    /// then a measurement need only score the graphs that entered since.
    measured: bool,
}

impl Belief {
    /// A belief over every plausible graph (or, past the enumeration budget, a sampled set),
    /// initialized and measured against `observation` (at the working resolution).
    pub fn new(
        model: Model,
        config: FilterConfig,
        observation: DepthImage,
    ) -> Result<Belief, LikelihoodError> {
        let likelihood = Likelihood::new(config.likelihood, observation, &model.renderer)?;
        let points = ObservedPoints::new(likelihood.observation(), &model);
        let temperature = config.temperature.unwrap_or(INITIAL_TEMPERATURE);
        let mut belief = Belief {
            temperature,
            rng: ChaCha8Rng::seed_from_u64(config.seed),
            model,
            config,
            likelihood,
            points,
            graphs: Vec::new(),
            sampled: false,
            iteration: 0,
            pending: 0,
            converged: None,
            history: Vec::new(),
            searched: Vec::new(),
            deadline: Deadline::default(),
            measured: false,
        };
        let start = Instant::now();
        let structures: Vec<Structure> = match enumerate(
            &belief.model.objects,
            &belief.model.robots,
            &database_of(&belief.model),
            belief.config.enumeration_budget,
        ) {
            Some(classes) => admitted(
                classes.into_iter().map(|(s, _)| s).collect(),
                &belief.model,
                &belief.points,
            ),
            None => {
                belief.sampled = true;
                belief.sample_structures()
            }
        };
        let count = belief.per_graph_for(structures.len());
        belief.add_graphs(structures, count);
        belief.measure();
        belief.record(start, 0.0);
        Ok(belief)
    }

    /// The fixed part of the world.
    pub fn model(&self) -> &Model {
        &self.model
    }

    /// The graph hypotheses and their particles.
    pub fn graphs(&self) -> &[GraphBelief] {
        &self.graphs
    }

    /// Whether graphs are sampled (MCMC) rather than enumerated.
    pub fn is_sampled(&self) -> bool {
        self.sampled
    }

    /// Every iteration so far, the initialization first.
    pub fn history(&self) -> &[IterationStats] {
        &self.history
    }

    /// The likelihood (with its observation).
    pub fn likelihood(&self) -> &Likelihood {
        &self.likelihood
    }

    /// The current estimate, with its fit to the observation (converged only when good).
    pub fn estimate(&self) -> Estimate {
        let convergence = self.config.convergence;
        let mut estimate = estimate(
            &self.graphs,
            &self.model,
            convergence.map_mass,
            convergence.pose_std,
            self.temperature,
            self.config.estimate_yaw,
        );
        estimate.fit = self.fit(&estimate);
        estimate.settled = estimate.converged;
        estimate.out_of_time = self.deadline.reached();
        estimate.converged &= estimate.fit.good && !estimate.out_of_time;
        estimate
    }

    /// How well an estimate's mean poses explain the observation.
    pub fn fit(&self, estimate: &Estimate) -> Fit {
        Fit::of_estimate(
            &self.model,
            estimate,
            self.likelihood.observation(),
            self.config.likelihood.model_sigma(),
        )
    }

    /// Iterates until the estimate converges or `max_iterations` pass, then takes graph moves
    /// from the MAP while one explains the image better ([`super::refine`]), iterating again
    /// after each; `progress` sees each iteration's statistics. Returns the final estimate.
    pub fn run(&mut self, mut progress: impl FnMut(&IterationStats)) -> Estimate {
        self.deadline = Deadline::start(self.config.time_limit);
        // Sampled graphs need iterations to explore before a converged cloud means anything.
        let least = if self.sampled {
            MCMC_MIN_ITERATIONS.min(self.config.max_iterations)
        } else {
            0
        };
        let least = least.max(self.pending.min(self.config.max_iterations));
        // Several graphs: none is decided before each cloud has had its burn-in to find its own
        // optimum (a hidden object's cloud needs iterations to find where it can hide).
        let least = if self.graphs.len() > 1 && self.iteration == 0 {
            least.max(BURN_IN.min(self.config.max_iterations))
        } else {
            least
        };
        self.pending = 0;
        self.settle(least, self.config.max_iterations, &mut progress);
        self.take_moves(&mut progress);
        // An estimate that does not explain the image gets up to MENDS looks where it fails;
        // one that does, second looks at the stacks it may still have wrong, each stack once.
        let mut looked = Vec::new();
        let mut mends = 0;
        while mends < MENDS && self.model.objects.len() >= LOCAL_MIN && !self.deadline.passed() {
            let good = self.estimate().fit.good;
            match self.mend(good, &mut looked) {
                Some(true) => {
                    mends += 1;
                    self.settle(AFTER_MOVE, AFTER_MOVE_MOST, &mut progress);
                    self.take_moves(&mut progress);
                }
                Some(false) if good => {}
                _ => break,
            }
        }
        self.estimate()
    }

    /// Graph moves from the MAP while one beats it, each followed by a few iterations.
    fn take_moves(&mut self, progress: &mut impl FnMut(&IterationStats)) {
        for _ in 0..MAX_MOVES {
            if self.deadline.passed() {
                break;
            }
            let Some(better) = self.take_move() else {
                break;
            };
            self.settle(AFTER_MOVE, AFTER_MOVE_MOST, progress);
            if !better {
                break;
            }
        }
    }

    /// A graph's new particles (from a move or a mend) enter the belief: the same graph, or
    /// one of its class under another labelling of identical objects, keeps its likelier rest
    /// (the newcomers' poses relabelled to the graph's own labelling), a new one joins.
    fn enter(&mut self, structure: Structure, mut particles: Vec<Particle>) {
        let objects = &self.model.objects;
        let class = structure.class_key(objects);
        match self.graphs.iter_mut().find(|g| g.class == class) {
            // Another labelling of the same scene: its poses go to the objects they are in
            // the graph's labelling, so the labels a robot acting on the estimate keeps
            // track of do not swap because a search happened to find them the other way.
            Some(graph) if graph.structure != structure => {
                match relabelling(&structure, &graph.structure, objects) {
                    Some(map) => {
                        for particle in &mut particles {
                            let poses = particle.poses.clone();
                            for (i, pose) in poses.into_iter().enumerate() {
                                particle.poses[map[i]] = pose;
                            }
                        }
                        merge(&mut graph.particles, particles);
                    }
                    None => {
                        graph.structure = structure;
                        graph.particles = particles;
                    }
                }
            }
            Some(graph) => merge(&mut graph.particles, particles),
            None => self.graphs.push(GraphBelief {
                structure,
                class,
                particles,
                log_evidence: f64::NEG_INFINITY,
            }),
        }
    }

    /// Re-estimates the MAP's worst-explained stacks around the rest ([`super::local`]) — or,
    /// when its estimate explains the image (`good`), the next stacks it may still have wrong
    /// and has not `looked` at; the mended sample, when better, enters the belief as its
    /// graph's cloud. `None` when there was nothing to look at, else whether it entered.
    fn mend(&mut self, good: bool, looked: &mut Vec<usize>) -> Option<bool> {
        let (from, best) = self.best_particle()?;
        let search = Search {
            model: &self.model,
            likelihood: &self.likelihood,
            points: &self.points,
            config: &self.config,
        };
        let (left, seed) = (self.deadline.left(), self.rng.random());
        let before = looked.len();
        let mended = search.mend(&from, &best, good, looked, left, seed);
        let Some((structure, particle)) = mended else {
            return (looked.len() > before).then_some(false);
        };
        self.enter(
            structure,
            vec![particle; self.config.particles_per_graph.max(1)],
        );
        self.measure();
        self.converged = None;
        Some(true)
    }

    /// Iterates at least `least` times, then until converged or `most` (at most
    /// `max_iterations`) pass — or the deadline, after one iteration.
    fn settle(&mut self, least: usize, most: usize, progress: &mut impl FnMut(&IterationStats)) {
        let mut done = 0;
        let most = most.min(self.config.max_iterations);
        while done < most && (done < least || !self.is_converged()) {
            if done > 0 && self.deadline.passed() {
                break;
            }
            let stats = self.iterate();
            progress(&stats);
            done += 1;
        }
    }

    /// Searches the MAP graph's neighbours from its best particle; those as good as it or
    /// better enter the belief (or, when alive already, get the search's particles). `None`
    /// when none did, else whether one beat the MAP.
    fn take_move(&mut self) -> Option<bool> {
        let (from, mut best) = self.best_particle()?;
        let objects = &self.model.objects;
        let key = from.class_key(objects);
        if self.searched.contains(&key) {
            return None;
        }
        self.searched.push(key);
        let candidates = neighbours(&from, objects, &database_of(&self.model));
        let search = Search {
            model: &self.model,
            likelihood: &self.likelihood,
            points: &self.points,
            config: &self.config,
        };
        // The MAP is compared at its optimum, as every neighbour is ([`super::polish`]), with
        // an object it parked out of sight moved to pixels it leaves unexplained where that
        // is better ([`Search::relocate`]); the particle joins its cloud.
        polish(
            &self.model,
            &self.likelihood,
            &from,
            &mut best,
            self.config.estimate_yaw,
        );
        if let Some(moved) = search.relocate(&from, &best, self.rng.random()) {
            best = moved;
        }
        if let Some(graph) = self.graphs.iter_mut().find(|g| g.structure == from) {
            if let Some(worst) = graph
                .particles
                .iter_mut()
                .min_by(|a, b| a.log_likelihood.total_cmp(&b.log_likelihood))
            {
                *worst = best.clone();
            }
            // The evidence must count the polished particle, or a cloud whose best was found
            // only by the polish is weighed at its stragglers' mean.
            graph.log_evidence = log_mean_exp(graph.particles.iter().map(|p| p.log_likelihood));
        }
        let seed = self.rng.random();
        let found = search.good_moves(&from, &best, candidates, self.temperature, seed);
        if found.is_empty() {
            return None;
        }
        let better = found
            .first()
            .is_some_and(|(_, particles)| particles[0].log_likelihood > best.log_likelihood);
        for (structure, particles) in found {
            self.enter(structure, particles);
        }
        self.measure();
        self.converged = None;
        // Entrants as good as the MAP are weighed once; only a better one moves the MAP and
        // earns a search from there.
        Some(better)
    }

    /// One iteration: resample, diffuse, measure; graphs re-weighed; MCMC proposals when
    /// graphs are sampled.
    pub fn iterate(&mut self) -> IterationStats {
        let start = Instant::now();
        self.iteration += 1;
        let sigma = diffuse::sigma(
            self.config.diffusion_start,
            self.config.diffusion_decay,
            self.config.diffusion_min,
            self.iteration - 1,
        );
        if self.sampled {
            self.mcmc_step();
        }
        self.resample();
        let (model, estimate_yaw) = (&self.model, self.config.estimate_yaw);
        let seeds: Vec<u64> = (0..self.graphs.len()).map(|_| self.rng.random()).collect();
        let injection =
            self.config.injection * self.config.injection_decay.powi(self.iteration as i32 - 1);
        let injection = if injection < 0.02 { 0.0 } else { injection };
        let (initialization, points) = (self.config.initialization, &self.points);
        self.graphs
            .par_iter_mut()
            .zip(seeds)
            .for_each(|(graph, seed)| {
                let mut rng = ChaCha8Rng::seed_from_u64(seed);
                for particle in &mut graph.particles {
                    diffuse::diffuse(
                        particle,
                        &graph.structure,
                        model,
                        sigma,
                        estimate_yaw,
                        &mut rng,
                    );
                }
                let fresh = (graph.particles.len() as f64 * injection).floor() as usize;
                if fresh > 0 {
                    // The least likely particles go (resampling sorts them by likelihood): half are
                    // drawn afresh, half are copies of the best with one object drawn afresh, so a
                    // cloud stuck with one object wrong can fix it without losing the others.
                    let whole = fresh / 2;
                    let new = initial_particles(
                        &graph.structure,
                        model,
                        whole,
                        initialization,
                        estimate_yaw,
                        points,
                        &mut rng,
                    );
                    let len = graph.particles.len();
                    graph.particles.splice(len - whole.., new);
                    let present = graph.structure.order();
                    let free: Vec<usize> = present
                        .into_iter()
                        .filter(|i| model.support(graph.structure.parents[*i]).is_some())
                        .collect();
                    if !free.is_empty() {
                        let best = graph.particles.len() - fresh;
                        for k in 0..fresh - whole {
                            let mut copy = graph.particles[k % best.max(1)].clone();
                            let object = free[rng.random_range(0..free.len())];
                            redraw_object(
                                &mut copy,
                                &graph.structure,
                                model,
                                object,
                                initialization,
                                estimate_yaw,
                                points,
                                &mut rng,
                            );
                            graph.particles[best + k] = copy;
                        }
                    }
                }
            });
        self.measure();
        self.record(start, sigma)
    }

    /// Applies a robot action to every hypothesis (`spread`: placement noise, metres). Graphs
    /// that become the same class merge.
    pub fn predict(&mut self, action: &Action, spread: f64) {
        self.converged = None;
        self.measured = false;
        let mut merged: Vec<GraphBelief> = Vec::new();
        for graph in std::mem::take(&mut self.graphs) {
            let after = predict_structure(&graph.structure, action);
            let class = after.class_key(&self.model.objects);
            let mut particles = graph.particles;
            for particle in &mut particles {
                predict_particle(
                    particle,
                    &graph.structure,
                    &after,
                    action,
                    &self.model,
                    spread,
                    &mut self.rng,
                );
            }
            match merged.iter_mut().find(|g| g.class == class) {
                Some(existing) => existing.particles.extend(particles),
                None => merged.push(GraphBelief {
                    structure: after,
                    class,
                    particles,
                    log_evidence: graph.log_evidence,
                }),
            }
        }
        self.graphs = merged;
    }

    /// One turn of the filter after the robot acted: the action's prediction (`acted`, with its
    /// placement spread in metres; `None` when it failed or nothing was done), the new
    /// observation, the hypotheses brought in line with proprioception (`held`, as
    /// [`Belief::refresh`]), and — when the world contradicted the belief — every graph's
    /// particles started afresh. The order is the filter's to keep: graphs that enter on refresh
    /// start from the new image. A contradicted belief keeps none of its particles, so the new
    /// image measures only the fresh ones (once, not three times).
    pub fn update(
        &mut self,
        acted: Option<(&Action, f64)>,
        observation: DepthImage,
        held: &[Option<usize>],
        contradicted: bool,
    ) -> Result<(), LikelihoodError> {
        if let Some((action, spread)) = acted {
            self.predict(action, spread);
        }
        if !contradicted {
            self.observe(observation)?;
            self.refresh(held);
            return Ok(());
        }
        let start = Instant::now();
        self.take(observation)?;
        self.refresh(held);
        self.restart();
        self.record(start, 0.0);
        Ok(())
    }

    /// Takes a new observation (after an action): measures every particle against it and
    /// restarts the diffusion's annealing from half its starting σ.
    pub fn observe(&mut self, observation: DepthImage) -> Result<(), LikelihoodError> {
        self.take(observation)?;
        let start = Instant::now();
        self.measure();
        // The world may have changed in ways no action predicts (a failed grasp, an object
        // that appeared): the less likely half of every graph's particles starts afresh from
        // what the new image shows, the likelier half carries the prediction on.
        self.reseed(0.5, 0);
        self.record(start, 0.0);
        Ok(())
    }

    /// The new observation in place of the old, no particle measured against it yet; the
    /// annealing and the graph search start again.
    fn take(&mut self, observation: DepthImage) -> Result<(), LikelihoodError> {
        self.likelihood =
            Likelihood::new(self.config.likelihood, observation, &self.model.renderer)?;
        self.points = ObservedPoints::new(self.likelihood.observation(), &self.model);
        self.measured = false;
        self.iteration = 1;
        self.pending = AFTER_OBSERVATION;
        self.searched.clear();
        Ok(())
    }

    /// Starts every graph's particles afresh from the current observation, keeping the graph
    /// hypotheses: what to do when the world has contradicted the belief (an action found
    /// nothing where the estimate put an object). Each graph gets its share of the particle
    /// budget ([`PARTICLE_BUDGET`]), not more.
    pub fn restart(&mut self) {
        self.converged = None;
        self.searched.clear();
        let count = self.per_graph_for(self.graphs.len());
        self.reseed(0.0, count);
        self.iteration = 1;
        self.pending = AFTER_OBSERVATION;
    }

    /// Keeps the likelier `keep` share of each graph's particles (measured against the current
    /// observation) and draws the rest afresh from it, `at_least` particles a graph in all;
    /// measures the fresh ones (in parallel over graphs and particles).
    fn reseed(&mut self, keep: f64, at_least: usize) {
        let (model, config, points) = (&self.model, &self.config, &self.points);
        let likelihood = &self.likelihood;
        let seeds: Vec<u64> = (0..self.graphs.len()).map(|_| self.rng.random()).collect();
        self.graphs
            .par_iter_mut()
            .zip(seeds)
            .for_each(|(graph, seed)| {
                let mut rng = ChaCha8Rng::seed_from_u64(seed);
                let count = graph.particles.len().max(at_least);
                let kept = ((graph.particles.len() as f64 * keep).ceil() as usize)
                    .min(graph.particles.len());
                graph
                    .particles
                    .sort_by(|a, b| b.log_likelihood.total_cmp(&a.log_likelihood));
                graph.particles.truncate(kept);
                let fresh = initial_particles(
                    &graph.structure,
                    model,
                    count - kept,
                    config.initialization,
                    config.estimate_yaw,
                    points,
                    &mut rng,
                );
                graph.particles.extend(fresh);
                score_particles(
                    model,
                    likelihood,
                    &graph.structure,
                    &mut graph.particles[kept..],
                );
                graph.log_evidence = log_mean_exp(graph.particles.iter().map(|p| p.log_likelihood));
            });
        if self.config.temperature.is_none() {
            self.temperature = self.measured_temperature();
        }
    }

    /// Brings the hypotheses in line with proprioception — which object each hand holds
    /// (`held[i]`: the robot index holding object `i`) — after an action: graphs that disagree
    /// go, and the plausible graphs missing from the belief (an action failed, an object was
    /// dropped, appeared or moved unseen) enter, measured against the current image. Within the
    /// enumeration budget; sampled beliefs only drop the disagreeing graphs. Where more are
    /// missing than the particle budget has room for at [`MIN_PER_GRAPH`] particles each (a
    /// 6-object scene has hundreds), each is first measured by one particle and the likeliest
    /// enter.
    pub fn refresh(&mut self, held: &[Option<usize>]) {
        self.converged = None;
        for (object, hand) in self.model.objects.iter_mut().zip(held) {
            object.held_by = hand.map(|r| self.model.robots[r].clone());
        }
        let agrees = |structure: &Structure| {
            structure
                .parents
                .iter()
                .zip(held)
                .all(|(parent, hand)| match (parent, hand) {
                    (Parent::Held(r), Some(h)) => r == h,
                    (Parent::Held(_), None) | (_, Some(_)) => false,
                    _ => true,
                })
        };
        self.graphs.retain(|g| agrees(&g.structure));
        if self.sampled {
            if self.graphs.is_empty() {
                let structures = self.sample_structures();
                self.add_graphs(structures, self.config.particles_per_graph);
                self.measured = false;
            }
            return;
        }
        let Some(classes) = enumerate(
            &self.model.objects,
            &self.model.robots,
            &database_of(&self.model),
            self.config.enumeration_budget,
        ) else {
            return;
        };
        let structures = classes.into_iter().map(|(s, _)| s).collect();
        let mut known: BTreeSet<ClassKey> = self.graphs.iter().map(|g| g.class.clone()).collect();
        let missing: Vec<Structure> = admitted(structures, &self.model, &self.points)
            .into_iter()
            .filter(|s| known.insert(s.class_key(&self.model.objects)))
            .collect();
        if missing.is_empty() {
            return;
        }
        // A newcomer needs its own burn-in before a converged incumbent means much.
        self.pending = self.pending.max(BURN_IN + 2);
        let room = (PARTICLE_BUDGET / MIN_PER_GRAPH).saturating_sub(self.graphs.len());
        let mut newcomers = self.newcomers(missing, 1);
        let (model, likelihood) = (&self.model, &self.likelihood);
        newcomers.par_iter_mut().for_each(|graph| {
            score_particles(model, likelihood, &graph.structure, &mut graph.particles);
            graph.log_evidence = log_mean_exp(graph.particles.iter().map(|p| p.log_likelihood));
        });
        if newcomers.len() > room {
            newcomers.sort_by(|a, b| b.log_evidence.total_cmp(&a.log_evidence));
            newcomers.truncate(room.max(1));
        }
        let count = self.config.particles_per_graph.saturating_sub(1);
        let fresh = self.newcomers(
            newcomers.iter().map(|g| g.structure.clone()).collect(),
            count,
        );
        for (mut graph, more) in newcomers.into_iter().zip(fresh) {
            graph.particles.extend(more.particles);
            self.graphs.push(graph);
        }
    }

    /// A graph for each structure with `count` fresh particles, each object that stands where
    /// it stands in the most likely graph at that graph's most likely pose (unmeasured).
    fn newcomers(&mut self, structures: Vec<Structure>, count: usize) -> Vec<GraphBelief> {
        let template = self.best_particle();
        self.fresh_graphs(structures, count)
            .into_iter()
            .map(|mut graph| {
                if let Some((from, best)) = &template {
                    for fresh in &mut graph.particles {
                        for i in 0..graph.structure.parents.len() {
                            if graph.structure.parents[i] == from.parents[i]
                                && matches!(
                                    from.parents[i],
                                    Parent::Table | Parent::On(_) | Parent::In(_)
                                )
                            {
                                fresh.poses[i] = best.poses[i];
                            }
                        }
                    }
                }
                graph
            })
            .collect()
    }

    /// The most likely graph's structure and its most likely particle.
    pub(super) fn best_particle(&self) -> Option<(Structure, Particle)> {
        let masses = graph_masses(&self.graphs, self.temperature);
        let (index, _) = masses
            .iter()
            .enumerate()
            .max_by(|a, b| a.1.total_cmp(b.1))?;
        let graph = &self.graphs[index];
        let particle = graph
            .particles
            .iter()
            .max_by(|a, b| a.log_likelihood.total_cmp(&b.log_likelihood))?;
        Some((graph.structure.clone(), particle.clone()))
    }

    fn add_graphs(&mut self, structures: Vec<Structure>, count: usize) {
        let graphs = self.fresh_graphs(structures, count);
        self.graphs.extend(graphs);
    }

    /// A graph for each structure with `count` particles drawn from the observation
    /// (unmeasured). The graphs are drawn in parallel, each from a seed of the belief's stream,
    /// so the draw does not depend on the number of threads.
    fn fresh_graphs(&mut self, structures: Vec<Structure>, count: usize) -> Vec<GraphBelief> {
        let seeded: Vec<(Structure, u64)> = structures
            .into_iter()
            .map(|structure| (structure, self.rng.random()))
            .collect();
        let belief = &*self;
        seeded
            .into_par_iter()
            .map(|(structure, seed)| {
                let particles = initial_particles(
                    &structure,
                    &belief.model,
                    count,
                    belief.config.initialization,
                    belief.config.estimate_yaw,
                    &belief.points,
                    &mut ChaCha8Rng::seed_from_u64(seed),
                );
                let class = structure.class_key(&belief.model.objects);
                GraphBelief {
                    structure,
                    class,
                    particles,
                    log_evidence: f64::NEG_INFINITY,
                }
            })
            .collect()
    }

    /// Renders and scores every particle (in parallel), then each graph's evidence.
    fn measure(&mut self) {
        self.measure_from(0);
    }

    /// Renders and scores the particles of the graphs from index `first` on (in parallel),
    /// then their evidence; the temperature is measured again over all graphs.
    fn measure_from(&mut self, first: usize) {
        for graph in &mut self.graphs[first..] {
            score_particles(
                &self.model,
                &self.likelihood,
                &graph.structure,
                &mut graph.particles,
            );
            graph.log_evidence = log_mean_exp(graph.particles.iter().map(|p| p.log_likelihood));
        }
        if self.config.temperature.is_none() {
            self.temperature = self.measured_temperature();
        }
        self.measured = true;
    }

    /// The correlation factor of the most likely graph's best particle's residual.
    fn measured_temperature(&self) -> f64 {
        let Some((structure, particle)) = self.best_particle() else {
            return self.temperature;
        };
        let workspace = self.model.render_poses(&structure, &particle.poses);
        self.likelihood.correlation_factor(&workspace)
    }

    /// What log-likelihoods are divided by now.
    pub fn temperature(&self) -> f64 {
        self.temperature
    }

    /// Shares the particles out by posterior (with the floor; sampled graphs none past
    /// `particles_per_graph`), then resamples each graph systematically when its effective
    /// sample size is below half or its share changed.
    fn resample(&mut self) {
        // Burn-in: every graph keeps its full share until its cloud has had a few iterations
        // to find its own optimum; only then does the posterior move particles between graphs.
        // Graphs whose best particle is hopeless leave early, so many graphs cost less.
        if self.iteration >= 2 {
            self.prune(if self.iteration <= BURN_IN {
                PRUNE_EARLY
            } else {
                PRUNE
            });
        }
        let per_graph = self.per_graph_for(self.graphs.len());
        let floor = ((per_graph as f64 * self.config.floor_fraction).round() as usize).max(1);
        let counts = if self.iteration <= BURN_IN {
            vec![per_graph; self.graphs.len()]
        } else {
            // Sampled graphs are a fixed population (MCMC retires one only for a proposal),
            // most of negligible mass: their particles are taken down to the floor but not
            // piled onto the favourite, whose cloud stays the size it had in burn-in. At ten
            // objects the 32 graphs' 3,200 particles went to one cloud for the whole run.
            // Enumerated graphs are pruned instead, so their total falls as they decide.
            let masses = graph_masses(&self.graphs, self.temperature);
            let most = if self.sampled { per_graph } else { usize::MAX };
            allocate(&masses, per_graph * self.graphs.len(), floor)
                .into_iter()
                .map(|count| count.min(most))
                .collect()
        };
        let temperature = self.temperature.max(1e-9);
        for (graph, count) in self.graphs.iter_mut().zip(counts) {
            let weights = normalized(
                &graph
                    .particles
                    .iter()
                    .map(|p| p.log_likelihood / temperature)
                    .collect::<Vec<_>>(),
            );
            let ess = effective_sample_size(&weights);
            if count != graph.particles.len() || ess < graph.particles.len() as f64 / 2.0 {
                let picked = systematic(&weights, count, &mut self.rng);
                graph.particles = picked
                    .into_iter()
                    .map(|i| graph.particles[i].clone())
                    .collect();
            }
            graph
                .particles
                .sort_by(|a, b| b.log_likelihood.total_cmp(&a.log_likelihood));
        }
    }

    /// Particles per graph when `graphs` graphs share the belief: `particles_per_graph`, or
    /// fewer (20 at least) when more than [`PARTICLE_BUDGET`] particles would be needed — a
    /// belief over hundreds of graphs spends its first iterations telling them apart, which a
    /// small cloud each does as well.
    fn per_graph_for(&self, graphs: usize) -> usize {
        let budget = PARTICLE_BUDGET / graphs.max(1);
        self.config
            .particles_per_graph
            .min(budget.max(MIN_PER_GRAPH))
    }

    /// Graphs that trail the best by more than `margin` tempered log-units leave the belief
    /// (by evidence after burn-in; by their best particle during it, since clouds still
    /// spread): their particles would only measure what is already decided. Sampled beliefs
    /// retire graphs by MCMC instead.
    fn prune(&mut self, margin: f64) {
        if self.sampled || self.graphs.len() < 2 {
            return;
        }
        let temperature = self.temperature.max(1e-9);
        let early = self.iteration <= BURN_IN;
        let score = |g: &GraphBelief| {
            if early {
                g.particles
                    .iter()
                    .map(|p| p.log_likelihood)
                    .fold(f64::NEG_INFINITY, f64::max)
                    / temperature
            } else {
                g.log_evidence / temperature
            }
        };
        let best = self
            .graphs
            .iter()
            .map(score)
            .fold(f64::NEG_INFINITY, f64::max);
        if best.is_finite() {
            self.graphs.retain(|g| score(g) >= best - margin);
        }
    }

    fn sample_structures(&mut self) -> Vec<Structure> {
        let database = database_of(&self.model);
        let start = flat(&self.model.objects, &self.model.robots);
        let mut structures = vec![start.clone()];
        let mut current = start;
        for _ in 0..self.config.sampled_graphs * 20 {
            if structures.len() >= self.config.sampled_graphs {
                break;
            }
            let Some(next) = propose(&current, &self.model.objects, &database, &mut self.rng)
            else {
                break;
            };
            let key = next.class_key(&self.model.objects);
            if !structures
                .iter()
                .any(|s| s.class_key(&self.model.objects) == key)
            {
                structures.push(next.clone());
            }
            current = next;
        }
        structures
    }

    /// Population MCMC over graphs: the weakest graphs retire and proposals — one move from a
    /// graph drawn by posterior mass — take their place, to compete by their evidence.
    fn mcmc_step(&mut self) {
        let database = database_of(&self.model);
        let masses = graph_masses(&self.graphs, self.temperature);
        let mut order: Vec<usize> = (0..self.graphs.len()).collect();
        order.sort_by(|a, b| masses[*a].total_cmp(&masses[*b]));
        let retire: Vec<usize> = order
            .iter()
            .copied()
            .take_while(|i| masses[*i] < 1e-2)
            .take(MCMC_PROPOSALS)
            .collect();
        let mut proposals = Vec::new();
        for _ in 0..retire.len() {
            let from = systematic(&masses, 1, &mut self.rng)[0];
            if let Some(next) = propose(
                &self.graphs[from].structure,
                &self.model.objects,
                &database,
                &mut self.rng,
            ) {
                let key = next.class_key(&self.model.objects);
                if !self.graphs.iter().any(|g| g.class == key)
                    && !proposals
                        .iter()
                        .any(|s: &Structure| s.class_key(&self.model.objects) == key)
                {
                    proposals.push(next);
                }
            }
        }
        let mut retire = retire;
        retire.truncate(proposals.len());
        retire.sort_unstable_by(|a, b| b.cmp(a));
        for index in retire {
            self.graphs.swap_remove(index);
        }
        let first = self.graphs.len();
        self.add_graphs(proposals, self.config.particles_per_graph);
        // Proposals enter unmeasured; measure them now so resampling can weigh them. The
        // incumbents were measured at the end of the last iteration: scoring them again would
        // give the same numbers at the cost of a second iteration's renders.
        self.measure_from(if self.measured { first } else { 0 });
    }

    /// The convergence test, from the last recorded estimate when it is current.
    fn is_converged(&self) -> bool {
        self.converged.unwrap_or_else(|| self.estimate().settled)
    }

    fn record(&mut self, start: Instant, diffusion: f64) -> IterationStats {
        let estimate = self.estimate();
        self.converged = Some(estimate.settled);
        let stats = IterationStats {
            iteration: self.iteration,
            map_class: estimate.map_class().to_string(),
            map_probability: estimate.map_probability(),
            spread: estimate.spread,
            graphs: self.graphs.len(),
            particles: self.graphs.iter().map(|g| g.particles.len()).sum(),
            diffusion,
            seconds: start.elapsed().as_secs_f64(),
        };
        self.history.push(stats.clone());
        stats
    }
}

/// A geometry database holding the model's geometries (for hypothesis plausibility).
fn database_of(model: &Model) -> crate::geometry::GeometryDb {
    let mut database = crate::geometry::GeometryDb::empty();
    for geometry in &model.geometries {
        database.insert(geometry.clone());
    }
    database
}

/// A cloud's likelier particles kept, as many as `newcomers` replace of its least likely,
/// and the newcomers added.
fn merge(cloud: &mut Vec<Particle>, newcomers: Vec<Particle>) {
    let keep = cloud.len().saturating_sub(newcomers.len());
    cloud.sort_by(|a, b| b.log_likelihood.total_cmp(&a.log_likelihood));
    cloud.truncate(keep);
    cloud.extend(newcomers);
}

/// log(mean(exp(x))) without overflow; −∞ for no finite value.
fn log_mean_exp(values: impl Iterator<Item = f64>) -> f64 {
    let values: Vec<f64> = values.collect();
    let max = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    if max == f64::NEG_INFINITY {
        return f64::NEG_INFINITY;
    }
    max + (values.iter().map(|v| (v - max).exp()).sum::<f64>() / values.len() as f64).ln()
}
