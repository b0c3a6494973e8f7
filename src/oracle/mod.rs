//! The oracle: the most legible reach that a planner can find, by maximizing Dragan's
//! legibility functional over a joint trajectory (see [`problem`] for the problem and
//! [`optimizer`] for the method: a covariant CHOMP-style ascent whose every step is a QP solved
//! by Clarabel, or OSQP, behind one interface in [`qp`]).
//!
//! Everything a planning researcher needs to trust it is in the [`outcome::PlanOutcome`]: the
//! status (an infeasible budget or an unreachable target is a status, not an error), the
//! constraint violations, and a record per iteration.

pub mod initial_guess;
pub mod optimizer;
pub mod outcome;
pub mod plan;
pub mod problem;
pub mod qp;
pub mod reference;

pub use crate::settings::OracleSettings;
pub use outcome::{PlanOutcome, PlanStatus};
pub use plan::{OracleError, Plan, plan_reach, pregrasp};
