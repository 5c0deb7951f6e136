//! Running a scenario: the model is evaluated by [`Model::observe`], advanced by
//! [`crate::sim::integrator::rk4_step`], and stopped by the criteria and the
//! [`StopRule`]. Losing balance is an [`Outcome`], not an error.

use crate::model::controller::Controller;
use crate::model::criteria::{Criterion, Direction, ALL_CRITERIA};
use crate::model::profile::{CompiledProfile, Side};
use crate::model::scenario::Scenario;
use crate::model::units::GRAVITY_MPS2;
use crate::sim::dynamics::{self, Body};
use crate::sim::error::SimulationError;
use crate::sim::history::{self, History, Node};
use crate::sim::integrator::{locate_crossing, rk4_step};
use crate::sim::outcome::{
    CriterionResult, Crossing, EndReason, Outcome, Peaks, Range, SimulationResult,
};
use crate::sim::trajectory::{Trajectory, STIFFNESS_MIN_THETA_RAD};

/// Crossings are located to a bracket narrower than this \[s\].
pub const CROSSING_TOLERANCE_S: f64 = 1e-12;

/// When a run stops, besides reaching `duration_s`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum StopRule {
    /// Stop at foot-off (the earliest criterion): fastest; later criteria read `None`.
    FootOff,
    /// Go on until every enabled criterion has fired, so each reports when it would
    /// have fired. The model past foot-off assumes the foot stays flat.
    #[default]
    AllCriteria,
}

/// How to run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct RunOptions {
    /// Record the trajectory (off for sweeps).
    pub record_trajectory: bool,
    /// When to stop.
    pub stop: StopRule,
}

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

/// The controller's internal state: the active torque τ_a \[N·m\] and its rate
/// \[N·m/s\] (activation dynamics, eq. M11), and the lean filter's output r \[rad\]
/// (eq. M10). All zero, and constant, for a controller without them.
pub type Inner = [f64; 3];
const ACT: usize = 0;
const ACT_RATE: usize = 1;
const LEAN: usize = 2;

/// What [`Model::torques`] computes.
#[derive(Debug, Clone, Copy)]
struct Torques {
    accel_mps2: f64,
    accel_body_mps2: f64,
    passive_nm: f64,
    active_demand_nm: f64,
    demand_nm: f64,
    ankle_nm: f64,
    muscle_nm: f64,
    alpha_radps2: f64,
    sc: (f64, f64),
    inner_rate: Inner,
}

/// The scenario turned into the constants the inner loop needs.
#[derive(Debug, Clone)]
pub struct Model<'a> {
    body: Body,
    facing_sign: f64,
    stiffness: f64,
    damping: f64,
    /// Strength towards the toe and towards the heel \[N·m\].
    max_plantar: f64,
    max_dorsi: f64,
    controller: &'a Controller,
    /// The active torque before the controller's onset \[N·m\].
    hold_nm: f64,
    /// When the controller starts to act \[s\].
    controller_onset_s: f64,
    profile: CompiledProfile<'a>,
    toe_m: f64,
    heel_m: f64,
    foot_limits_torque: bool,
    forward_limit_rad: f64,
    backward_limit_rad: f64,
}

