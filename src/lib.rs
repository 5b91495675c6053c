//! # apf: the Axiomatic Particle Filter
//!
//! A toolkit for goal-directed robot manipulation in clutter. The robot sees a table only as a
//! depth image; apf keeps a belief over scene graphs (sets of PDDL axioms: which object is `on` or
//! `in` which, which the robot `has`, and 2D poses), scores each hypothesis by rendering it against
//! the observation, and hands the most likely state, as PDDL, to a classical planner.
//!
//! The PDDL toolkit at the hub is the [`pddl`] crate (`apf-pddl`), re-exported here.

pub use apf_pddl as pddl;

pub mod agent;
pub mod atomic_write;
pub mod eval;
pub mod filter;
pub mod geometry;
pub mod render;
pub mod report;
pub mod scene;
pub mod sensor;
pub mod sim;
