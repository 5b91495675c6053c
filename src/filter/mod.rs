//! The axiomatic particle filter. So far its measurement model: [`likelihood`], log p(z | x) of
//! a rendered hypothesis given the observed depth image.

pub mod likelihood;

pub use likelihood::{Likelihood, LikelihoodError, LikelihoodModel};
