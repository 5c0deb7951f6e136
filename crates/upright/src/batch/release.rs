//! The lean-and-release protocol (Robinovitch et al. 2002): the largest forward lean
//! from which a released passenger recovers with the ankles alone, and the ankle
//! torque's onset, peak and rate of rise in that recovery.
//!
//! The scenario is the `lean-release` preset (or any scenario with a held start,
//! `initial.ankle_torque_nm`): the tilt `initial.theta_rad` is bisected between
//! upright and the static limit, where the centre of pressure of the still body
//! reaches the toe (sin θ = toe/L).

use crate::model::scenario::Scenario;
use crate::sim::error::SimulationError;
use crate::sim::outcome::Outcome;
use crate::sim::simulation::{simulate_in, RunOptions, StopRule, Workspace};
use serde::Serialize;

/// The active torque has started to rise once it exceeds its held value by this
/// much \[N·m\]: our choice, about 5 % of the peak rise in the source's trials.
pub const TORQUE_ONSET_THRESHOLD_NM: f64 = 5.0;
/// The scan for the first recoverable lean below the static limit steps by this
/// much \[rad\] (0.25°).
pub const LEAN_SCAN_STEP_RAD: f64 = 0.25 * std::f64::consts::PI / 180.0;
/// The largest recoverable lean is bisected to this width \[rad\] (0.0006°).
pub const LEAN_TOLERANCE_RAD: f64 = 1e-5;

/// What the lean-and-release protocol measures.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ReleaseReport {
    /// Largest initial lean from which the feet stay flat \[rad\].
    pub largest_recoverable_lean_rad: f64,
    /// Static limit: the lean at which the still body's centre of pressure reaches
    /// the toe, asin(toe/L) \[rad\].
    pub static_lean_limit_rad: f64,
    /// Time after release at which the active torque exceeds its held value by
    /// [`TORQUE_ONSET_THRESHOLD_NM`], at the largest recoverable lean \[s\].
    pub torque_onset_s: f64,
    /// Peak total ankle torque in that recovery \[N·m\].
    pub peak_torque_nm: f64,
    /// Peak rate of rise of the total ankle torque in that recovery \[N·m/s\].
    pub peak_torque_rate_nmps: f64,
}

/// The static lean limit asin(toe/L) \[rad\] of a scenario's passenger and foot.
pub fn static_lean_limit_rad(s: &Scenario) -> f64 {
    (s.ankle.toe_m / s.passenger.com_height_m).min(1.0).asin()
}

/// Whether the passenger released from `lean_rad` keeps the feet flat.
pub fn recovers(
    ws: &mut Workspace,
    base: &Scenario,
    lean_rad: f64,
) -> Result<bool, SimulationError> {
    let mut s = base.clone();
    s.initial.theta_rad = lean_rad;
    let options = RunOptions {
        record_trajectory: false,
        stop: StopRule::FootOff,
    };
    Ok(matches!(
        simulate_in(ws, &s, &options)?.outcome,
        Outcome::Balanced
    ))
}

/// Why the protocol cannot run on a scenario.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ReleaseError {
    /// The scenario is not a lean-and-release test.
    #[error("{0}")]
    NotARelease(String),
    /// No lean between upright and the static limit recovers.
    #[error("no lean between 0 and the static limit ({limit_deg:.2}°) recovers\n  fix: check the baseline torque initial.ankle_torque_nm and the model")]
    NeverRecovers {
        /// The static limit \[deg\].
        limit_deg: f64,
    },
    /// A run failed.
    #[error("{0}")]
    Simulation(#[from] SimulationError),
}

/// Runs the protocol on `base` (whose `initial.theta_rad` is replaced). `base` must
/// be a held start (`initial.ankle_torque_nm`) with no vehicle motion.
pub fn lean_release(base: &Scenario) -> Result<ReleaseReport, ReleaseError> {
    if base.initial.ankle_torque_nm.is_none() {
        return Err(ReleaseError::NotARelease(
            "initial.ankle_torque_nm: not set, so this is not a lean-and-release scenario\n  fix: start from preset = \"lean-release\" (or set initial.ankle_torque_nm, the tethered baseline torque)".into(),
        ));
    }
    if base.profile.start_s().is_some() {
        return Err(ReleaseError::NotARelease(
            "profile: the vehicle moves, and a lean-and-release test has no vehicle motion\n  fix: start from preset = \"lean-release\", or give a zero profile".into(),
        ));
    }
    let mut ws = Workspace::default();
    let static_limit = static_lean_limit_rad(base);
    // Scan down from the static limit for the first lean that recovers, then
    // bisect above it. (Below the lean whose gravity torque matches the baseline
    // torque the release pushes the body backward, so small leans can fail too:
    // the limit is the largest recoverable lean, approached from above.)
    let (mut lo, mut hi) = (0.0, static_limit);
    let mut lean = static_limit;
    let mut found = false;
    while lean > 0.0 {
        let below = (lean - LEAN_SCAN_STEP_RAD).max(0.0);
        if recovers(&mut ws, base, below)? {
            (lo, hi) = (below, lean);
            found = true;
            break;
        }
        lean = below;
    }
    if !found {
        return Err(ReleaseError::NeverRecovers {
            limit_deg: static_limit.to_degrees(),
        });
    }
    while hi - lo > LEAN_TOLERANCE_RAD {
        let mid = 0.5 * (lo + hi);
        if recovers(&mut ws, base, mid)? {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let mut s = base.clone();
    s.initial.theta_rad = lo;
    let options = RunOptions {
        record_trajectory: true,
        stop: StopRule::FootOff,
    };
    let r = simulate_in(&mut ws, &s, &options)?;
    let tr = r.trajectory.expect("recorded");
    let held = tr.active_torque_nm.first().copied().unwrap_or(0.0);
    // The threshold crossing, interpolated linearly between recorded steps (so the
    // onset moves continuously with the delay, not in steps of the time step).
    let level = held + TORQUE_ONSET_THRESHOLD_NM;
    let torque_onset_s = (1..tr.len())
        .find(|&i| tr.active_torque_nm[i] > level)
        .map_or(f64::NAN, |i| {
            let (t0, t1) = (tr.time_s[i - 1], tr.time_s[i]);
            let (a0, a1) = (tr.active_torque_nm[i - 1], tr.active_torque_nm[i]);
            t0 + (t1 - t0) * (level - a0) / (a1 - a0)
        });
    let peak_torque_nm = tr
        .ankle_torque_nm
        .iter()
        .copied()
        .fold(f64::NEG_INFINITY, f64::max);
    let peak_torque_rate_nmps = tr
        .time_s
        .windows(2)
        .zip(tr.ankle_torque_nm.windows(2))
        .map(|(t, q)| (q[1] - q[0]) / (t[1] - t[0]))
        .fold(f64::NEG_INFINITY, f64::max);
    Ok(ReleaseReport {
        largest_recoverable_lean_rad: lo,
        static_lean_limit_rad: static_limit,
        torque_onset_s,
        peak_torque_nm,
        peak_torque_rate_nmps,
    })
}
