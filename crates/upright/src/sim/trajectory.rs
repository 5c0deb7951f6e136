//! The recorded trajectory: one row per integration node, as columns.

use serde::Serialize;

/// Column names, in order, as written to CSV.
pub const TRAJECTORY_COLUMNS: [&str; 10] = [
    "time_s",
    "accel_mps2",
    "theta_rad",
    "omega_radps",
    "ankle_torque_nm",
    "passive_torque_nm",
    "active_torque_nm",
    "stiffness_nm_per_rad",
    "cop_m",
    "xcom_m",
];

/// Below this |θ| \[rad\] the effective stiffness (τ − B·ω)/θ is reported as
/// undefined (NaN), since it divides by θ.
pub const STIFFNESS_MIN_THETA_RAD: f64 = 1e-6;

/// Trajectory columns. Values at a profile jump are the ones that hold after it.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct Trajectory {
    /// Time \[s\].
    pub time_s: Vec<f64>,
    /// Vehicle acceleration a(t) \[m/s²\] (not the body-frame a_b).
    pub accel_mps2: Vec<f64>,
    /// Forward tilt θ \[rad\].
    pub theta_rad: Vec<f64>,
    /// Tilt rate ω \[rad/s\].
    pub omega_radps: Vec<f64>,
    /// Total ankle torque on the body after the strength limit \[N·m\].
    pub ankle_torque_nm: Vec<f64>,
    /// Passive part K·θ + B·ω \[N·m\].
    pub passive_torque_nm: Vec<f64>,
    /// Active part actually delivered: ankle − passive \[N·m\].
    pub active_torque_nm: Vec<f64>,
    /// Effective stiffness (τ_ankle − B·ω)/θ \[N·m/rad\] (the report's eq. 4.15);
    /// NaN where |θ| < [`STIFFNESS_MIN_THETA_RAD`].
    pub stiffness_nm_per_rad: Vec<f64>,
    /// Centre of pressure ahead of the ankle, τ/F_z \[m\].
    pub cop_m: Vec<f64>,
    /// Extrapolated centre of mass ahead of the ankle, floor-acceleration corrected \[m\].
    pub xcom_m: Vec<f64>,
}

impl Trajectory {
    /// Number of rows.
    pub fn len(&self) -> usize {
        self.time_s.len()
    }

    /// Whether there are no rows.
    pub fn is_empty(&self) -> bool {
        self.time_s.is_empty()
    }

    /// Removes every row, keeping memory.
    pub fn clear(&mut self) {
        for c in self.columns_mut() {
            c.clear();
        }
    }

    /// Row `i` in the order of [`TRAJECTORY_COLUMNS`].
    pub fn row(&self, i: usize) -> [f64; 10] {
        [
            self.time_s[i],
            self.accel_mps2[i],
            self.theta_rad[i],
            self.omega_radps[i],
            self.ankle_torque_nm[i],
            self.passive_torque_nm[i],
            self.active_torque_nm[i],
            self.stiffness_nm_per_rad[i],
            self.cop_m[i],
            self.xcom_m[i],
        ]
    }

    /// Appends a row in the order of [`TRAJECTORY_COLUMNS`].
    pub fn push(&mut self, row: [f64; 10]) {
        for (c, v) in self.columns_mut().into_iter().zip(row) {
            c.push(v);
        }
    }

    fn columns_mut(&mut self) -> [&mut Vec<f64>; 10] {
        [
            &mut self.time_s,
            &mut self.accel_mps2,
            &mut self.theta_rad,
            &mut self.omega_radps,
            &mut self.ankle_torque_nm,
            &mut self.passive_torque_nm,
            &mut self.active_torque_nm,
            &mut self.stiffness_nm_per_rad,
            &mut self.cop_m,
            &mut self.xcom_m,
        ]
    }
}
