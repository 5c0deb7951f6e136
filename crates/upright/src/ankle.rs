//! The ankle and the foot: passive stiffness and damping, the strength limit that
//! clamps the total ankle torque, and the foot's lever arms to toe and heel.

use crate::passenger::Passenger;
use serde::{Deserialize, Serialize};

/// Foot length per stature, 0.152 (Winter, *Biomechanics and Motor Control of
/// Human Movement*, anthropometric segment ratios).
pub const FOOT_LENGTH_PER_STATURE: f64 = 0.152;
/// Share of the foot length ahead of the ankle, 0.8: Afschrift's public
/// standing-balance example puts the toe 0.20 m ahead and the heel 0.05 m behind
/// the ankle of a 1.70 m person.
pub const TOE_SHARE_OF_FOOT: f64 = 0.8;
/// Default passive (intrinsic) ankle stiffness as a multiple of M·g·L: 0.10, the
/// mean of two closed-loop identifications (0.066 and 0.139 M·g·L; PMC5664365
/// table T1, and J NeuroEng Rehabil 2017 10.1186/s12984-017-0299-x table 3),
/// identified together with the default controller's gains.
pub const PASSIVE_STIFFNESS_PER_MGL: f64 = 0.10;
/// Default passive ankle damping as a multiple of M·g·L, in seconds: 0.064 s, the
/// mean of the same two identifications (0.113 and 0.016 s).
pub const PASSIVE_DAMPING_PER_MGL_S: f64 = 0.064;
/// Default strength limit \[N·m\] on the total ankle torque: 200 N·m, the report's
/// value (§2, after Anderson, Madigan & Nussbaum 2007).
pub const MAX_TORQUE_DEFAULT_NM: f64 = 200.0;
/// The report's ankle spring, 50 N·m/deg (its §3.1.3), in N·m/rad.
pub const REPORT_STIFFNESS_NM_PER_RAD: f64 = 50.0 * 180.0 / std::f64::consts::PI;

/// Ankle joint and foot.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Ankle {
    /// Passive stiffness K \[N·m/rad\]: torque K·θ resisting the tilt.
    pub passive_stiffness_nm_per_rad: f64,
    /// Passive damping B \[N·m·s/rad\]: torque B·ω resisting the tilt rate.
    pub passive_damping_nms_per_rad: f64,
    /// Strength limit \[N·m\]: the TOTAL ankle torque (passive + active) is clamped
    /// to ±this value. `None`: unlimited.
    pub max_torque_nm: Option<f64>,
    /// Horizontal distance from the ankle forward to the toe \[m\].
    pub toe_m: f64,
    /// Horizontal distance from the ankle back to the heel \[m\].
    pub heel_m: f64,
}

impl Ankle {
    /// The default ankle for a passenger: passive stiffness and damping scaled to
    /// M·g·L, the 200 N·m strength limit, and a foot 0.152·stature long split 0.8 / 0.2
    /// ahead of / behind the ankle.
    pub fn default_for(passenger: &Passenger) -> Ankle {
        let mgl = passenger.gravity_stiffness_nm_per_rad();
        let (toe_m, heel_m) = foot_from_stature(passenger.stature_m);
        Ankle {
            passive_stiffness_nm_per_rad: PASSIVE_STIFFNESS_PER_MGL * mgl,
            passive_damping_nms_per_rad: PASSIVE_DAMPING_PER_MGL_S * mgl,
            max_torque_nm: Some(MAX_TORQUE_DEFAULT_NM),
            toe_m,
            heel_m,
        }
    }
}

/// Ankle-to-toe and ankle-to-heel distances \[m\] for a stature \[m\].
pub fn foot_from_stature(stature_m: f64) -> (f64, f64) {
    let foot_m = FOOT_LENGTH_PER_STATURE * stature_m;
    (
        TOE_SHARE_OF_FOOT * foot_m,
        (1.0 - TOE_SHARE_OF_FOOT) * foot_m,
    )
}
