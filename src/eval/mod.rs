//! Evaluation harnesses, above what they evaluate: a broad generator of cluttered scenes
//! ([`clutter`]), the filter's trials against the truth with their tables and calibration
//! ([`filter`]), and the agent's closed-loop trials in the simulated world ([`agent`]).
//! Nothing in the filter or the agent imports from here.

pub mod agent;
pub mod clutter;
pub mod filter;
