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

pub mod ankle;
pub mod calibration;
pub mod calibration_file;
pub mod controller;
pub mod criteria;
pub mod dynamics;
pub mod envelope;
mod equations;
pub mod error;
mod events;
pub mod history;
pub mod human_model;
pub mod integrator;
pub mod outcome;
pub mod passenger;
pub mod population;
pub mod profile;
pub mod profile_csv;
mod recorder;
pub mod reference;
pub mod release;
pub mod report2021;
pub mod scenario;
pub mod scenario_dump;
pub mod scenario_file;
pub mod scenario_presets;
pub mod simulation;
pub mod sweep;
pub mod trajectory;
pub mod units;

pub use ankle::Ankle;
pub use controller::{Activation, Controller, DelayedPd, ReportController};
pub use criteria::{Criteria, Criterion, Direction};
pub use error::{InvalidParameter, SimulationError};
pub use human_model::HumanModel;
pub use outcome::{CriterionResult, Crossing, EndReason, Outcome, Peaks, SimulationResult};
pub use passenger::{Facing, Passenger};
pub use population::Population;
pub use profile::{Profile, Samples, Side, Step, Trapezoid};
pub use scenario::{InitialState, Scenario};
pub use simulation::{
    simulate, simulate_in, simulate_with, RunHooks, RunOptions, StopRule, Workspace,
};
pub use sweep::{Axis, CaseResult, Sweep};
pub use trajectory::{Thinned, Trajectory, TrajectorySink};
