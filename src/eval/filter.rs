//! The filter's evaluation harness: simulate a Kinect observation of a known scene, run the
//! filter, and compare its MAP estimate with the truth — graph class, per-object position error
//! under the best matching of interchangeable objects, whether each reported 95% interval
//! covers the truth, the fit, iterations and time. [`Table`] sums trials up (medians and tails,
//! calibration). Tests run it on a few seeds; `cargo run --release --example evaluate_filter`
//! prints the full tables.

use super::clutter::Arrangement;
use crate::filter::{known_objects, structure_of, Estimate, FilterConfig, Model, ModelError};
use crate::filter::{FactoredBelief, KnownObject, Parent};
use crate::geometry::GeometryDb;
use crate::pddl::deadline::process_cpu_time;
use crate::render::Renderer;
use crate::scene::SceneGraph;
use crate::sensor::table::{Table, FITTED_TABLE};
use crate::sensor::{Camera, DepthImage, KinectNoise};
use serde::Serialize;
use std::time::Instant;

/// The outcome of one estimate against the truth.
#[derive(Clone, Debug, PartialEq, Serialize, serde::Deserialize)]
pub struct Trial {
    /// How many objects the scene holds.
    pub objects: usize,
    /// The arrangements the scene holds.
    pub arrangements: Vec<Arrangement>,
    /// The true graph class.
    pub true_class: String,
    /// The MAP graph class.
    pub map_class: String,
    /// Whether the MAP graph class is the true one.
    pub correct: bool,
    /// The MAP class's probability, as reported (calibrated).
    pub map_probability: f64,
    /// The MAP class's probability as the search found it, before calibration.
    #[serde(default)]
    pub search_probability: f64,
    /// What the estimate showed of itself ([`crate::filter::Verdict`]).
    #[serde(default)]
    pub verdict: Option<crate::filter::Verdict>,
    /// Each present object's position error (metres), objects of one geometry matched to
    /// minimize the total; empty when the graph is wrong.
    pub errors: Vec<f64>,
    /// For each of those objects, whether its reported 95% interval holds the truth.
    pub covered: Vec<bool>,
    /// For each of those objects, the truth's offset from the estimate in x and y and the
    /// reported position covariance (xx, xy, yy), metres and m²: what a calibration of the
    /// intervals reads.
    #[serde(default)]
    pub offsets: Vec<[f64; 5]>,
    /// Of those objects whose yaw is estimated, the yaw error (radians, modulo the shape's
    /// symmetry) and whether ±1.96 reported yaw spreads hold the truth.
    #[serde(default)]
    pub yaw: Vec<(f64, bool)>,
    /// Iterations run.
    pub iterations: usize,
    /// Whether the convergence test held at the end.
    pub converged: bool,
    /// The share of valid observed pixels the estimate explains.
    pub explained: f64,
    /// Wall-clock seconds of the whole estimate.
    pub seconds: f64,
    /// CPU seconds of the whole estimate, every thread's (on a machine busy with other work,
    /// what the estimate itself cost; on an idle 2-core one, about twice the wall clock).
    #[serde(default)]
    pub cpu_seconds: f64,
}

impl Trial {
    /// What a reliability table is fitted on: the scene's size, the verdict, the search's MAP
    /// probability and whether the MAP was right (`None` for older logs without a verdict).
    pub fn calibration_case(
        &self,
    ) -> Option<(
        crate::filter::calibration::SceneSize,
        crate::filter::Verdict,
        f64,
        bool,
    )> {
        let size = crate::filter::calibration::SceneSize::of(self.objects);
        Some((size, self.verdict?, self.search_probability, self.correct))
    }

    /// The median of the per-object errors (`None` when the graph is wrong).
    pub fn median_error(&self) -> Option<f64> {
        let mut errors = self.errors.clone();
        errors.sort_by(f64::total_cmp);
        errors.get(errors.len() / 2).copied()
    }
}

/// What `sensor` reports of `truth` (noise drawn from `seed`), downsampled to the working
/// resolution: a simulated observation.
pub fn simulated_observation(
    truth: &SceneGraph,
    database: &GeometryDb,
    camera: &Camera,
    sensor: &KinectNoise,
    seed: u64,
    downsample: u32,
) -> Result<DepthImage, ModelError> {
    let table = table_geometry(truth);
    let full =
        Renderer::new(*camera, database, &table).map_err(|_| ModelError::UnknownTable(table))?;
    Ok(sensor
        .apply(&full.render_scene(truth, database), camera, seed)
        .downsampled(downsample))
}

