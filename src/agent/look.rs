//! Look before you leap: why the agent would look again before acting — the MAP improbable, its
//! fit to the image bad, or the runner-up graph, were it the truth, calling for another first
//! action — and how first actions compare (up to identical objects: picking one 6 cm block or
//! the other is the same decision).

use crate::filter::{estimate, Belief, Estimate, FilterConfig, KnownObject};
use std::collections::BTreeMap;
use std::fmt;

/// Why an estimate is not trusted enough to act on.
#[derive(Clone, Debug, PartialEq)]
pub enum Doubt {
    /// The MAP graph's probability is below the agent's threshold.
    Improbable(f64),
    /// The MAP estimate does not explain the image.
    BadFit,
    /// The runner-up graph is probable enough and would change the first action.
    RunnerUp {
        /// Its probability.
        probability: f64,
        /// The MAP's first action (`None`: stop, the goal holds).
        map: Option<String>,
        /// The runner-up's first action.
        runner_up: Option<String>,
    },
}

impl Doubt {
    /// Whether the runner-up triggered it.
    pub fn is_runner_up(&self) -> bool {
        matches!(self, Doubt::RunnerUp { .. })
    }
}

impl fmt::Display for Doubt {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let act = |a: &Option<String>| a.clone().unwrap_or_else(|| "stop at the goal".into());
        match self {
            Doubt::Improbable(p) => write!(f, "the MAP graph's probability is only {p:.2}"),
            Doubt::BadFit => write!(f, "the MAP estimate does not explain the image"),
            Doubt::RunnerUp {
                probability,
                map,
                runner_up,
            } => write!(
                f,
                "the runner-up graph (p {probability:.2}) would {} where the MAP would {}",
                act(runner_up),
                act(map)
            ),
        }
    }
}

/// When the runner-up graph is a contender: at least `above` probable, or — with `within` —
/// its own estimate explains the image (a good fit) and leaves at most `within` more of its
/// valid pixels unexplained than the MAP's does (the image barely tells them apart, however
/// peaked the posterior).
#[derive(Clone, Copy, Debug)]
pub struct Contender {
    /// The probability from which the runner-up counts.
    pub above: f64,
    /// The share of the image's pixels by which the runner-up's fit may trail the MAP's.
    pub within: Option<f64>,
}

/// The runner-up graph's own estimate (its mean poses, as if it were the MAP) and its
/// probability, when it is a contender.
pub fn runner_up(
    belief: &Belief,
    estimate: &Estimate,
    config: &FilterConfig,
    contender: Contender,
) -> Option<(Estimate, f64)> {
    let second = estimate.posterior.get(1)?;
    let graph = belief.graphs().iter().find(|g| g.class == second.class)?;
    let convergence = config.convergence;
    let own = || {
        estimate::estimate(
            std::slice::from_ref(graph),
            belief.model(),
            convergence.map_mass,
            convergence.pose_std,
            belief.temperature(),
            config.estimate_yaw,
        )
    };
    if second.probability >= contender.above {
        return Some((own(), second.probability));
    }
    let within = contender.within?;
    let own = own();
    let fit = belief.fit(&own);
    (fit.good && fit.explained >= estimate.fit.explained - within)
        .then_some((own, second.probability))
}

/// A plan step's text with every object of a class of identical objects named by its geometry,
/// so that steps differing only in which of the identical objects they name compare equal.
pub fn up_to_identical(step: &str, objects: &[KnownObject]) -> String {
    let mut count: BTreeMap<&str, usize> = BTreeMap::new();
    for object in objects {
        *count.entry(object.geometry.as_str()).or_default() += 1;
    }
    let class = |word: &str| {
        objects
            .iter()
            .find(|o| o.name == word && count[o.geometry.as_str()] > 1)
            .map(|o| format!("<{}>", o.geometry))
    };
    let inner = step.trim_start_matches('(').trim_end_matches(')');
    let words: Vec<String> = inner
        .split_whitespace()
        .map(|w| class(w).unwrap_or_else(|| w.to_string()))
        .collect();
    format!("({})", words.join(" "))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn object(name: &str, geometry: &str) -> KnownObject {
        KnownObject {
            name: name.into(),
            geometry: geometry.into(),
            optional: false,
            held_by: None,
        }
    }

    #[test]
    fn steps_naming_different_identical_blocks_compare_equal() {
        let objects = [
            object("b1", "block-6cm"),
            object("b2", "block-6cm"),
            object("can", "can-330ml"),
        ];
        let a = up_to_identical("(pick-from-table pr2 b1)", &objects);
        let b = up_to_identical("(pick-from-table pr2 b2)", &objects);
        assert_eq!(a, b);
        assert_eq!(a, "(pick-from-table pr2 <block-6cm>)");
        let c = up_to_identical("(pick-from-table pr2 can)", &objects);
        assert_ne!(a, c);
    }
}
