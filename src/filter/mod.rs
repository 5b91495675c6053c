//! The axiomatic particle filter: a belief over scene graphs from depth images.
//!
//! The belief factors as the design says: discrete graph hypotheses ([`hypotheses`]: every
//! plausible scene graph of the known objects, or MCMC samples past a budget), and per graph a
//! cloud of particles holding each object's 2D pose in its parent's frame. One module per step
//! of the loop: [`initialize`] (uniform or data-driven), [`predict`] (a robot action),
//! [`diffuse`] (annealed Gaussian, invalid moves refused), [`likelihood`] (render and score,
//! tempered by effective independent pixels), [`resample`] (systematic within a graph,
//! particles shared across graphs by posterior with a floor), [`estimate`] (posterior over graph
//! classes, MAP graph and poses, convergence), [`spread`] (what the image pins down of each
//! object: the likelihood's curvature), [`calibration`] (how far to trust the posterior),
//! [`fit`] (how much of the image the MAP explains,
//! and where it does not), [`plausible`] (the graphs the observed heights allow), [`polish`] (coordinate ascent on
//! one particle), [`refine`] (graph moves from the MAP once settled, at every scene
//! size). [`Belief`] runs the loop over all objects; [`FactoredBelief`] splits
//! the image into [`groups`] of objects that can interact ([`heights`] finds the low ones, a
//! tray's floor; [`rim`] where a container's walls stand), runs a `Belief` per group and
//! combines them as a product (`docs/filter.md` says when that is exact).

mod belief;
pub mod calibration;
mod deadline;
pub mod diffuse;
pub mod estimate;
pub mod factored;
pub mod fit;
pub mod groups;
pub mod heights;
pub mod hypotheses;
pub mod initialize;
pub mod likelihood;
mod local;
mod model;
pub mod plausible;
pub mod polish;
pub mod predict;
pub mod refine;
pub mod resample;
pub mod rim;
pub mod spread;
mod term_table;

pub use belief::{Belief, IterationStats};
pub use calibration::Verdict;
pub use estimate::{Estimate, GraphPosterior, ObjectEstimate};
pub use factored::{FactoredBelief, Slot};
pub use fit::{Fit, Residual};
pub use hypotheses::{known_objects, structure_of, ClassKey, KnownObject, Parent, Structure};
pub use likelihood::{Likelihood, LikelihoodError, LikelihoodKind, LikelihoodModel};
pub use model::{Convergence, FilterConfig, Initialization, Model, ModelError};
pub use predict::{Action, Destination};

use crate::scene::Pose2;

/// One sample of the continuous state within a graph: each object's pose in its parent's
/// support frame (unused for absent and held objects), and its last measured log-likelihood.
#[derive(Clone, Debug, PartialEq)]
pub struct Particle {
    /// Poses by object index.
    pub poses: Vec<Pose2>,
    /// log p(z | x) at the last measurement.
    pub log_likelihood: f64,
}

/// One graph hypothesis with its particles.
#[derive(Clone, Debug)]
pub struct GraphBelief {
    /// The discrete structure.
    pub structure: Structure,
    /// Its class key.
    pub class: ClassKey,
    /// Its particles.
    pub particles: Vec<Particle>,
    /// log of its particles' mean likelihood: the graph's evidence.
    pub log_evidence: f64,
}
