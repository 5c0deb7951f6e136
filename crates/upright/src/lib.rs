//! # upright
//!
//! Predicts when a standing bus or tram passenger loses balance.
//!
//! The passenger is a single inverted pendulum about the ankle (docs/model.md):
//!
//! ```text
//! I·θ̈ = M·g·L·sin θ − M·L·a_b·cos θ − τ_ankle,      a_b = f·a(t)
//! ```
//!
//! with a passive ankle spring-damper, a muscle [`Controller`], a strength limit, and
//! balance [`Criterion`]s. A [`Scenario`] holds all of it; [`simulate`] returns a
//! [`SimulationResult`] whose [`Outcome`] says whether, when and how balance was lost.
//!
//! ```
//! use upright::{simulate, RunOptions, Scenario};
//!
//! let scenario = Scenario::builtin_default();
//! let result = simulate(&scenario, &RunOptions::default()).unwrap();
//! println!("{:?}", result.outcome);
//! ```
#![warn(missing_docs)]

pub mod batch;
pub mod files;
pub mod model;
pub mod sim;

pub use batch::{Axis, CaseResult, Population, Sweep};
pub use model::{
    Activation, Ankle, Controller, Criteria, Criterion, DelayedPd, Direction, Facing, HumanModel,
    InitialState, Passenger, Profile, ReportController, Samples, Scenario, Side, Step, Trapezoid,
};
pub use sim::reference;
pub use sim::{
    simulate, simulate_in, CriterionResult, Crossing, EndReason, InvalidParameter, Outcome, Peaks,
    RunOptions, SimulationError, SimulationResult, StopRule, Trajectory, Workspace,
};