/// The geometry of `truth`'s table (the bundled table top when it names none).
fn table_geometry(truth: &SceneGraph) -> String {
    truth
        .geometry_name(truth.table())
        .unwrap_or("table-top")
        .to_string()
}

/// What an estimate of `truth` starts from: the filter's model of its objects (held ones in the
/// hand) at `config`'s working resolution, and a Kinect observation of it drawn from `seed`.
pub fn estimation_setup(
    truth: &SceneGraph,
    database: &GeometryDb,
    camera: &Camera,
    sensor: &KinectNoise,
    config: &FilterConfig,
    seed: u64,
) -> Result<(Model, DepthImage), ModelError> {
    let table = table_geometry(truth);
    let observation =
        simulated_observation(truth, database, camera, sensor, seed, config.downsample)?;
    let robots: Vec<String> = truth.robots().map(|r| truth.name(r).to_string()).collect();
    let model = Model::working(
        known_objects(truth),
        robots,
        database,
        &table,
        camera,
        config,
    )?;
    Ok((model, observation))
}

/// Simulates an observation of `truth` through `sensor` (noise drawn from `seed`), estimates
/// the scene with `config`, and scores the estimate.
pub fn trial(
    truth: &SceneGraph,
    database: &GeometryDb,
    camera: &Camera,
    sensor: &KinectNoise,
    config: &FilterConfig,
    seed: u64,
) -> Result<Trial, ModelError> {
    let (model, observation) = estimation_setup(truth, database, camera, sensor, config, seed)?;
    estimate_and_score(truth, database, model, observation, config, seed)
}

/// As [`trial`], but the table is not given: it is fitted to the observation ([`Table::fit`],
/// with `camera`'s pose), the camera's pose corrected to the fitted plane and the table top
/// the plane's inlier region, as `apf estimate --table auto --camera-pose` does.
pub fn trial_on_fitted_table(
    truth: &SceneGraph,
    database: &GeometryDb,
    camera: &Camera,
    sensor: &KinectNoise,
    config: &FilterConfig,
    seed: u64,
) -> Result<Trial, String> {
    let observation =
        simulated_observation(truth, database, camera, sensor, seed, config.downsample)
            .map_err(|e| e.to_string())?;
    let working = camera.downsampled(config.downsample);
    let fit = Table::fit(&observation, &working, true).map_err(|e| e.to_string())?;
    let mut fitted = database.clone();
    fitted.insert(fit.table.geometry(FITTED_TABLE));
    let robots: Vec<String> = truth.robots().map(|r| truth.name(r).to_string()).collect();
    let model = Model::working(
        known_objects(truth),
        robots,
        &fitted,
        FITTED_TABLE,
        &fit.table.camera(camera),
        config,
    )
    .map_err(|e| e.to_string())?;
    estimate_and_score(truth, database, model, observation, config, seed).map_err(|e| e.to_string())
}

/// Runs the filter of `model` on `observation` and scores its estimate against `truth`.
fn estimate_and_score(
    truth: &SceneGraph,
    database: &GeometryDb,
    model: Model,
    observation: DepthImage,
    config: &FilterConfig,
    seed: u64,
) -> Result<Trial, ModelError> {
    let (objects, robots) = (model.objects.clone(), model.robots.clone());
    let start = Instant::now();
    let cpu_start = process_cpu_time();
    let config = FilterConfig {
        seed,
        ..config.clone()
    };
    let mut belief =
        FactoredBelief::new(model, config, observation).map_err(|_| ModelError::NoObjects)?;
    let estimate = belief.run(|_| {});
    let seconds = start.elapsed().as_secs_f64();
    let cpu_seconds = process_cpu_time()
        .zip(cpu_start)
        .map_or(f64::NAN, |(end, begin)| (end - begin).as_secs_f64());
    let true_class = structure_of(truth, &objects, &robots).class_key(&objects);
    let correct = true_class == estimate.map_class();
    let matched = if correct {
        matched_errors(
            truth,
            database,
            &objects,
            &estimate,
            &belief.model().geometries,
        )
    } else {
        Matched::default()
    };
    Ok(Trial {
        objects: objects.len(),
        arrangements: Vec::new(),
        map_class: estimate.map_class().to_string(),
        true_class: true_class.to_string(),
        correct,
        map_probability: estimate.map_probability(),
        search_probability: estimate.map_probability() / (1.0 - estimate.unlisted).max(1e-12),
        verdict: estimate.verdict,
        errors: matched.errors,
        covered: matched.covered,
        yaw: matched.yaw,
        offsets: matched.offsets,
        iterations: belief.iterations(),
        converged: estimate.converged,
        explained: estimate.fit.explained,
        seconds,
        cpu_seconds,
    })
}