impl<'a> Model<'a> {
    /// Precomputes the model of a (validated) scenario.
    pub fn new(s: &'a Scenario) -> Model<'a> {
        let controller_onset_s = match &s.controller {
            Controller::None => f64::INFINITY,
            // A held start (a tethered lean) is released at the onset, and the
            // release is sensed one delay later.
            Controller::DelayedPd(pd) if s.initial.ankle_torque_nm.is_some() => {
                pd.onset_s + pd.delay_s
            }
            Controller::DelayedPd(pd) => pd.onset_s,
            Controller::Report(r) => s
                .profile
                .start_s()
                .map_or(f64::INFINITY, |t0| t0 + r.reaction_time_s),
        };
        Model {
            body: Body::of(&s.passenger),
            facing_sign: s.passenger.facing.sign(),
            stiffness: s.ankle.passive_stiffness_nm_per_rad,
            damping: s.ankle.passive_damping_nms_per_rad,
            max_plantar: s.ankle.strength_nm().0,
            max_dorsi: s.ankle.strength_nm().1,
            controller: &s.controller,
            hold_nm: s.initial.ankle_torque_nm.map_or(0.0, |t| {
                t - (s.ankle.passive_stiffness_nm_per_rad * s.initial.theta_rad
                    + s.ankle.passive_damping_nms_per_rad * s.initial.omega_radps)
            }),
            controller_onset_s,
            profile: s.profile.compile(),
            toe_m: s.ankle.toe_m,
            heel_m: s.ankle.heel_m,
            foot_limits_torque: s.ankle.foot_limits_torque,
            forward_limit_rad: s.criteria.forward_limit_rad,
            backward_limit_rad: s.criteria.backward_limit_rad,
        }
    }

    /// The ankle torques, θ̈ and the rate of the internal state at time `t` (one-sided
    /// limit `side`) in state (θ, ω, x): all an RK4 stage needs.
    #[inline]
    fn torques(
        &self,
        t: f64,
        side: Side,
        theta: f64,
        omega: f64,
        x: &Inner,
        history: &mut History,
    ) -> Torques {
        let accel_mps2 = self.profile.accel_mps2(t, side);
        let accel_body_mps2 = self.facing_sign * accel_mps2;
        let passive_nm = self.stiffness * theta + self.damping * omega;
        let on =
            t > self.controller_onset_s || (t == self.controller_onset_s && side == Side::Right);
        let mut inner_rate = [0.0; 3];
        let active_demand_nm = match self.controller {
            Controller::None => self.hold_nm,
            Controller::Report(r) => {
                if on {
                    r.gain_nm_per_rad(theta, omega) * theta
                } else {
                    self.hold_nm
                }
            }
            Controller::DelayedPd(pd) => {
                // The gravito-inertial vertical, sensed with the delay (eq. M10).
                let lean_input = || {
                    let a_b_d = self.facing_sign * self.profile.accel_mps2(t - pd.delay_s, side);
                    (a_b_d / GRAVITY_MPS2).atan()
                };
                let reference = if pd.lean_weight == 0.0 {
                    0.0
                } else if pd.lean_time_constant_s > 0.0 {
                    inner_rate[LEAN] = (lean_input() - x[LEAN]) / pd.lean_time_constant_s;
                    pd.lean_weight * x[LEAN]
                } else {
                    pd.lean_weight * lean_input()
                };
                let command = if on {
                    let delayed = if pd.delay_s > 0.0 {
                        history.at(t - pd.delay_s)
                    } else {
                        (theta, omega)
                    };
                    let u = pd.command_nm(delayed, reference, self.stiffness);
                    if pd.accel_gain_nms2_per_rad != 0.0 {
                        u + pd.accel_gain_nms2_per_rad * history.alpha_at(t - pd.delay_s)
                    } else {
                        u
                    }
                } else {
                    self.hold_nm
                };
                match &pd.activation {
                    None => command,
                    Some(act) => {
                        let command = command.clamp(-self.max_dorsi, self.max_plantar);
                        inner_rate[ACT] = x[ACT_RATE];
                        inner_rate[ACT_RATE] =
                            act.torque_acceleration(command, x[ACT], x[ACT_RATE]);
                        x[ACT]
                    }
                }
            }
        };
        let demand_nm = passive_nm + active_demand_nm;
        let muscle_nm = demand_nm.clamp(-self.max_dorsi, self.max_plantar);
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

    /// The internal state at t = 0: the active torque at its hold value, at rest, and
    /// the lean filter settled on the gravito-inertial vertical of the start.
    pub fn initial_inner(&self) -> Inner {
        let mut x = [0.0; 3];
        if let Controller::DelayedPd(pd) = self.controller {
            if pd.activation.is_some() {
                x[ACT] = self.hold_nm;
            }
            if pd.lean_weight != 0.0 && pd.lean_time_constant_s > 0.0 {
                let a_b = self.facing_sign * self.profile.accel_mps2(-pd.delay_s, Side::Right);
                x[LEAN] = (a_b / GRAVITY_MPS2).atan();
            }
        }
        x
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
                o.demand_nm - self.max_plantar,
                -o.demand_nm - self.max_dorsi,
            ),
        }
    }

