//! Helpers shared by the test modules.

use upright::{simulate, RunOptions, Scenario, SimulationResult, StopRule};

/// Runs with the trajectory recorded, until every criterion fired.
pub fn run(s: &Scenario) -> SimulationResult {
    simulate(
        s,
        &RunOptions {
            record_trajectory: true,
            stop: StopRule::AllCriteria,
        },
    )
    .expect("valid scenario")
}

/// Foot-off time of a scenario [s]; panics if balance was kept.
pub fn foot_off(s: &Scenario) -> f64 {
    simulate(
        s,
        &RunOptions {
            record_trajectory: false,
            stop: StopRule::FootOff,
        },
    )
    .expect("valid scenario")
    .outcome
    .foot_off_s()
    .expect("this case must lose balance")
}

/// The same scenario at another step.
pub fn with_step(s: &Scenario, dt: f64) -> Scenario {
    Scenario {
        time_step_s: dt,
        ..s.clone()
    }
}

/// The built-in default scenario with the `quiet-stance` human model: the model the
/// engine's numerical and behavioural tests were written against.
pub fn quiet_stance_default() -> Scenario {
    let mut s = Scenario::builtin_default();
    let quiet = upright::HumanModel::quiet_stance();
    s.ankle = upright::Ankle::of_model(&quiet, &s.passenger);
    s.controller =
        upright::Controller::DelayedPd(upright::DelayedPd::of_model(&quiet, &s.passenger));
    s
}
