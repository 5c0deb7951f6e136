//! Muscle (active) controllers: a closed set, so an enum.
//!
//! Each controller returns the *active* ankle torque \[N·m\] that the muscles demand;
//! the passive spring-damper of [`crate::ankle::Ankle`] acts in every case, and the
//! sum is clamped by the ankle's strength limit (docs/model.md, eq. M4).

use crate::passenger::Passenger;
use serde::{Deserialize, Serialize};

/// Default delayed-PD proportional gain as a multiple of M·g·L: 1.44, the mean of
/// two closed-loop identifications of standing balance (1.55 and 1.33 M·g·L;
/// PMC5664365 table T1; J NeuroEng Rehabil 2017, 10.1186/s12984-017-0299-x, table 3).
pub const PD_GAIN_PER_MGL: f64 = 1.44;
/// Default delayed-PD derivative gain as a multiple of M·g·L, in seconds: 0.69 s,
/// the mean of the same two identifications (0.51 and 0.87 s).
pub const PD_DAMPING_PER_MGL_S: f64 = 0.69;
/// Default feedback delay \[s\]: 0.10 s, the mean of the same two identifications
/// (0.097 and 0.104 s); automatic postural responses start ≈ 100 ms after a
/// platform perturbation (PMC4059204).
pub const PD_DELAY_DEFAULT_S: f64 = 0.10;

/// The muscle controller.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Controller {
    /// No muscle torque: the passive ankle alone.
    None,
    /// Delayed proportional-derivative feedback on the body tilt.
    DelayedPd(DelayedPd),
    /// The report's muscle controller, made precise (see [`ReportController`]).
    Report(ReportController),
}

/// Delayed PD feedback: `τ_a(t) = K_a·(θ(t−d) − w·θ_gi(t−d)) + D_a·ω(t−d)` for
/// `t ≥ onset`, 0 before (docs/model.md, eq. M8).
///
/// `θ_gi = atan(a_b/g)` is the tilt of the gravito-inertial vertical: the lean at which
/// gravity balances the floor's inertial load. With the lean weight `w = 0` (the
/// default) the body is regulated to the vehicle's vertical, as in the identified
/// models; `w = 1` regulates it to the gravito-inertial vertical, as the vestibular
/// sense alone would (Peterka 2002 finds the senses' weights shift with conditions).
/// Before `t = 0` the delayed signals hold the initial state (at rest by default).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DelayedPd {
    /// Proportional gain K_a \[N·m/rad\].
    pub gain_nm_per_rad: f64,
    /// Derivative gain D_a \[N·m·s/rad\].
    pub damping_nms_per_rad: f64,
    /// Feedback delay d \[s\]; 0 means no delay. The time step must not exceed it.
    pub delay_s: f64,
    /// Time \[s\] from which the controller acts (0 before).
    pub onset_s: f64,
    /// Lean weight w ∈ \[0, 1\]: how far the reference posture leans towards the
    /// gravito-inertial vertical. Default 0.
    pub lean_weight: f64,
}

impl DelayedPd {
    /// Gains and delay identified for healthy adults, scaled to the passenger's
    /// M·g·L; acting from t = 0 (the delay alone sets when it first responds).
    pub fn default_for(passenger: &Passenger) -> DelayedPd {
        let mgl = passenger.gravity_stiffness_nm_per_rad();
        DelayedPd {
            gain_nm_per_rad: PD_GAIN_PER_MGL * mgl,
            damping_nms_per_rad: PD_DAMPING_PER_MGL_S * mgl,
            delay_s: PD_DELAY_DEFAULT_S,
            onset_s: 0.0,
            lean_weight: 0.0,
        }
    }
}

/// The report's muscle controller (its §3.2.1, §4.3.2 and §4.3.5), made precise.
///
/// The report describes, without formulas, a muscle torque that starts after a
/// reaction time and whose gain has a *proportional* part that grows with the error
/// and a *predictive* part that extrapolates θ ahead and raises the gain when θ is
/// heading away from upright. upright's version (docs/model.md, eq. M5):
///
/// ```text
/// t_on  = t_perturbation + reaction_time_s
/// ĥ     = max(0, |θ + T_h·ω| − |θ|)           (predicted growth of the error)
/// G     = k_p·|θ| + k_h·ĥ                      [N·m/rad]
/// τ_a   = G·θ   for t ≥ t_on, 0 before
/// ```
///
/// `t_perturbation` is the first instant the vehicle acceleration is non-zero. The
/// gain acts on the current state: the report models no feedback delay, only the
/// reaction time. The effective stiffness K_eff = (τ − B·ω)/θ (the report's eq. 4.15)
/// is then K + G.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ReportController {
    /// Reaction time \[s\] after the perturbation starts before the muscles act.
    pub reaction_time_s: f64,
    /// k_p \[N·m/rad²\]: gain added per radian of tilt (the proportional part).
    pub proportional_gain_nm_per_rad2: f64,
    /// k_h \[N·m/rad²\]: gain added per radian of predicted growth of the tilt.
    pub predictive_gain_nm_per_rad2: f64,
    /// T_h \[s\]: how far ahead the predictive part extrapolates θ.
    pub horizon_s: f64,
}

/// Default reaction time of the report controller \[s\]: 0.2 s. The report gives no
/// value; our choice, after Hof et al. 2010 (the ankle strategy acts with ≈ 200 ms
/// mechanical delay).
pub const REPORT_REACTION_TIME_S: f64 = 0.2;

impl Default for ReportController {
    /// Gains that double the report's 50 N·m/deg spring at 5° of tilt (k_p) or at a
    /// predicted growth of 5° (k_h), 0.1 s horizon: our choice, since the report
    /// publishes no gains.
    fn default() -> Self {
        ReportController {
            reaction_time_s: REPORT_REACTION_TIME_S,
            proportional_gain_nm_per_rad2: 32_800.0,
            predictive_gain_nm_per_rad2: 32_800.0,
            horizon_s: 0.1,
        }
    }
}

impl ReportController {
    /// The controller gain G(θ, ω) \[N·m/rad\] (eq. M5), once it acts.
    pub fn gain_nm_per_rad(&self, theta_rad: f64, omega_radps: f64) -> f64 {
        let heading_away =
            ((theta_rad + self.horizon_s * omega_radps).abs() - theta_rad.abs()).max(0.0);
        self.proportional_gain_nm_per_rad2 * theta_rad.abs()
            + self.predictive_gain_nm_per_rad2 * heading_away
    }
}

impl Controller {
    /// The default controller for a passenger: delayed PD with identified gains.
    pub fn default_for(passenger: &Passenger) -> Controller {
        Controller::DelayedPd(DelayedPd::default_for(passenger))
    }

    /// Name used in scenario files (`controller.kind`).
    pub fn kind(&self) -> &'static str {
        match self {
            Controller::None => "none",
            Controller::DelayedPd(_) => "delayed-pd",
            Controller::Report(_) => "report",
        }
    }

    /// Feedback delay \[s\] (0 for controllers without one).
    pub fn delay_s(&self) -> f64 {
        match self {
            Controller::DelayedPd(pd) => pd.delay_s,
            _ => 0.0,
        }
    }
}
