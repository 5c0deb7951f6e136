//! The columns of a batch's rows, defined once: the command's CSV (`upright sweep`,
//! `upright population`) and the Python package's DataFrames both read them, so the
//! two give the same columns with the same values.

use crate::batch::population::Person;
use crate::batch::sweep::CaseResult;
use crate::model::controller::Controller;
use crate::model::scenario::Scenario;

/// The outcome columns of every sweep-like row, in order.
pub const OUTCOME_COLUMNS: [&str; 16] = [
    "outcome",
    "foot_off_s",
    "criterion",
    "direction",
    "end_reason",
    "theta_min_rad",
    "theta_max_rad",
    "ankle_torque_min_nm",
    "ankle_torque_max_nm",
    "torque_demand_min_nm",
    "torque_demand_max_nm",
    "cop_min_m",
    "cop_max_m",
    "xcom_min_m",
    "xcom_max_m",
    "error",
];

/// `N` consecutive names of `list` from `start`: a named subset of a column list,
/// so each column name is written once.
const fn columns<const N: usize>(list: &[&'static str], start: usize) -> [&'static str; N] {
    let mut out = [""; N];
    let mut i = 0;
    while i < N {
        out[i] = list[start + i];
        i += 1;
    }
    out
}

/// The numeric extremes among [`OUTCOME_COLUMNS`] (`theta_min_rad` to `xcom_max_m`),
/// in order: [`CaseResult::peak_values`].
pub const PEAK_COLUMNS: [&str; 10] = columns(&OUTCOME_COLUMNS, 5);

/// [`OUTCOME_COLUMNS`] as a CSV header fragment (no leading comma, no newline).
pub fn outcome_header() -> String {
    OUTCOME_COLUMNS.join(",")
}

/// The `outcome` of a case that could not be simulated.
pub const INVALID_OUTCOME: &str = "invalid";

impl CaseResult {
    /// The `outcome` column: `lost-balance` when balance was lost (also for a fall
    /// no enabled criterion caught: its `criterion` is empty), else `balanced`.
    pub fn outcome_name(&self) -> &'static str {
        if self.foot_off_s().is_some() {
            "lost-balance"
        } else {
            "balanced"
        }
    }

    /// The values of [`PEAK_COLUMNS`], in order: the minimum and maximum up to
    /// foot-off of θ, ankle torque, demanded torque, centre of pressure and XCoM.
    pub fn peak_values(&self) -> [f64; 10] {
        let p = &self.peaks;
        [
            p.theta_rad.min.value,
            p.theta_rad.max.value,
            p.ankle_torque_nm.min.value,
            p.ankle_torque_nm.max.value,
            p.torque_demand_nm.min.value,
            p.torque_demand_nm.max.value,
            p.cop_m.min.value,
            p.cop_m.max.value,
            p.xcom_m.min.value,
            p.xcom_m.max.value,
        ]
    }
}

/// The passenger columns of a population row (after `case`, before the outcome
/// columns): group, facing, then [`PERSON_NUMBER_COLUMNS`].
pub const PERSON_COLUMNS: [&str; 11] = [
    "group",
    "facing",
    "stature_m",
    "mass_kg",
    "max_plantarflexion_nm",
    "max_dorsiflexion_nm",
    "delay_s",
    "gain_nm_per_rad",
    "damping_nms_per_rad",
    "toe_m",
    "heel_m",
];

/// The numeric passenger columns (all but `group` and `facing`):
/// [`Person::row_values`].
pub const PERSON_NUMBER_COLUMNS: [&str; 9] = columns(&PERSON_COLUMNS, 2);

impl Person {
    /// The values of [`PERSON_NUMBER_COLUMNS`] for this passenger, whose scenario is
    /// `s` (`self.scenario(base)`): the drawn stature, mass, strengths (∞: no limit)
    /// and delay, the controller's gains (NaN unless delayed-PD) and the foot.
    pub fn row_values(&self, s: &Scenario) -> [f64; 9] {
        let (gain, damping) = match &s.controller {
            Controller::DelayedPd(pd) => (pd.gain_nm_per_rad, pd.damping_nms_per_rad),
            _ => (f64::NAN, f64::NAN),
        };
        [
            self.stature_m,
            self.mass_kg,
            self.max_plantarflexion_nm,
            self.max_dorsiflexion_nm,
            self.delay_s,
            gain,
            damping,
            s.ankle.toe_m,
            s.ankle.heel_m,
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_header_is_the_columns() {
        assert_eq!(
            outcome_header().split(',').collect::<Vec<_>>(),
            OUTCOME_COLUMNS
        );
        assert_eq!(PEAK_COLUMNS[..], OUTCOME_COLUMNS[5..15]);
        assert_eq!(PERSON_NUMBER_COLUMNS[..], PERSON_COLUMNS[2..]);
    }
}
