//! The problem: one scenario's equations, evaluated at an instant.
//!
//! [`Model`] holds the constants the right-hand side needs (the body, the passive
//! ankle, the strength and foot limits, the controller and its [`Plant`], the
//! criteria's limits) and evaluates, at a time and state: the controller's active
//! torque ([`Controller::active_torque`]), the passive torque (M3), the clamps (M4,
//! M12), θ̈ (M1, `crate::sim::dynamics`), the ground force (M6) and the extrapolated
//! CoM. It knows nothing of stepping, events or outputs (`crate::sim::simulation`).

use crate::model::controller::{Controller, Inner, Plant, Sensed};
use crate::model::criteria::Criterion;
use crate::model::profile::Side;
use crate::model::scenario::Scenario;
use crate::sim::breakpoints::{Breakpoints, Corners, Shifts};
use crate::sim::dynamics::{self, Body};
use crate::sim::history::History;
use crate::sim::outcome::Peaks;
use crate::sim::trajectory::{Row, STIFFNESS_MIN_THETA_RAD};

/// Everything the model computes at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Observation {
    /// Vehicle acceleration a \[m/s²\].
    pub accel_mps2: f64,
    /// Floor acceleration along the facing direction a_b = f·a \[m/s²\].
    pub accel_body_mps2: f64,
    /// Passive torque K·θ + B·ω \[N·m\].
    pub passive_nm: f64,
    /// Active torque the controller demands \[N·m\].
    pub active_demand_nm: f64,
    /// Total demanded, passive + active \[N·m\].
    pub demand_nm: f64,
    /// Total ankle torque after the strength limit, before the foot's \[N·m\].
    pub muscle_nm: f64,
    /// Total ankle torque acting on the body, after both limits \[N·m\].
    pub ankle_nm: f64,
    /// θ̈ \[rad/s²\].
    pub alpha_radps2: f64,
    /// Vertical ground force F_z \[N\].
    pub fz_n: f64,
    /// Extrapolated centre of mass \[m\].
    pub xcom_m: f64,
    /// Rate of the controller's internal state [`Inner`].
    pub inner_rate: Inner,
}

/// What [`Model::torques`] computes: all an RK4 stage needs, and the rest of an
/// [`Observation`] but the ground force and the XCoM.
#[derive(Debug, Clone, Copy)]
pub struct Torques {
    accel_mps2: f64,
    accel_body_mps2: f64,
    passive_nm: f64,
    active_demand_nm: f64,
    demand_nm: f64,
    ankle_nm: f64,
    muscle_nm: f64,
    /// θ̈ \[rad/s²\].
    pub alpha_radps2: f64,
    sc: (f64, f64),
    /// Rate of the controller's internal state.
    pub inner_rate: Inner,
}

/// The scenario turned into the constants the inner loop needs.
#[derive(Debug, Clone)]
pub struct Model<'a> {
    pub(crate) body: Body,
    pub(crate) damping: f64,
    pub(crate) controller: &'a Controller,
    pub(crate) plant: Plant<'a>,
    toe_m: f64,
    heel_m: f64,
    pub(crate) foot_limits_torque: bool,
    forward_limit_rad: f64,
    backward_limit_rad: f64,
}

