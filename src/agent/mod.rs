//! The agent: goal-directed manipulation in a closed loop.
//!
//! It sees the world only through the [`World`] trait (`observe`, `execute`), so the simulator,
//! a real robot driver or a recorded log can stand in. Each turn it updates the axiomatic
//! particle filter with the last action and the new depth image until the estimate converges,
//! checks the user's goal in the MAP state, plans from the MAP axioms with the PDDL planner
//! (again only when the estimate departs from what the plan expected), and executes the plan's
//! first action ([`act`] turns it into a grasp or a placement at estimated positions).

pub mod act;
pub mod goal;
mod replay;
mod run;
mod world;

pub use replay::ReplayWorld;
pub use run::{run, AgentConfig, AgentError, Observer, RunOutcome, StepRecord, Task};
pub use world::{PlaceTarget, Proprioception, RobotAction, World};