/// Per present object, as [`Trial`] reports them.
#[derive(Default)]
struct Matched {
    errors: Vec<f64>,
    covered: Vec<bool>,
    yaw: Vec<(f64, bool)>,
    offsets: Vec<[f64; 5]>,
}

/// Each present object's error and whether its 95% interval covers the truth, under the
/// matching of same-geometry objects (by permutation within each geometry) that minimizes the
/// total error.
fn matched_errors(
    truth: &SceneGraph,
    database: &GeometryDb,
    objects: &[KnownObject],
    estimate: &Estimate,
    geometries: &[crate::geometry::Geometry],
) -> Matched {
    let truth_world: Vec<Option<([f64; 3], f64)>> = objects
        .iter()
        .map(|o| {
            let id = truth.find(&o.name)?;
            if truth.is_held(id) {
                return None;
            }
            let t = truth.world_pose(id, database)?.translation.vector;
            Some(([t.x, t.y, t.z], truth.pose(id)?.yaw))
        })
        .collect();
    // The yaw error modulo the shape's symmetry, and whether the reported spread covers it.
    let yaw_error = |guess: &crate::filter::ObjectEstimate, truth_yaw: f64, i: usize| {
        let period = geometries[i].yaw_period()?;
        let spread = guess.yaw_spread?;
        let error = (guess.pose.yaw - truth_yaw + period / 2.0).rem_euclid(period) - period / 2.0;
        Some((error.abs(), error.abs() <= 1.96 * spread))
    };
    let present = |p: &Parent| matches!(p, Parent::Table | Parent::On(_) | Parent::In(_));
    let distance = |a: [f64; 3], b: [f64; 3]| {
        ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
    };
    let mut matched = Matched::default();
    let mut geometries: Vec<&str> = objects.iter().map(|o| o.geometry.as_str()).collect();
    geometries.sort();
    geometries.dedup();
    for geometry in geometries {
        let members: Vec<usize> = (0..objects.len())
            .filter(|i| objects[*i].geometry == geometry)
            .collect();
        let truths: Vec<([f64; 3], f64)> = members.iter().filter_map(|i| truth_world[*i]).collect();
        let guesses: Vec<usize> = members
            .iter()
            .copied()
            .filter(|i| present(&estimate.structure.parents[*i]))
            .collect();
        type Pair = (f64, bool, Option<(f64, bool)>, [f64; 5]);
        let mut best: Option<(f64, Vec<Pair>)> = None;
        permutations(guesses.len(), &mut |order| {
            let pairs: Vec<Pair> = truths
                .iter()
                .zip(order)
                .map(|((t, yaw), g)| {
                    let guess = &estimate.objects[guesses[*g]];
                    let [a, b, c] = guess.covariance;
                    (
                        distance(*t, guess.world),
                        guess.interval_covers(t[0], t[1]),
                        yaw_error(guess, *yaw, guesses[*g]),
                        [t[0] - guess.world[0], t[1] - guess.world[1], a, b, c],
                    )
                })
                .collect();
            let total: f64 = pairs.iter().map(|p| p.0).sum();
            if best.as_ref().is_none_or(|(b, _)| total < *b) {
                best = Some((total, pairs));
            }
        });
        for (error, inside, yaw, offset) in best.map(|(_, pairs)| pairs).unwrap_or_default() {
            matched.errors.push(error);
            matched.covered.push(inside);
            matched.yaw.extend(yaw);
            matched.offsets.push(offset);
        }
    }
    matched
}

fn permutations(n: usize, visit: &mut impl FnMut(&[usize])) {
    fn recurse(order: &mut Vec<usize>, used: &mut Vec<bool>, visit: &mut impl FnMut(&[usize])) {
        if order.len() == used.len() {
            visit(order);
            return;
        }
        for i in 0..used.len() {
            if !used[i] {
                used[i] = true;
                order.push(i);
                recurse(order, used, visit);
                order.pop();
                used[i] = false;
            }
        }
    }
    recurse(&mut Vec::new(), &mut vec![false; n], visit);
}

