//! The model: who stands (passenger, ankle, the human model and its controller), what
//! moves them (the floor's acceleration profile), when balance counts as lost
//! (criteria), and the scenario that holds them together, with the named presets.

pub(crate) mod ankle;
pub(crate) mod controller;
pub(crate) mod criteria;
pub(crate) mod human_model;
pub(crate) mod passenger;
pub(crate) mod presets;
pub(crate) mod profile;
pub(crate) mod report2021;
pub(crate) mod scenario;
pub(crate) mod units;

pub use ankle::{Ankle, REPORT_STIFFNESS_NM_PER_RAD};
pub use controller::{Activation, Controller, DelayedPd, ReportController};
pub use criteria::{Criteria, Criterion, Direction, ALL_CRITERIA};
pub use human_model::{HumanModel, CALIBRATED_FIT};
pub use passenger::{Facing, Passenger, PassengerPreset, PASSENGER_PRESETS};
pub use presets::{ScenarioPreset, SCENARIO_PRESETS};
pub use profile::{Profile, ProfilePreset, Samples, Side, Step, Trapezoid, PROFILE_PRESETS};
pub use report2021::TABLE_5_1;
pub use scenario::{default_time_step_s, InitialState, Scenario, TIME_STEP_DEFAULT_S};
pub use units::GRAVITY_MPS2;
