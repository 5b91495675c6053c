//! Calibration: how far to trust the posterior, by what the estimate shows of itself.
//!
//! The posterior over graphs is exact only *given that the search visited the true graph*
//! and found its poses: on clutter it sometimes does not, and then the best graph it did visit
//! takes all the mass (p = 1.000 for a wrong answer). Whether the search found the truth is not
//! a quantity the likelihood knows, but what the estimate shows of itself predicts it: an
//! estimate that settled and explains the image is almost always right; one that explains the
//! image but never settled less often; one that leaves part of the image unexplained much
//! less. [`Verdict`] is that evidence, with the scene's size ([`SceneSize`]: the search finds
//! the truth less often among more objects); [`RELIABILITY`] the share of right estimates per
//! size and verdict measured on the evaluation (`cargo run --release --example evaluate_filter`, which also
//! reports the calibration out of sample: ten folds, each judged by a table fitted on the others).
//!
//! A reported probability is then P(graph) = P(search found the truth | verdict) ×
//! P(graph | the truth is among the graphs visited); the rest, [`super::Estimate::unlisted`],
//! is the probability that the scene is none of the graphs listed.

use super::estimate::Estimate;
use super::fit::Fit;
use serde::{Deserialize, Serialize};

/// What an estimate shows of itself: whether it settled (MAP probable, spreads small) and
/// whether its fit to the image is good ([`super::fit`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Verdict {
    /// Settled, and the image explained.
    Converged,
    /// The image explained, the belief not settled.
    Unsettled,
    /// Settled, but part of the image unexplained.
    PoorFit,
    /// Neither settled nor explaining the image.
    Lost,
}

impl Verdict {
    /// Every verdict, in the order of [`RELIABILITY`].
    pub const ALL: [Verdict; 4] = [
        Verdict::Converged,
        Verdict::Unsettled,
        Verdict::PoorFit,
        Verdict::Lost,
    ];

    /// The verdict of an estimate that settled or not, with its fit.
    pub fn of(settled: bool, fit: &Fit) -> Verdict {
        match (settled, fit.good) {
            (true, true) => Verdict::Converged,
            (false, true) => Verdict::Unsettled,
            (true, false) => Verdict::PoorFit,
            (false, false) => Verdict::Lost,
        }
    }

    /// P(the search found the true graph | this verdict, a scene of this size), from
    /// [`RELIABILITY`].
    ///
    /// ```
    /// use apf::filter::calibration::{SceneSize, Verdict};
    /// let size = SceneSize::of(4);
    /// assert!(Verdict::Converged.reliability(size) > Verdict::Lost.reliability(size));
    /// ```
    pub fn reliability(self, size: SceneSize) -> f64 {
        RELIABILITY[size.index()][self.index()]
    }

    /// The verdict's place in [`Verdict::ALL`].
    pub fn index(self) -> usize {
        match self {
            Verdict::Converged => 0,
            Verdict::Unsettled => 1,
            Verdict::PoorFit => 2,
            Verdict::Lost => 3,
        }
    }
}

/// How many objects the search faced, in the two classes the reliability table is fitted by.
///
/// A verdict means less among more objects: the search faces far more graphs (past the
/// enumeration budget they are sampled, not enumerated), and a converged estimate at 7–10
/// objects was right 89% of the time against 95% at 3–6 (the tuned seeds, 50 scenes a count).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum SceneSize {
    /// Up to [`SceneSize::LARGE_FROM`] − 1 known objects.
    Small,
    /// [`SceneSize::LARGE_FROM`] known objects or more.
    Large,
}

impl SceneSize {
    /// Every size, in the order of [`RELIABILITY`].
    pub const ALL: [SceneSize; 2] = [SceneSize::Small, SceneSize::Large];

    /// The fewest known objects of a large scene.
    pub const LARGE_FROM: usize = 7;

    /// The size class of a scene of `objects` known objects.
    ///
    /// ```
    /// use apf::filter::calibration::SceneSize;
    /// assert_eq!(SceneSize::of(6), SceneSize::Small);
    /// assert_eq!(SceneSize::of(7), SceneSize::Large);
    /// ```
    pub fn of(objects: usize) -> SceneSize {
        if objects >= Self::LARGE_FROM {
            SceneSize::Large
        } else {
            SceneSize::Small
        }
    }