/// One row of an evaluation table: trials summed up, medians and tails.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Row {
    /// What the row is.
    pub name: String,
    /// Trials.
    pub trials: usize,
    /// Trials whose MAP graph is right.
    pub correct: usize,
    /// Position error over every object of the right graphs: median, 90th percentile, max (m).
    pub error: [f64; 3],
    /// The share of objects whose 95% interval covers the truth.
    pub coverage: f64,
    /// Yaw error over the objects whose yaw is estimated: median, 90th percentile, max (rad).
    pub yaw_error: [f64; 3],
    /// The share of those whose ±1.96 yaw spreads cover the truth.
    pub yaw_coverage: f64,
    /// Iterations: median, 90th percentile, max.
    pub iterations: [f64; 3],
    /// Seconds per estimate: median, 90th percentile, max.
    pub seconds: [f64; 3],
    /// CPU seconds per estimate: median, 90th percentile, max.
    pub cpu_seconds: [f64; 3],
    /// Trials that converged.
    pub converged: usize,
}

impl Row {
    /// The row of `trials`.
    pub fn new(name: &str, trials: &[&Trial]) -> Row {
        let errors: Vec<f64> = trials.iter().flat_map(|t| t.errors.clone()).collect();
        let covered: Vec<bool> = trials.iter().flat_map(|t| t.covered.clone()).collect();
        let yaws: Vec<(f64, bool)> = trials.iter().flat_map(|t| t.yaw.clone()).collect();
        Row {
            name: name.to_string(),
            trials: trials.len(),
            correct: trials.iter().filter(|t| t.correct).count(),
            error: tails(errors),
            coverage: covered.iter().filter(|c| **c).count() as f64 / covered.len().max(1) as f64,
            yaw_error: tails(yaws.iter().map(|y| y.0).collect()),
            yaw_coverage: yaws.iter().filter(|y| y.1).count() as f64 / yaws.len().max(1) as f64,
            iterations: tails(trials.iter().map(|t| t.iterations as f64).collect()),
            seconds: tails(trials.iter().map(|t| t.seconds).collect()),
            cpu_seconds: tails(trials.iter().map(|t| t.cpu_seconds).collect()),
            converged: trials.iter().filter(|t| t.converged).count(),
        }
    }

    /// The Markdown table header rows.
    pub fn header(title: &str) -> String {
        format!(
            "| {title} | MAP graph right | position error median / p90 / max | 95% interval covers | yaw error median / p90 / max | yaw interval covers | iterations median / p90 | converged | time median / p90 / max | CPU median / p90 / max |\n|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|"
        )
    }

    /// The row as Markdown.
    pub fn markdown(&self) -> String {
        let mm = |m: f64| m * 1000.0;
        format!(
            "| {} | {}/{} ({:.0}%) | {:.1} / {:.1} / {:.1} mm | {:.0}% | {:.1} / {:.1} / {:.1}° | {:.0}% | {:.0} / {:.0} | {}/{} | {:.2} / {:.2} / {:.2} s | {:.2} / {:.2} / {:.2} s |",
            self.name,
            self.correct,
            self.trials,
            100.0 * self.correct as f64 / self.trials.max(1) as f64,
            mm(self.error[0]),
            mm(self.error[1]),
            mm(self.error[2]),
            100.0 * self.coverage,
            self.yaw_error[0].to_degrees(),
            self.yaw_error[1].to_degrees(),
            self.yaw_error[2].to_degrees(),
            100.0 * self.yaw_coverage,
            self.iterations[0],
            self.iterations[1],
            self.converged,
            self.trials,
            self.seconds[0],
            self.seconds[1],
            self.seconds[2],
            self.cpu_seconds[0],
            self.cpu_seconds[1],
            self.cpu_seconds[2],
        )
    }
}

/// Median, 90th percentile and maximum (NaN for none).
pub fn tails(mut values: Vec<f64>) -> [f64; 3] {
    if values.is_empty() {
        return [f64::NAN; 3];
    }
    values.sort_by(f64::total_cmp);
    let at = |q: f64| values[((values.len() - 1) as f64 * q).round() as usize];
    [at(0.5), at(0.9), values[values.len() - 1]]
}

/// Calibration of the reported MAP probabilities: per bin of probability (10 bins), how many
/// estimates fell in it and how many of those were right.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Calibration {
    /// Per bin: estimates, right ones, mean reported probability.
    pub bins: Vec<(usize, usize, f64)>,
    /// Expected calibration error: Σ (n_b / n) · |accuracy_b − confidence_b|.
    pub expected_error: f64,
    /// Estimates reported with p ≥ 0.99, and how many of them were right.
    pub confident: (usize, usize),
}

