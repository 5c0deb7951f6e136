//! The simulation: the equations of motion, the RK4 step, the delay line, and the
//! loop that advances a scenario until a stopping rule ends it, recording the
//! outcome and, if asked, the trajectory. `reference` holds problems with exact
//! solutions that the engine is tested against.

pub(crate) mod dynamics;
pub(crate) mod error;
pub(crate) mod history;
pub(crate) mod integrator;
pub(crate) mod outcome;
pub mod reference;
pub(crate) mod simulation;
pub(crate) mod trajectory;

pub use dynamics::{energy_j, Body};
pub use error::{InvalidParameter, SimulationError};
pub use outcome::{
    CriterionResult, Crossing, EndReason, Outcome, Peaks, SimulationResult, END_REASONS,
};
pub use simulation::{
    simulate, simulate_in, RunOptions, StopRule, Workspace, CROSSING_TOLERANCE_S,
};
pub use trajectory::{Trajectory, STIFFNESS_MIN_THETA_RAD, TRAJECTORY_COLUMNS};