    /// The size's place in [`SceneSize::ALL`].
    pub fn index(self) -> usize {
        match self {
            SceneSize::Small => 0,
            SceneSize::Large => 1,
        }
    }
}

impl std::fmt::Display for SceneSize {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            SceneSize::Small => write!(f, "up to {} objects", Self::LARGE_FROM - 1),
            SceneSize::Large => write!(f, "{} objects or more", Self::LARGE_FROM),
        }
    }
}

/// Per scene size and verdict (in [`SceneSize::ALL`] and [`Verdict::ALL`]'s order): right
/// estimates over the sum of the posterior's MAP probabilities, Laplace-smoothed — (right + 1) /
/// (Σ p + 2), capped at 1 — on 100 cluttered scenes a count at 3–10 objects that no change to
/// this build's search was tuned on, run with this build's search: the fourth and fifth sets of
/// seeds (n·1000 + 150…249, `benches/results/filter-seeds-150-199/`, `filter-seeds-200-249/`).
/// Fitted on the tuned seeds, whose scenes the search does best on, a table is overconfident on
/// the rest; fitted on an earlier build's runs, it was underconfident where this build's search
/// finds more; the paper's scenes, all right, are left out.
/// - 3–6 objects: 315 converged (309 right), 81 unsettled (75), 2 poor fits (1), 2 lost (2);
/// - 7–10 objects: 319 converged (287 right), 68 unsettled (46), 10 poor fits (4), 3 lost (0).
///
/// The small cells are noisy (poor fit and lost rest on 2 to 10 estimates); the sets agree where
/// the estimates are: fitted on the fourth set alone, the converged entries are 0.971 / 0.896,
/// on the fifth alone 0.980 / 0.896. Out of sample (ten folds, each judged by a table fitted on
/// the other nine, as `evaluate_filter` reports it), the expected calibration error is
/// 0.022 at 3–6 objects and 0.044 at 7–10. No estimate is reported at p ≥ 0.99: of the
/// converged 3–6-object estimates, 6 in 315 were wrong (four with a wholly hidden object the
/// image cannot place), and the table says so (`docs/filter.md`).
pub const RELIABILITY: [[f64; 4]; 2] = [[0.978, 0.952, 0.500, 0.834], [0.899, 0.849, 0.417, 0.239]];

/// The smoothed reliability of trials `(size, verdict, MAP probability, right)` per size and
/// verdict: what [`RELIABILITY`] holds, refitted from an evaluation.
///
/// ```
/// use apf::filter::calibration::{fit_reliability, SceneSize, Verdict};
/// let small = SceneSize::Small;
/// let trials = [(small, Verdict::Converged, 1.0, true), (small, Verdict::Converged, 1.0, false)];
/// assert_eq!(fit_reliability(trials.iter().copied())[0][0], 0.5);
/// // No trials: the smoothed share is one half.
/// assert_eq!(fit_reliability(trials.iter().copied())[1][0], 0.5);
/// ```
pub fn fit_reliability(
    trials: impl Iterator<Item = (SceneSize, Verdict, f64, bool)>,
) -> [[f64; 4]; 2] {
    let mut sums = [[(0.0f64, 0.0f64); 4]; 2];
    for (size, verdict, probability, right) in trials {
        let sum = &mut sums[size.index()][verdict.index()];
        sum.0 += f64::from(u8::from(right));
        sum.1 += probability;
    }
    sums.map(|row| row.map(|(right, mass)| ((right + 1.0) / (mass + 2.0)).min(1.0)))
}

/// Scales a final estimate's posterior by its verdict's reliability at its scene's size
/// (`objects`, the known objects the search placed): the listed graphs keep their proportions,
/// and the rest goes to [`Estimate::unlisted`]. Call once, after the convergence test (which
/// judges the posterior the search found).
pub fn calibrate(estimate: &mut Estimate, objects: usize) {
    let verdict = Verdict::of(estimate.settled, &estimate.fit);
    let reliability = verdict.reliability(SceneSize::of(objects));
    for graph in &mut estimate.posterior {
        graph.probability *= reliability;
    }
    estimate.verdict = Some(verdict);
    estimate.unlisted = 1.0 - reliability;
}