    /// Share of each limit a criterion has used at the peaks (1 = at the limit).
    fn usage(&self, criterion: Criterion, p: &Peaks) -> (f64, f64) {
        let (range, fwd, bwd) = match criterion {
            Criterion::Angle => (
                &p.theta_rad,
                self.forward_limit_rad,
                self.backward_limit_rad,
            ),
            Criterion::Cop => (&p.cop_m, self.toe_m, self.heel_m),
            Criterion::Xcom => (&p.xcom_m, self.toe_m, self.heel_m),
            Criterion::Torque => (&p.torque_demand_nm, self.max_plantar, self.max_dorsi),
        };
        let (hi, lo) = (range.max.value, range.min.value);
        ((hi / fwd).max(0.0), (-lo / bwd).max(0.0))
    }

    /// Times where the input or a delayed copy of it has a corner or a jump, in
    /// (0, duration): the profile's breakpoints and the controller onset, and with a
    /// feedback delay d also those plus d and plus 2d (where the jump reappears, one
    /// derivative smoother each time). Steps end exactly on them.
    fn breakpoints(&self, s: &Scenario) -> Vec<f64> {
        let mut base = s.profile.breakpoints();
        if self.controller_onset_s.is_finite() {
            base.push(self.controller_onset_s);
        }
        let d = s.controller.delay_s();
        let mut all = base.clone();
        if d > 0.0 {
            all.extend(base.iter().map(|b| b + d));
            all.extend(base.iter().map(|b| b + 2.0 * d));
        }
        let merge = merge_tolerance_s(s.time_step_s);
        all.retain(|&b| b > merge && b < s.duration_s - merge);
        all.sort_by(f64::total_cmp);
        all.dedup_by(|b, a| *b - *a <= merge);
        all
    }
}

/// Breakpoints closer than this to a grid point or each other are merged \[s\].
fn merge_tolerance_s(dt: f64) -> f64 {
    dt * 1e-6
}

/// Reusable buffers, so that sweeps allocate once per thread.
#[derive(Debug, Default, Clone)]
pub struct Workspace {
    history: History,
    trajectory: Trajectory,
}

/// Runs a scenario with fresh buffers. See [`simulate_in`].
pub fn simulate(
    scenario: &Scenario,
    options: &RunOptions,
) -> Result<SimulationResult, SimulationError> {
    simulate_in(&mut Workspace::default(), scenario, options)
}

struct Tracker {
    peaks: Peaks,
}

impl Tracker {
    fn new(t: f64, theta: f64, o: &Observation) -> Tracker {
        Tracker {
            peaks: Peaks {
                theta_rad: Range::at(theta, t),
                ankle_torque_nm: Range::at(o.ankle_nm, t),
                torque_demand_nm: Range::at(o.demand_nm, t),
                cop_m: Range::at(o.ankle_nm / o.fz_n, t),
                xcom_m: Range::at(o.xcom_m, t),
            },
        }
    }

    #[inline]
    fn include(&mut self, t: f64, theta: f64, o: &Observation) {
        let p = &mut self.peaks;
        p.theta_rad.include(theta, t);
        p.ankle_torque_nm.include(o.ankle_nm, t);
        p.torque_demand_nm.include(o.demand_nm, t);
        p.cop_m.include(o.ankle_nm / o.fz_n, t);
        p.xcom_m.include(o.xcom_m, t);
    }
}

fn record(traj: &mut Trajectory, damping: f64, t: f64, theta: f64, omega: f64, o: &Observation) {
    let stiffness = if theta.abs() >= STIFFNESS_MIN_THETA_RAD {
        (o.ankle_nm - damping * omega) / theta
    } else {
        f64::NAN
    };
    traj.push([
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
    ]);
}

