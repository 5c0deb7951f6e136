//! The recorded trajectory: one row per integration node, as columns, and where
//! rows go while a run computes them ([`TrajectorySink`]): kept in memory
//! ([`Trajectory`]), thinned to a bounded copy ([`Thinned`]), or streamed to a file
//! by the caller.

use serde::Serialize;
use std::ops::ControlFlow;

/// How many columns a trajectory row has.
pub const TRAJECTORY_WIDTH: usize = 14;
/// How many of them come from the sagittal plane (the rest are 0 in a sagittal run).
pub const SAGITTAL_COLUMNS: usize = 10;
/// One trajectory row, in the order of [`TRAJECTORY_COLUMNS`].
pub type Row = [f64; TRAJECTORY_WIDTH];

/// Column names, in order, as written to CSV. The last four are the planar
/// model's (0 in a sagittal run).
pub const TRAJECTORY_COLUMNS: [&str; TRAJECTORY_WIDTH] = [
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
    "lateral_accel_mps2",
    "phi_rad",
    "phi_rate_radps",
    "cop_lateral_m",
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
    /// Vehicle lateral acceleration \[m/s²\], positive to its left (0: none).
    pub lateral_accel_mps2: Vec<f64>,
    /// Frontal tilt φ \[rad\], to the passenger's left (0 in a sagittal run).
    pub phi_rad: Vec<f64>,
    /// Frontal tilt rate φ̇ \[rad/s\] (0 in a sagittal run).
    pub phi_rate_radps: Vec<f64>,
    /// Centre of pressure towards the passenger's left \[m\] (0 in a sagittal run).
    pub cop_lateral_m: Vec<f64>,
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
    pub fn row(&self, i: usize) -> Row {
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
            self.lateral_accel_mps2[i],
            self.phi_rad[i],
            self.phi_rate_radps[i],
            self.cop_lateral_m[i],
        ]
    }

    /// Appends a row in the order of [`TRAJECTORY_COLUMNS`].
    pub fn push(&mut self, row: Row) {
        for (c, v) in self.columns_mut().into_iter().zip(row) {
            c.push(v);
        }
    }

    fn columns_mut(&mut self) -> [&mut Vec<f64>; TRAJECTORY_WIDTH] {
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
            &mut self.lateral_accel_mps2,
            &mut self.phi_rad,
            &mut self.phi_rate_radps,
            &mut self.cop_lateral_m,
        ]
    }
}

/// Where a run's trajectory rows go, one at a time, as they are computed: the
/// first at t = 0, then one per step end (the values after a jump at a breakpoint).
/// Rows come in the order of [`TRAJECTORY_COLUMNS`]. Returning
/// [`ControlFlow::Break`] stops the run (a sink that cannot write, say), which then
/// ends with [`crate::SimulationError::Cancelled`].
pub trait TrajectorySink {
    /// Takes one row.
    fn row(&mut self, row: &Row) -> ControlFlow<()>;
}

impl TrajectorySink for Trajectory {
    fn row(&mut self, row: &Row) -> ControlFlow<()> {
        self.push(*row);
        ControlFlow::Continue(())
    }
}

/// A bounded copy of a trajectory of any length, for figures: every row while it
/// holds fewer than `max_rows`; whenever it reaches `max_rows` it drops every other
/// row it kept and keeps every second row from then on (then every 4th, 8th, …).
/// So it holds at most `max_rows` rows, evenly spaced in steps (every k-th row
/// from the first, k a power of 2), plus the run's last row. A run of fewer rows
/// is kept whole, bit for bit.
#[derive(Debug, Clone)]
pub struct Thinned {
    kept: Trajectory,
    max_rows: usize,
    /// Keep every `stride`-th row.
    stride: u64,
    /// Rows seen.
    seen: u64,
    /// The last row seen, if it was not kept.
    last: Option<Row>,
}

impl Thinned {
    /// An empty copy that will hold at most `max_rows` (≥ 2) rows plus the last.
    pub fn new(max_rows: usize) -> Thinned {
        Thinned {
            kept: Trajectory::default(),
            max_rows: max_rows.max(2),
            stride: 1,
            seen: 0,
            last: None,
        }
    }

    /// Every `k`-th row is kept: 1 until the run outgrew `max_rows`.
    pub fn stride(&self) -> u64 {
        self.stride
    }

    /// The rows kept, and the last row seen.
    pub fn into_trajectory(self) -> Trajectory {
        let mut t = self.kept;
        if let Some(row) = self.last {
            t.push(row);
        }
        t
    }
}

impl TrajectorySink for Thinned {
    fn row(&mut self, row: &Row) -> ControlFlow<()> {
        if self.seen.is_multiple_of(self.stride) {
            if self.kept.len() == self.max_rows {
                // Keep rows 0, 2, 4, … of those kept: every (2·stride)-th row.
                for c in self.kept.columns_mut() {
                    let mut i = 0;
                    c.retain(|_| {
                        i += 1;
                        i % 2 == 1
                    });
                }
                self.stride *= 2;
            }
            if self.seen.is_multiple_of(self.stride) {
                self.kept.push(*row);
                self.last = None;
            } else {
                self.last = Some(*row);
            }
        } else {
            self.last = Some(*row);
        }
        self.seen += 1;
        ControlFlow::Continue(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(i: u64) -> Row {
        [i as f64; TRAJECTORY_WIDTH]
    }

    /// Short runs are kept whole; long ones hold at most `max_rows` evenly spaced
    /// rows from the first, plus the last.
    #[test]
    fn thinned_copies_are_bounded_and_evenly_spaced() {
        let mut short = Thinned::new(8);
        for i in 0..8 {
            let _ = short.row(&row(i));
        }
        assert_eq!(short.stride(), 1);
        assert_eq!(
            short.into_trajectory().time_s,
            (0..8).map(|i| i as f64).collect::<Vec<_>>()
        );
        for n in [9u64, 100, 1001, 100_000] {
            let mut t = Thinned::new(10);
            for i in 0..n {
                let _ = t.row(&row(i));
            }
            let k = t.stride();
            let kept = t.into_trajectory().time_s;
            assert!(kept.len() <= 11, "{n}: {}", kept.len());
            assert_eq!(*kept.last().unwrap(), (n - 1) as f64);
            let body = &kept[..kept.len() - usize::from((n - 1) % k != 0)];
            for (j, v) in body.iter().enumerate() {
                assert_eq!(*v, (j as u64 * k) as f64, "{n}");
            }
            assert!(body.len() * 2 > 10 || n < 20, "{n}: at least half full");
        }
    }
}