impl<'a> Model<'a> {
    /// Precomputes the model of a (validated) scenario.
    pub fn new(s: &'a Scenario) -> Model<'a> {
        Model {
            body: Body::of(&s.passenger),
            damping: s.ankle.passive_damping_nms_per_rad,
            controller: &s.controller,
            plant: Plant::of(s),
            toe_m: s.ankle.toe_m,
            heel_m: s.ankle.heel_m,
            foot_limits_torque: s.ankle.foot_limits_torque,
            forward_limit_rad: s.criteria.forward_limit_rad,
            backward_limit_rad: s.criteria.backward_limit_rad,
        }
    }

    /// The controller's internal state at t = 0.
    pub fn initial_inner(&self) -> Inner {
        self.controller.initial_state(&self.plant)
    }

    /// The ankle torques, θ̈ and the rate of the internal state at time `t` (one-sided
    /// limit `side`) in state (θ, ω, x): all an RK4 stage needs.
    #[inline]
    pub fn torques(
        &self,
        t: f64,
        side: Side,
        theta: f64,
        omega: f64,
        x: &Inner,
        history: &mut History,
    ) -> Torques {
        let p = &self.plant;
        let accel_mps2 = p.profile.accel_mps2(t, side);
        let accel_body_mps2 = p.facing_sign * accel_mps2;
        let passive_nm = p.passive_stiffness_nm_per_rad * theta + self.damping * omega;
        let now = Sensed {
            t,
            side,
            theta_rad: theta,
            omega_radps: omega,
        };
        let (active_demand_nm, inner_rate) = self.controller.active_torque(p, now, x, history);
        let demand_nm = passive_nm + active_demand_nm;
        let muscle_nm = demand_nm.clamp(-p.max_dorsi_nm, p.max_plantar_nm);
        let sc = dynamics::sin_cos(theta);
        let ankle_nm = if self.foot_limits_torque {
            let (hi, lo) = dynamics::foot_torque_limits_nm(
                &self.body,
                sc,
                omega,
                accel_body_mps2,
                self.toe_m,
                self.heel_m,
            );
            if hi >= lo {
                muscle_nm.clamp(lo, hi)
            } else {
                // F_z would be negative whatever the torque: the feet are unloaded
                // and transmit nothing (the run ends as `Unloaded`).
                0.0
            }
        } else {
            muscle_nm
        };
        let alpha_radps2 =
            dynamics::angular_acceleration_radps2(&self.body, sc, accel_body_mps2, ankle_nm);
        Torques {
            accel_mps2,
            accel_body_mps2,
            passive_nm,
            active_demand_nm,
            demand_nm,
            muscle_nm,
            ankle_nm,
            alpha_radps2,
            sc,
            inner_rate,
        }
    }

    /// Evaluates the model at time `t` (one-sided limit `side`) in state (θ, ω):
    /// torques, θ̈, ground force and extrapolated CoM. `history` supplies delayed states.
    #[inline]
    pub fn observe(
        &self,
        t: f64,
        side: Side,
        theta: f64,
        omega: f64,
        x: &Inner,
        history: &mut History,
    ) -> Observation {
        let q = self.torques(t, side, theta, omega, x, history);
        Observation {
            accel_mps2: q.accel_mps2,
            accel_body_mps2: q.accel_body_mps2,
            passive_nm: q.passive_nm,
            active_demand_nm: q.active_demand_nm,
            demand_nm: q.demand_nm,
            muscle_nm: q.muscle_nm,
            ankle_nm: q.ankle_nm,
            alpha_radps2: q.alpha_radps2,
            fz_n: dynamics::vertical_force_n(&self.body, q.sc, omega, q.alpha_radps2),
            xcom_m: dynamics::xcom_m(&self.body, q.sc, omega, q.accel_body_mps2),
            inner_rate: q.inner_rate,
        }
    }

    /// The criterion's (forward, backward) signals: negative while balanced, ≥ 0 once
    /// it fires (docs/criteria.md, eqs. C1–C4).
    #[inline]
    pub fn signals(&self, criterion: Criterion, theta: f64, o: &Observation) -> (f64, f64) {
        let p = &self.plant;
        match criterion {
            Criterion::Angle => (
                theta - self.forward_limit_rad,
                -theta - self.backward_limit_rad,
            ),
            // The muscles' torque against what the foot can transmit: with the foot
            // limiting the torque, this is where the foot starts to rotate.
            Criterion::Cop => (
                o.muscle_nm - o.fz_n * self.toe_m,
                -o.muscle_nm - o.fz_n * self.heel_m,
            ),
            Criterion::Xcom => (o.xcom_m - self.toe_m, -o.xcom_m - self.heel_m),
            Criterion::Torque => (
                o.demand_nm - p.max_plantar_nm,
                -o.demand_nm - p.max_dorsi_nm,
            ),
            // No frontal plane: the centre of pressure stays between the feet.
            Criterion::Unload | Criterion::Edge => (-1.0, -1.0),
        }
    }

    /// Share of each limit a criterion has used at the peaks (1 = at the limit).
    pub fn usage(&self, criterion: Criterion, peaks: &Peaks) -> (f64, f64) {
        let p = &self.plant;
        let (range, fwd, bwd) = match criterion {
            Criterion::Angle => (
                &peaks.theta_rad,
                self.forward_limit_rad,
                self.backward_limit_rad,
            ),
            Criterion::Cop => (&peaks.cop_m, self.toe_m, self.heel_m),
            Criterion::Xcom => (&peaks.xcom_m, self.toe_m, self.heel_m),
            Criterion::Torque => (&peaks.torque_demand_nm, p.max_plantar_nm, p.max_dorsi_nm),
            Criterion::Unload | Criterion::Edge => return (0.0, 0.0),
        };
        let (hi, lo) = (range.max.value, range.min.value);
        ((hi / fwd).max(0.0), (-lo / bwd).max(0.0))
    }

    /// One trajectory row at `t` in state (θ, ω) with the model's `o`, in the order
    /// of [`crate::sim::trajectory::TRAJECTORY_COLUMNS`].
    #[inline]
    pub fn trajectory_row(&self, t: f64, theta: f64, omega: f64, o: &Observation) -> Row {
        let stiffness = if theta.abs() >= STIFFNESS_MIN_THETA_RAD {
            (o.ankle_nm - self.damping * omega) / theta
        } else {
            f64::NAN
        };
        [
            t,
            o.accel_mps2,
            theta,
            omega,
            o.ankle_nm,
            o.passive_nm,
            o.ankle_nm - o.passive_nm,
            stiffness,
            o.ankle_nm / o.fz_n,
            o.xcom_m,
            0.0,
            0.0,
            0.0,
            0.0,
        ]
    }

    /// Before this time \[s\] nothing in the equations depends on time: the profile
    /// is 0 before it starts ([`crate::Profile::start_s`]) and the controller is off
    /// before a positive onset (or on throughout from an onset at 0). Every change
    /// at or after it is also a breakpoint, which [`crate::sim::simulation`] checks
    /// separately; this bound covers the changes that fall within the merge
    /// tolerance of 0 and were dropped from the breakpoints.
    pub fn time_invariant_until_s(&self, s: &Scenario) -> f64 {
        let profile = s.profile.start_s().unwrap_or(f64::INFINITY);
        let onset = self.plant.onset_s;
        let controller = if onset > 0.0 { onset } else { f64::INFINITY };
        profile.min(controller)
    }

    /// Times where the input or a delayed copy of it has a corner or a jump, in
    /// (0, duration). Steps end exactly on them. With a feedback delay d: the jumps
    /// and corners of a trapezoid or step profile and the controller onset, each
    /// also plus d and plus 2d (where it reappears in the delayed feedback, one
    /// derivative smoother each time), go into `out` (its memory is reused); a
    /// sampled profile's later samples (corners) are returned, to reappear plus d
    /// and plus 2d as far as the law needs ([`Controller::corner_copies`];
    /// docs/model.md, "Numerical method").
    /// [`crate::sim::breakpoints::Merge`] merges them.
    pub(crate) fn breakpoints_into<'s>(
        &self,
        s: &'s Scenario,
        out: &mut Breakpoints,
    ) -> Corners<'s> {
        let jumps = &mut out.jumps;
        jumps.clear();
        s.profile.jumps_into(jumps);
        if self.plant.onset_s.is_finite() {
            jumps.push(self.plant.onset_s);
        }
        let d = s.controller.delay_s();
        let mut copies = Shifts::default();
        copies.add(d, 2);
        copies.push_copies(jumps);
        let mut shifts = Shifts::default();
        shifts.add(d, s.controller.corner_copies());
        Corners {
            lists: [s.profile.kinks(), &[]],
            shifts,
        }
    }
}

/// Breakpoints closer than this to a grid point or each other are merged \[s\].
pub fn merge_tolerance_s(dt: f64) -> f64 {
    dt * 1e-6
}
