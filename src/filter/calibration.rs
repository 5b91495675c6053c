//! Calibration: how far to trust the posterior, by what the estimate shows of itself.
//!
//! The posterior over graphs is exact only *given that the search visited the true graph*
//! and found its poses: on clutter it sometimes does not, and then the best graph it did visit
//! takes all the mass (p = 1.000 for a wrong answer). Whether the search found the truth is not
//! a quantity the likelihood knows, but what the estimate shows of itself predicts it: an
//! estimate that settled and explains the image is almost always right; one that explains the
//! image but never settled less often; one that leaves part of the image unexplained much
//! less. [`Verdict`] is that evidence, [`RELIABILITY`] the share of right estimates per verdict
//! measured on the evaluation (`cargo run --release --example evaluate_filter`, which also
//! reports the calibration out of sample, each trial judged by a table fitted without it).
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

    /// P(the search found the true graph | this verdict), from [`RELIABILITY`].
    ///
    /// ```
    /// use apf::filter::Verdict;
    /// assert!(Verdict::Converged.reliability() > Verdict::Lost.reliability());
    /// ```
    pub fn reliability(self) -> f64 {
        RELIABILITY[self.index()]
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

/// Per verdict (in [`Verdict::ALL`]'s order): right estimates over the sum of the posterior's
/// MAP probabilities, Laplace-smoothed — (right + 1) / (Σ p + 2), capped at 1 — on the 260
/// cluttered scenes of `benches/results/filter-evaluation.md` (3–6 objects × 50, 7–10 × 10; the
/// paper's scenes, all right, left out so as not to flatter the table): 206 converged (195
/// right), 46 unsettled (40), 7 poor fits (4), 1 lost (1). That run reported with the table
/// fitted on the run before; its out-of-sample calibration is in the file.
pub const RELIABILITY: [f64; 4] = [0.943, 0.942, 0.556, 0.667];

/// The smoothed reliability of trials `(verdict, MAP probability, right)` per verdict:
/// what [`RELIABILITY`] holds, refitted from an evaluation.
///
/// ```
/// use apf::filter::calibration::{fit_reliability, Verdict};
/// let trials = [(Verdict::Converged, 1.0, true), (Verdict::Converged, 1.0, false)];
/// assert_eq!(fit_reliability(trials.iter().copied())[0], 0.5);
/// ```
pub fn fit_reliability(trials: impl Iterator<Item = (Verdict, f64, bool)>) -> [f64; 4] {
    let mut sums = [(0.0f64, 0.0f64); 4];
    for (verdict, probability, right) in trials {
        let sum = &mut sums[verdict.index()];
        sum.0 += f64::from(u8::from(right));
        sum.1 += probability;
    }
    sums.map(|(right, mass)| ((right + 1.0) / (mass + 2.0)).min(1.0))
}

/// Scales a final estimate's posterior by its verdict's reliability: the listed graphs keep
/// their proportions, and the rest goes to [`Estimate::unlisted`]. Call once, after the
/// convergence test (which judges the posterior the search found).
pub fn calibrate(estimate: &mut Estimate) {
    let verdict = Verdict::of(estimate.settled, &estimate.fit);
    let reliability = verdict.reliability();
    for graph in &mut estimate.posterior {
        graph.probability *= reliability;
    }
    estimate.verdict = Some(verdict);
    estimate.unlisted = 1.0 - reliability;
}
