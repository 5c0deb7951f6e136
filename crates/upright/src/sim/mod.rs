//! The simulation: the equations of motion, the RK4 step, the delay line, and the
//! loop that advances a scenario until a stopping rule ends it, recording the
//! outcome and, if asked, the trajectory. `reference` holds problems with exact
//! solutions that the engine is tested against.

pub(crate) mod breakpoints;
pub(crate) mod dynamics;
pub(crate) mod equations;
pub(crate) mod error;
pub(crate) mod events;
pub(crate) mod history;
pub(crate) mod integrator;
pub(crate) mod lanes;
pub(crate) mod outcome;
pub(crate) mod planar_equations;
pub(crate) mod planar_simulation;
pub(crate) mod real;
pub(crate) mod recorder;
pub mod reference;
pub(crate) mod simulation;
pub(crate) mod trajectory;

pub use dynamics::{
    angular_acceleration_radps2, energy_j, planar_accelerations_radps2, planar_energy_j, Body,
    PlanarBody, AXIAL_RADIUS_OF_GYRATION_M,
};
pub use equations::merge_tolerance_s;
pub use error::{InvalidParameter, SimulationError};
pub use events::CROSSING_TOLERANCE_S;
pub use history::FORGET_BATCH;
#[cfg(feature = "bench")]
#[doc(hidden)]
pub use lanes::kernel_steps;
pub use lanes::{simulate_many, LaneWorkspace, Lanes, ManyResult, LANES, LANES_ENV, LANE_WIDTHS};
pub use outcome::{
    CriterionResult, Crossing, EndReason, Extremum, Outcome, Peaks, Range, SimulationResult,
    END_REASONS,
};
pub use real::Real;
pub use simulation::{
    simulate, simulate_in, simulate_with, RunHooks, RunOptions, StopRule, Workspace,
    CANCEL_CHECK_STEPS,
};
pub use trajectory::{
    Row, Thinned, Trajectory, TrajectorySink, SAGITTAL_COLUMNS, STIFFNESS_MIN_THETA_RAD,
    TRAJECTORY_COLUMNS, TRAJECTORY_WIDTH,
};