impl Calibration {
    /// The calibration of `trials`.
    pub fn new(trials: &[&Trial]) -> Calibration {
        let mut bins = vec![(0usize, 0usize, 0.0f64); 10];
        for t in trials {
            let b = ((t.map_probability * 10.0) as usize).min(9);
            bins[b].0 += 1;
            bins[b].1 += usize::from(t.correct);
            bins[b].2 += t.map_probability;
        }
        for bin in &mut bins {
            bin.2 /= bin.0.max(1) as f64;
        }
        let n = trials.len().max(1) as f64;
        let expected_error = bins
            .iter()
            .filter(|b| b.0 > 0)
            .map(|(count, right, confidence)| {
                *count as f64 / n * (*right as f64 / *count as f64 - confidence).abs()
            })
            .sum();
        let sure: Vec<&&Trial> = trials
            .iter()
            .filter(|t| t.map_probability >= 0.99)
            .collect();
        Calibration {
            bins,
            expected_error,
            confident: (sure.len(), sure.iter().filter(|t| t.correct).count()),
        }
    }
}

/// The folds [`out_of_sample`] splits an evaluation into.
pub const FOLDS: usize = 10;

/// The trials as a reliability table fitted without them would report them: trial `k` falls
/// in fold `k % folds`, and each fold's trials get their search probability times the
/// reliability of their scene size and verdict refitted on the *other* folds
/// ([`crate::filter::calibration::fit_reliability`]) — the calibration out of sample. Trials
/// without a verdict (older logs) keep their probability. One fold is the table fitted on
/// every trial: in sample.
///
/// Folds, not one trial left out at a time: leaving out one trial ties its table to its own
/// outcome (leaving out a wrong trial raises its cell's reliability, a right one lowers it), and
/// where a cell's reliability lies near a bin's edge (0.899 for converged 7–10-object scenes)
/// that alone sorts the right trials below the edge and the wrong ones above it, an error
/// of calibration the table does not have. Within a fold every trial meets the same table.
pub fn out_of_sample(trials: &[&Trial], folds: usize) -> Vec<Trial> {
    use crate::filter::calibration::{fit_reliability, SceneSize};
    let folds = folds.max(1);
    let tables: Vec<[[f64; 4]; 2]> = (0..folds)
        .map(|fold| {
            fit_reliability(
                trials
                    .iter()
                    .enumerate()
                    .filter(|(j, _)| folds == 1 || j % folds != fold)
                    .filter_map(|(_, t)| t.calibration_case()),
            )
        })
        .collect();
    trials
        .iter()
        .enumerate()
        .map(|(k, trial)| {
            let mut trial = (*trial).clone();
            if let Some(verdict) = trial.verdict {
                let size = SceneSize::of(trial.objects).index();
                trial.map_probability =
                    trial.search_probability * tables[k % folds][size][verdict.index()];
            }
            trial
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::filter::Verdict;

    fn converged(objects: usize, correct: bool) -> Trial {
        Trial {
            objects,
            arrangements: Vec::new(),
            true_class: String::new(),
            map_class: String::new(),
            correct,
            map_probability: 1.0,
            search_probability: 1.0,
            verdict: Some(Verdict::Converged),
            errors: Vec::new(),
            covered: Vec::new(),
            offsets: Vec::new(),
            yaw: Vec::new(),
            iterations: 0,
            converged: true,
            explained: 1.0,
            seconds: 0.0,
            cpu_seconds: 0.0,
        }
    }

    #[test]
    fn out_of_sample_judges_each_fold_by_the_other_folds_of_its_own_size() {
        // Two folds, even and odd places: fold 0 holds 4, 8 (wrong), 10; fold 1 holds 5, 9, 7
        // (wrong).
        let trials = [
            converged(4, true),
            converged(5, true),
            converged(8, false),
            converged(9, true),
            converged(10, true),
            converged(7, false),
        ];
        let refs: Vec<&Trial> = trials.iter().collect();
        let judged = out_of_sample(&refs, 2);
        // A small trial of fold 0, by fold 1's one small scene, right: (1 + 1) / (1 + 2).
        assert_eq!(judged[0].map_probability, 2.0 / 3.0);
        // A large one of fold 0, by fold 1's two, one right: (1 + 1) / (2 + 2).
        assert_eq!(judged[2].map_probability, 0.5);
        // The right and the wrong of one fold meet the same table (one left out at a time,
        // the wrong 8 would get 3 / 5 and the right 10 get 2 / 5).
        assert_eq!(judged[4].map_probability, judged[2].map_probability);
        // One fold: each trial by the others, itself included.
        assert_eq!(out_of_sample(&refs, 1)[0].map_probability, 3.0 / 4.0);
    }
}
