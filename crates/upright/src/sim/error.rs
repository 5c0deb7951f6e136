//! Errors. An error is for bad input or a broken computation; losing balance is an
//! [`crate::Outcome`], not an error.

use crate::model::scenario::num;
use thiserror::Error;

/// A parameter that cannot be simulated: names the field, the value and the fix.
#[derive(Debug, Clone, PartialEq, Error)]
#[error("{field} = {value}: {problem}. Fix: {fix}")]
pub struct InvalidParameter {
    /// Dotted scenario key, e.g. `passenger.mass_kg`.
    pub field: String,
    /// The offending value as text.
    pub value: String,
    /// What is wrong with it.
    pub problem: String,
    /// What to do instead.
    pub fix: String,
}

impl InvalidParameter {
    /// Builds the error.
    pub fn new(field: &str, value: impl std::fmt::Display, problem: &str, fix: &str) -> Self {
        InvalidParameter {
            field: field.to_string(),
            value: value.to_string(),
            problem: problem.to_string(),
            fix: fix.to_string(),
        }
    }
}

/// Why a simulation could not produce a result.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum SimulationError {
    /// The scenario failed validation.
    #[error(transparent)]
    Invalid(#[from] InvalidParameter),
    /// The integration failed: the state or a torque became NaN or infinite, or θ
    /// jumped past 180° in one step (the step is too long for the stiffness: RK4 is
    /// unstable there).
    #[error(
        "the integration became unstable (a non-finite or runaway state) at t = {} s (θ = {} rad, ω = {} rad/s). \
         Fix: use a smaller time_step_s, or check for extreme gains, stiffness or inertia",
        num(*.time_s), num(*.theta_rad), num(*.omega_radps)
    )]
    NonFinite {
        /// Time \[s\] of the first non-finite state.
        time_s: f64,
        /// θ there.
        theta_rad: f64,
        /// ω there.
        omega_radps: f64,
    },
    /// The run was stopped from outside before it ended: its cancellation flag
    /// was raised ([`crate::sim::simulation::RunHooks::cancel`]), or its trajectory sink
    /// asked to stop. A stopped run has no outcome (a run cut short would read as
    /// balanced), so this is an error, not an [`crate::EndReason`].
    #[error("the run was stopped at t = {} s before it ended", num(*.time_s))]
    Cancelled {
        /// How far the run got \[s\].
        time_s: f64,
    },
}
