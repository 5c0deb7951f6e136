//! Human models: the physiology of a passenger as numbers that scale with the body.
//!
//! A [`HumanModel`] holds the ankle and controller parameters as multiples of the
//! passenger's M·g·L (gains), or as body-independent values (delay, activation,
//! lean filter, strength). [`crate::Ankle`] and [`crate::DelayedPd`] are built from
//! it for a given passenger. Two models are built in:
//!
//! - [`HumanModel::calibrated`] (`calibrated`, the default): fitted by
//!   `upright calibrate data/calibration/default.toml` to the lean-and-release
//!   experiment and the other cases of that dataset (docs/calibration.md);
//! - [`HumanModel::quiet_stance`] (`quiet-stance`): upright's model before
//!   calibration, the quiet-stance identifications with no activation dynamics and
//!   no lean, kept so that earlier results can be reproduced.

use crate::model::controller::Activation;
use serde::{Deserialize, Serialize};

/// The physiology of a passenger, scaled to the body where it should be.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct HumanModel {
    /// Name (`calibrated`, `quiet-stance`, or `custom` once a value is changed).
    pub name: String,
    /// Proportional gain K_a as a multiple of M·g·L \[-\].
    pub gain_per_mgl: f64,
    /// Derivative gain D_a as a multiple of M·g·L \[s\].
    pub damping_per_mgl_s: f64,
    /// Feedback delay d \[s\].
    pub delay_s: f64,
    /// Passive ankle stiffness K as a multiple of M·g·L \[-\].
    pub passive_stiffness_per_mgl: f64,
    /// Passive ankle damping B as a multiple of M·g·L \[s\].
    pub passive_damping_per_mgl_s: f64,
    /// Plantarflexion strength \[N·m\], both legs: the largest ankle torque that moves
    /// the centre of pressure towards the toe. `None`: unlimited.
    pub max_plantarflexion_nm: Option<f64>,
    /// Dorsiflexion strength \[N·m\], both legs: the largest torque towards the heel.
    pub max_dorsiflexion_nm: Option<f64>,
    /// Muscle activation dynamics; `None`: the torque follows the command at once.
    pub activation: Option<Activation>,
    /// Lean weight w ∈ \[0, 1\] towards the filtered gravito-inertial vertical.
    pub lean_weight: f64,
    /// Lean filter time constant τ_lean \[s\].
    pub lean_time_constant_s: f64,
    /// Stiffness growth with the error c \[1/rad\].
    pub gain_growth_per_rad: f64,
    /// Acceleration feedback gain K_acc as a multiple of M·g·L \[s²\].
    pub accel_gain_per_mgl_s2: f64,
    /// The flat foot limits the ankle torque (eq. M12).
    pub foot_limits_torque: bool,
}

/// Quiet-stance proportional gain as a multiple of M·g·L: 1.44, the mean of two
/// closed-loop identifications of standing balance (1.55 and 1.33 M·g·L;
/// PMC5664365 table T1; J NeuroEng Rehabil 2017, 10.1186/s12984-017-0299-x, table 3).
pub const QUIET_GAIN_PER_MGL: f64 = 1.44;
/// Quiet-stance derivative gain as a multiple of M·g·L: 0.69 s, the mean of the same
/// two identifications (0.51 and 0.87 s).
pub const QUIET_DAMPING_PER_MGL_S: f64 = 0.69;
/// Quiet-stance feedback delay: 0.10 s, the mean of the same two identifications
/// (0.097 and 0.104 s); automatic postural responses start ≈ 100 ms after a
/// platform perturbation (PMC4059204).
pub const QUIET_DELAY_S: f64 = 0.10;
/// Passive (intrinsic) ankle stiffness as a multiple of M·g·L: 0.10, the mean of the
/// same two identifications (0.066 and 0.139 M·g·L).
pub const PASSIVE_STIFFNESS_PER_MGL: f64 = 0.10;
/// Passive ankle damping as a multiple of M·g·L: 0.064 s, the mean of the same two
/// identifications (0.113 and 0.016 s).
pub const PASSIVE_DAMPING_PER_MGL_S: f64 = 0.064;
/// The quiet-stance model's symmetric strength limit: 200 N·m, the report's value
/// (its §2, after Anderson, Madigan & Nussbaum 2007).
pub const QUIET_MAX_TORQUE_NM: f64 = 200.0;
/// Plantarflexion strength of young men, both legs: 2 × 132 N·m (Simoneau et al.,
/// men aged 24; per leg in the source, both legs act in a two-footed stance).
pub const MALE_PLANTARFLEXION_NM: f64 = 264.0;
/// Dorsiflexion strength of young men, both legs: 2 × 45 N·m (Simoneau et al.).
pub const MALE_DORSIFLEXION_NM: f64 = 90.0;

