//! Plans in the IPC format: reading and writing.
//!
//! A plan file holds one `(action arg ...)` per line; `;` starts a comment (Fast Downward ends its
//! plans with `; cost = N (unit cost)`). Timestamps `0.000: (...)` and durations `[1.000]`, as VAL
//! accepts them from temporal planners, are read and kept, though sequential validation ignores
//! them.
//!
//! ```
//! use apf_pddl::plan::{parse_plan, write_plan, Cost};
//! let plan = parse_plan("(pick-up b)\n(stack b a)\n; cost = 2 (unit cost)\n").unwrap();
//! assert_eq!(plan.steps.len(), 2);
//! assert_eq!(plan.steps[1].to_string(), "(stack b a)");
//! assert_eq!(write_plan(&plan, Cost::Unit(2)), "(pick-up b)\n(stack b a)\n; cost = 2 (unit cost)\n");
//! ```

use crate::ast::{Name, Span};
use crate::diagnostic::Diagnostic;
use serde::{Deserialize, Serialize};
use std::fmt;

/// One step of a plan: an action and its arguments.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PlanStep {
    /// The action's name.
    pub action: Name,
    /// The objects it is applied to.
    pub args: Vec<Name>,
    /// The `N:` timestamp, if the plan has one.
    pub time: Option<f64>,
    /// The `[N]` duration, if the plan has one.
    pub duration: Option<f64>,
    /// Where the step was written.
    pub span: Span,
}

impl PlanStep {
    /// A hand-built step.
    pub fn new(action: Name, args: Vec<Name>) -> Self {
        PlanStep {
            action,
            args,
            time: None,
            duration: None,
            span: Span::default(),
        }
    }
}

impl fmt::Display for PlanStep {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "({}", self.action)?;
        for arg in &self.args {
            write!(f, " {arg}")?;
        }
        f.write_str(")")
    }
}

/// A sequential plan.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Plan {
    /// The steps, in order.
    pub steps: Vec<PlanStep>,
}

/// A plan's cost as the IPC cost line states it.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum Cost {
    /// A task without action costs: the cost is the number of steps.
    Unit(usize),
    /// A task with action costs: the sum of the costs.
    General(f64),
}

impl fmt::Display for Cost {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Cost::Unit(steps) => write!(f, "{steps} (unit cost)"),
            Cost::General(cost) => write!(f, "{cost} (general cost)"),
        }
    }
}

/// Reads a plan. A file with nothing but whitespace and comments is the empty plan, as IPC
/// and VAL read it (valid exactly when the goal holds in the initial state).
///
/// ```
/// assert!(apf_pddl::plan::parse_plan("").unwrap().steps.is_empty());
/// assert!(apf_pddl::plan::parse_plan("; cost = 0 (unit cost)\n").unwrap().steps.is_empty());
/// ```
pub fn parse_plan(text: &str) -> Result<Plan, Diagnostic> {
    if text.trim().is_empty() {
        return Ok(Plan::default());
    }
    crate::parse::plan(text)
}

/// The plan in IPC format, ending with the cost line.
pub fn write_plan(plan: &Plan, cost: Cost) -> String {
    let mut out = String::new();
    for step in &plan.steps {
        out.push_str(&step.to_string());
        out.push('\n');
    }
    out.push_str(&format!("; cost = {cost}\n"));
    out
}