/// Runs a scenario, reusing `ws`'s buffers.
///
/// The scenario is validated first. The step is `time_step_s`, shortened so that
/// every breakpoint (profile corners and jumps, controller onset and their delayed
/// copies) falls on a step end. After each step every enabled criterion's signals
/// are checked; a sign change is located inside the step on the Hermite dense
/// output to [`CROSSING_TOLERANCE_S`].
pub fn simulate_in(
    ws: &mut Workspace,
    s: &Scenario,
    options: &RunOptions,
) -> Result<SimulationResult, SimulationError> {
    s.validate()?;
    let model = Model::new(s);
    let breakpoints = model.breakpoints(s);
    let dt = s.time_step_s;
    let duration = s.duration_s;
    let merge = merge_tolerance_s(dt);
    let enabled: Vec<Criterion> = s.criteria.enabled.clone();

    let history = &mut ws.history;
    history.clear();
    let max_delay_s = s.controller.delay_s();
    let traj = &mut ws.trajectory;
    traj.clear();

    let (mut theta, mut omega) = (s.initial.theta_rad, s.initial.omega_radps);
    history.push(Node {
        t: 0.0,
        theta,
        omega,
        alpha_left: 0.0,
        alpha_right: 0.0,
        inv_h: 0.0,
    });
    let mut inner = model.initial_inner();
    let mut obs = model.observe(0.0, Side::Right, theta, omega, &inner, history);
    {
        let n0 = history.last_mut();
        n0.alpha_left = obs.alpha_radps2;
        n0.alpha_right = obs.alpha_radps2;
    }
    if options.record_trajectory {
        record(traj, model.damping, 0.0, theta, omega, &obs);
    }
    let mut tracker = Tracker::new(0.0, theta, &obs);
    let mut crossings: [Option<Crossing>; 4] = [None; 4];
    let mut foot_off: Option<(f64, Criterion, Direction)> = None;
    // Signals at the start and the end of the current step, per enabled criterion.
    let mut sig = [(0.0, 0.0); 4];
    let mut sig_end = [(0.0, 0.0); 4];
    for (k, &c) in enabled.iter().enumerate() {
        sig[k] = model.signals(c, theta, &obs);
    }
    let mut crossed = 0usize;
    // A criterion already past its limit at t = 0 fires at 0.
    for (k, &c) in enabled.iter().enumerate() {
        let (f, b) = sig[k];
        if f >= 0.0 || b >= 0.0 {
            let direction = if f >= 0.0 {
                Direction::Forward
            } else {
                Direction::Backward
            };
            crossings[c.index()] = Some(Crossing {
                time_s: 0.0,
                direction,
            });
            crossed += 1;
            if foot_off.is_none() {
                foot_off = Some((0.0, c, direction));
            }
        }
    }

    let mut t = 0.0;
    let mut grid = 0usize;
    let mut next_bp = 0usize;
    let mut end_reason = EndReason::Duration;
    // When the body reached 90° or the feet unloaded (located), if the run ended so.
    let mut fell_s = f64::NAN;

    'run: while t < duration {
        if foot_off.is_some() && options.stop == StopRule::FootOff {
            end_reason = EndReason::FootOff;
            break;
        }
        if !enabled.is_empty() && crossed == enabled.len() {
            end_reason = EndReason::AllCriteria;
            break;
        }
        // The next step end: the next grid point, or an earlier breakpoint.
        let t_grid = ((grid + 1) as f64 * dt).min(duration);
        let (t1, on_grid, at_bp) = match breakpoints.get(next_bp) {
            Some(&b) if b < t_grid - merge => (b, false, true),
            Some(&b) if b <= t_grid + merge => (b, true, true),
            _ => (t_grid, true, false),
        };
        if at_bp {
            next_bp += 1;
        }
        if on_grid {
            grid += 1;
        }
        let start = *history
            .nodes()
            .last()
            .expect("history starts with the initial state");
        let (th1, om1, inner1) = rk4_step(
            t,
            t1,
            (theta, omega),
            inner,
            (obs.alpha_radps2, obs.inner_rate),
            |tt, side, th, om, x| {
                let q = model.torques(tt, side, th, om, x, history);
                (q.alpha_radps2, q.inner_rate)
            },
        );
        // A run stops when |θ| reaches 90°, so one step past 180° (or a non-finite
        // state or torque) is the integrator failing, not the passenger falling.
        // A state that has decayed below the smallest normal number is flushed to 0:
        // subnormal arithmetic is 40× slower here, and such a state is at rest to
        // 1e-308 rad (docs/model.md, "Numerical method").
        let flush = |v: f64| if v.abs() < f64::MIN_POSITIVE { 0.0 } else { v };
        let (th1, om1) = (flush(th1), flush(om1));
        let inner1 = inner1.map(flush);
        let obs_left = model.observe(t1, Side::Left, th1, om1, &inner1, history);
        let sane = th1.abs() <= std::f64::consts::PI
            && om1.is_finite()
            && inner1.iter().all(|v| v.is_finite())
            && obs_left.demand_nm.is_finite()
            && obs_left.fz_n.is_finite()
            && obs_left.xcom_m.is_finite();
        if !sane {
            return Err(SimulationError::NonFinite {
                time_s: t1,
                theta_rad: th1,
                omega_radps: om1,
            });
        }
        let end = Node {
            t: t1,
            theta: th1,
            omega: om1,
            alpha_left: obs_left.alpha_radps2,
            alpha_right: obs_left.alpha_radps2,
            inv_h: 0.0,
        };
        history.push(end);
        // The delayed queries of later steps reach back to t − d at the earliest.
        history.forget_before(t - max_delay_s);
        // The internal state between the step's ends, for locating crossings: cubic
        // Hermite from its values and rates at both ends, like θ and ω.
        let (t0, x0, dx0, dx1) = (t, inner, obs.inner_rate, obs_left.inner_rate);
        let dense_inner = move |tau: f64| -> Inner {
            std::array::from_fn(|i| history::hermite(t0, t1, x0[i], dx0[i], inner1[i], dx1[i], tau))
        };

        // Criteria over (t, t1]. Fast path: no signal reached zero in this step.
        let mut fired = false;
        for k in 0..enabled.len() {
            let s1 = model.signals(enabled[k], th1, &obs_left);
            fired |= (s1.0 >= 0.0 || s1.1 >= 0.0) && crossings[enabled[k].index()].is_none();
            sig_end[k] = s1;
        }
        let mut step_foot_off: Option<(f64, Criterion, Direction, f64, f64, Observation)> = None;
        if fired {
            for (k, &c) in enabled.iter().enumerate() {
                let (f1, b1) = sig_end[k];
                let (f0, b0) = sig[k];
                if crossings[c.index()].is_some() {
                    continue;
                }
                let mut best: Option<(f64, Direction)> = None;
                for (g0, g1, dir, sign) in [
                    (f0, f1, Direction::Forward, 0usize),
                    (b0, b1, Direction::Backward, 1usize),
                ] {
                    if g1 < 0.0 {
                        continue;
                    }
                    let tc = if g0 >= 0.0 {
                        t
                    } else {
                        locate_crossing(
                            |tau| {
                                let (th, om) = history::interpolate(&start, &end, tau);
                                let x = dense_inner(tau);
                                let o = model.observe(tau, Side::Right, th, om, &x, history);
                                let (sf, sb) = model.signals(c, th, &o);
                                if sign == 0 {
                                    sf
                                } else {
                                    sb
                                }
                            },
                            t,
                            g0,
                            t1,
                            g1,
                            CROSSING_TOLERANCE_S,
                        )
                    };
                    if best.is_none_or(|(tb, _)| tc < tb) {
                        best = Some((tc, dir));
                    }
                }
                if let Some((tc, direction)) = best {
                    crossings[c.index()] = Some(Crossing {
                        time_s: tc,
                        direction,
                    });
                    crossed += 1;
                    if foot_off.is_none() && step_foot_off.as_ref().is_none_or(|x| tc < x.0) {
                        let (th, om, x) = if tc <= t {
                            (start.theta, start.omega, inner)
                        } else {
                            let (th, om) = history::interpolate(&start, &end, tc);
                            (th, om, dense_inner(tc))
                        };
                        let o = model.observe(tc, Side::Right, th, om, &x, history);
                        step_foot_off = Some((tc, c, direction, th, om, o));
                    }
                }
            }
        }
        sig[..enabled.len()].copy_from_slice(&sig_end[..enabled.len()]);
        if let Some((tc, c, direction, th, _om, o)) = step_foot_off {
            tracker.include(tc, th, &o);
            foot_off = Some((tc, c, direction));
        } else if foot_off.is_none() {
            tracker.include(t1, th1, &obs_left);
        }

        // The right limit at a breakpoint, for the next step and the record.
        obs = if at_bp {
            let o = model.observe(t1, Side::Right, th1, om1, &inner1, history);
            history.last_mut().alpha_right = o.alpha_radps2;
            let was_balanced = foot_off.is_none();
            for (k, &c) in enabled.iter().enumerate() {
                sig[k] = model.signals(c, th1, &o);
                // A jump at the breakpoint can push a signal past zero at t1⁺ itself
                // (and it may fall back within the next step): it fires here.
                let (f, b) = sig[k];
                if crossings[c.index()].is_none() && (f >= 0.0 || b >= 0.0) {
                    let direction = if f >= 0.0 {
                        Direction::Forward
                    } else {
                        Direction::Backward
                    };
                    crossings[c.index()] = Some(Crossing {
                        time_s: t1,
                        direction,
                    });
                    crossed += 1;
                    if foot_off.is_none() {
                        foot_off = Some((t1, c, direction));
                    }
                }
            }
            if was_balanced {
                tracker.include(t1, th1, &o);
            }
            o
        } else {
            obs_left
        };
        if options.record_trajectory {
            record(traj, model.damping, t1, th1, om1, &obs);
        }
        t = t1;
        theta = th1;
        inner = inner1;
        omega = om1;
        // The run ends when the body reaches 90° or the feet unload; the instant is
        // located inside the step like a criterion's, for `Outcome::Fell`.
        let half_pi = std::f64::consts::FRAC_PI_2;
        if theta.abs() >= half_pi {
            end_reason = EndReason::Fell;
            fell_s = locate_crossing(
                |tau| history::interpolate(&start, &end, tau).0.abs() - half_pi,
                start.t,
                start.theta.abs() - half_pi,
                t1,
                th1.abs() - half_pi,
                CROSSING_TOLERANCE_S,
            );
            break 'run;
        }
        if obs.fz_n <= 0.0 {
            end_reason = EndReason::Unloaded;
            let mut unloading = |tau: f64| {
                let (th, om) = history::interpolate(&start, &end, tau);
                let x = dense_inner(tau);
                -model.observe(tau, Side::Right, th, om, &x, history).fz_n
            };
            let g0 = unloading(start.t);
            fell_s = if g0 >= 0.0 {
                start.t
            } else {
                locate_crossing(unloading, start.t, g0, t1, -obs.fz_n, CROSSING_TOLERANCE_S)
            };
            break 'run;
        }
    }

    let peaks = tracker.peaks;
    let criteria = ALL_CRITERIA
        .iter()
        .filter(|c| enabled.contains(c))
        .map(|&c| {
            let (usage_forward, usage_backward) = model.usage(c, &peaks);
            CriterionResult {
                criterion: c,
                crossing: crossings[c.index()],
                usage_forward,
                usage_backward,
            }
        })
        .collect();
    let outcome = match foot_off {
        Some((time_s, criterion, direction)) => Outcome::LostBalance {
            time_s,
            criterion,
            direction,
        },
        None if matches!(end_reason, EndReason::Fell | EndReason::Unloaded) => Outcome::Fell {
            time_s: fell_s,
            direction: if theta >= 0.0 {
                Direction::Forward
            } else {
                Direction::Backward
            },
        },
        None => Outcome::Balanced,
    };
    Ok(SimulationResult {
        outcome,
        criteria,
        peaks,
        end_s: t,
        end_reason,
        trajectory: options.record_trajectory.then(|| traj.clone()),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The delay line's memory is bounded by the delay, not by the run length, and
    /// forgetting never drops a node a delayed query reads: a 500 s run whose pulse
    /// starts at 200 s (long after the first nodes were forgotten) keeps fewer than
    /// two batches of nodes and gives the same result, to the bit, as the same run
    /// that keeps every node.
    #[test]
    fn the_delay_line_forgets_what_no_query_reaches() {
        let mut s = crate::sim::reference::calibrated_balanced();
        s.duration_s = 500.0;
        if let crate::Profile::Trapezoid(t) = &mut s.profile {
            t.onset_s = 200.0;
        }
        let mut ws = Workspace::default();
        let forgetting = simulate_in(&mut ws, &s, &RunOptions::default()).unwrap();
        assert!(
            ws.history.nodes().len() < 2 * crate::sim::history::FORGET_BATCH,
            "{} nodes kept",
            ws.history.nodes().len()
        );
        let mut all = Workspace::default();
        all.history.keep_all = true;
        let kept = simulate_in(&mut all, &s, &RunOptions::default()).unwrap();
        assert!(all.history.nodes().len() > 100_000);
        assert_eq!(forgetting, kept);
        assert!(
            forgetting.peaks.theta_rad.max.value > 1e-3,
            "the pulse moved the body"
        );
    }
}