/// The built-in model names.
pub const HUMAN_MODELS: [&str; 2] = ["calibrated", "quiet-stance"];

impl HumanModel {
    /// upright's model before calibration: quiet-stance gains and delay, the passive
    /// ankle, one symmetric 200 N·m limit, no activation dynamics, no lean.
    pub fn quiet_stance() -> HumanModel {
        HumanModel {
            name: "quiet-stance".into(),
            gain_per_mgl: QUIET_GAIN_PER_MGL,
            damping_per_mgl_s: QUIET_DAMPING_PER_MGL_S,
            delay_s: QUIET_DELAY_S,
            passive_stiffness_per_mgl: PASSIVE_STIFFNESS_PER_MGL,
            passive_damping_per_mgl_s: PASSIVE_DAMPING_PER_MGL_S,
            max_plantarflexion_nm: Some(QUIET_MAX_TORQUE_NM),
            max_dorsiflexion_nm: Some(QUIET_MAX_TORQUE_NM),
            activation: None,
            lean_weight: 0.0,
            lean_time_constant_s: 0.0,
            gain_growth_per_rad: 0.0,
            accel_gain_per_mgl_s2: 0.0,
            foot_limits_torque: false,
        }
    }

    /// The calibrated model: the fitted values of `data/calibration/default.toml`
    /// (`upright calibrate` reproduces them; a test checks it), on top of the
    /// sourced values it does not fit (passive ankle, strength, activation damping)
    /// and no lean reference, which the data do not identify.
    pub fn calibrated() -> HumanModel {
        let f = &CALIBRATED_FIT;
        HumanModel {
            name: "calibrated".into(),
            gain_per_mgl: f.gain_per_mgl,
            damping_per_mgl_s: f.damping_per_mgl_s,
            delay_s: f.delay_s,
            passive_stiffness_per_mgl: PASSIVE_STIFFNESS_PER_MGL,
            passive_damping_per_mgl_s: PASSIVE_DAMPING_PER_MGL_S,
            max_plantarflexion_nm: Some(MALE_PLANTARFLEXION_NM),
            max_dorsiflexion_nm: Some(MALE_DORSIFLEXION_NM),
            activation: Some(Activation {
                natural_frequency_radps: f.activation_radps,
                damping_ratio: crate::model::controller::ACTIVATION_DAMPING_RATIO,
            }),
            // Not identified by the dataset: no lean, no gain growth, no acceleration
            // feedback (docs/calibration.md says why).
            lean_weight: 0.0,
            lean_time_constant_s: 0.0,
            gain_growth_per_rad: 0.0,
            accel_gain_per_mgl_s2: 0.0,
            foot_limits_torque: false,
        }
    }

    /// A built-in model by name.
    pub fn find(name: &str) -> Option<HumanModel> {
        match name {
            "calibrated" => Some(HumanModel::calibrated()),
            "quiet-stance" => Some(HumanModel::quiet_stance()),
            _ => None,
        }
    }
}

impl Default for HumanModel {
    /// The calibrated model.
    fn default() -> Self {
        HumanModel::calibrated()
    }
}

/// The values `upright calibrate data/calibration/default.toml` fits.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CalibratedFit {
    /// `model.gain_per_mgl`.
    pub gain_per_mgl: f64,
    /// `model.damping_per_mgl_s`.
    pub damping_per_mgl_s: f64,
    /// `model.delay_s`.
    pub delay_s: f64,
    /// `model.activation_radps`.
    pub activation_radps: f64,
}

/// The shipped fit (regenerate with `upright calibrate data/calibration/default.toml`).
pub const CALIBRATED_FIT: CalibratedFit = CalibratedFit {
    gain_per_mgl: 1.521526326752233,
    damping_per_mgl_s: 0.5603032904613765,
    delay_s: 0.08213063255960892,
    activation_radps: 15.72038220021376,
};
