//! Running a planar scenario: the sagittal engine's method and stopping rules
//! (`crate::sim::simulation`) on the two-angle problem
//! ([`crate::sim::planar_equations`]).
//!
//! The same RK4 step ([`rk4_step`], with φ, φ̇ and both controllers' internal
//! states in its internal state), the same step schedule, a delay line per plane,
//! the same crossing locator on the step's cubic Hermite dense output for every
//! criterion, the 90° fall and the unloading. A sagittal scenario never comes here
//! ([`Scenario::is_planar`]); with zero lateral input and facing forward this
//! engine gives the sagittal engine's results (tested), only slower.

use crate::model::criteria::{Criterion, Direction, ALL_CRITERIA};
use crate::model::profile::Side;
use crate::model::scenario::Scenario;
use crate::sim::error::SimulationError;
use crate::sim::events::{crossing, pair_crossing};
use crate::sim::history::{History, Node};
use crate::sim::integrator::rk4_step;
use crate::sim::outcome::{CriterionResult, Crossing, EndReason, Outcome, Range, SimulationResult};
use crate::sim::planar_equations::{PlanarInner, PlanarModel, PlanarObservation, PHI, PHI_RATE};
use crate::sim::recorder::PeakTracker;
use crate::sim::simulation::{
    flush, RunHooks, RunOptions, Schedule, Step, StopRule, Workspace, CANCEL_CHECK_STEPS,
};
use std::sync::atomic::Ordering;

/// The state at a step end.
#[derive(Debug, Clone, Copy)]
struct State {
    t: f64,
    theta: f64,
    omega: f64,
    x: PlanarInner,
    obs: PlanarObservation,
}

/// One step's dense output (the sagittal engine's, with the planar internal state).
type Dense = Step<8>;

/// The frontal delay line's node for φ at `t`.
fn frontal_node(t: f64, x: &PlanarInner, phi_accel: f64) -> Node {
    Node {
        t,
        theta: x[PHI],
        omega: x[PHI_RATE],
        alpha_left: phi_accel,
        alpha_right: phi_accel,
        inv_h: 0.0,
    }
}

/// The enabled criteria's signals and first crossings.
struct Watch<'c> {
    enabled: &'c [Criterion],
    signals: [(f64, f64); ALL_CRITERIA.len()],
    crossings: [Option<Crossing>; ALL_CRITERIA.len()],
    foot_off: Option<(f64, Criterion, Direction)>,
    crossed: usize,
}

impl Watch<'_> {
    fn fire(&mut self, c: Criterion, t: f64, d: Direction) {
        self.crossings[c.index()] = Some(Crossing {
            time_s: t,
            direction: d,
        });
        self.crossed += 1;
        if self.foot_off.is_none_or(|f| t < f.0) {
            self.foot_off = Some((t, c, d));
        }
    }

    /// Takes the signals at `t` (the start, or a breakpoint's right limit); a
    /// signal already at or past zero fires at `t`.
    fn restart_at(&mut self, m: &PlanarModel, t: f64, theta: f64, o: &PlanarObservation) {
        for (k, &c) in self.enabled.iter().enumerate() {
            let g = m.signals(c, theta, o);
            self.signals[k] = g;
            if self.crossings[c.index()].is_none() {
                if let Some((_, d)) = pair_crossing(c.directions(), t, g, t, g, |_| g) {
                    self.fire(c, t, d);
                }
            }
        }
    }

    /// The crossings inside the step `d`, whose right end is `end`.
    fn step(
        &mut self,
        m: &PlanarModel,
        d: &Dense,
        end: &PlanarObservation,
        hs: &mut History,
        hf: &mut History,
    ) {
        let (t0, t1) = (d.start.t, d.end.t);
        for (k, &c) in self.enabled.iter().enumerate() {
            let g1 = m.signals(c, d.end.theta, end);
            let g0 = std::mem::replace(&mut self.signals[k], g1);
            if self.crossings[c.index()].is_some() || (g1.0 < 0.0 && g1.1 < 0.0) {
                continue;
            }
            let hit = pair_crossing(c.directions(), t0, g0, t1, g1, |tau| {
                let (th, om, x) = d.state_at(tau);
                let o = m.observe(tau, Side::Right, th, om, &x, (&mut *hs, &mut *hf));
                m.signals(c, th, &o)
            });
            if let Some((tc, dir)) = hit {
                self.fire(c, tc, dir);
            }
        }
    }

    fn stop(&self, rule: StopRule) -> Option<EndReason> {
        if self.foot_off.is_some() && rule == StopRule::FootOff {
            Some(EndReason::FootOff)
        } else if !self.enabled.is_empty() && self.crossed == self.enabled.len() {
            Some(EndReason::AllCriteria)
        } else {
            None
        }
    }
}

/// The extremes: the sagittal ones and φ and the lateral centre of pressure.
struct Peaks {
    sagittal: PeakTracker,
    phi_rad: Range,
    cop_lateral_m: Range,
}

impl Peaks {
    fn new(t: f64, theta: f64, x: &PlanarInner, o: &PlanarObservation) -> Peaks {
        Peaks {
            sagittal: PeakTracker::new(t, theta, &o.sagittal),
            phi_rad: Range::at(x[PHI], t),
            cop_lateral_m: Range::at(o.cop_lateral_m(), t),
        }
    }

    fn include(&mut self, t: f64, theta: f64, x: &PlanarInner, o: &PlanarObservation) {
        self.sagittal.include(t, theta, &o.sagittal);
        self.phi_rad.include(x[PHI], t);
        self.cop_lateral_m.include(o.cop_lateral_m(), t);
    }
}

/// Runs a validated planar scenario (see the module docs).
pub(crate) fn simulate_planar(
    ws: &mut Workspace,
    s: &Scenario,
    options: &RunOptions,
    hooks: RunHooks,
) -> Result<SimulationResult, SimulationError> {
    let m = PlanarModel::new(s);
    let Workspace {
        history: hs,
        frontal_history: hf,
        trajectory,
        breakpoints,
        ..
    } = ws;
    let corners = m.breakpoints_into(s, breakpoints);
    let buffers = std::mem::take(breakpoints);
    // The test setting stays in the workspace if the run returns early (the
    // buffers come back only at the end).
    breakpoints.right_limit_everywhere = buffers.right_limit_everywhere;
    let mut schedule = Schedule::new(buffers, corners, s);
    let keep = options.record_trajectory;
    trajectory.clear();
    let mut sink = hooks.rows;
    let record = keep || sink.is_some();
    let mut push_row = |t: f64, st: &State, traj: &mut crate::sim::Trajectory| {
        if !record {
            return std::ops::ControlFlow::Continue(());
        }
        let row = m.trajectory_row(t, st.theta, st.omega, &st.x, &st.obs);
        if keep {
            traj.push(row);
        }
        match sink.as_deref_mut() {
            Some(k) => k.row(&row),
            None => std::ops::ControlFlow::Continue(()),
        }
    };
    let stopped = |t| Err(SimulationError::Cancelled { time_s: t });
    let cancelled = || hooks.cancel.is_some_and(|c| c.load(Ordering::Relaxed));
    if cancelled() {
        return stopped(0.0);
    }
    // The start.
    let (theta, omega) = (s.initial.theta_rad, s.initial.omega_radps);
    let x = m.initial_inner(s);
    hs.clear();
    hf.clear();
    hs.push(Node {
        t: 0.0,
        theta,
        omega,
        alpha_left: 0.0,
        alpha_right: 0.0,
        inv_h: 0.0,
    });
    hf.push(frontal_node(0.0, &x, 0.0));
    let obs = m.observe(0.0, Side::Right, theta, omega, &x, (&mut *hs, &mut *hf));
    *hs.last_mut() = Node {
        alpha_left: obs.sagittal.alpha_radps2,
        alpha_right: obs.sagittal.alpha_radps2,
        ..*hs.last_mut()
    };
    *hf.last_mut() = frontal_node(0.0, &x, obs.phi_accel_radps2);
    let mut now = State {
        t: 0.0,
        theta,
        omega,
        x,
        obs,
    };
    if push_row(0.0, &now, trajectory).is_break() {
        return stopped(0.0);
    }
    let enabled = &s.criteria.enabled[..];
    let mut watch = Watch {
        enabled,
        signals: [(0.0, 0.0); ALL_CRITERIA.len()],
        crossings: [None; ALL_CRITERIA.len()],
        foot_off: None,
        crossed: 0,
    };
    watch.restart_at(&m, 0.0, now.theta, &now.obs);
    let mut peaks = Peaks::new(0.0, now.theta, &now.x, &now.obs);
    let (mut reason, mut fell) = (EndReason::Duration, None);
    let max_delay_s = s.controller.delay_s().max(s.frontal.delay_s());
    let mut steps = 0u64;
    while now.t < s.duration_s {
        if let Some(r) = watch.stop(options.stop) {
            reason = r;
            break;
        }
        if steps.is_multiple_of(CANCEL_CHECK_STEPS) && cancelled() {
            return stopped(now.t);
        }
        steps += 1;
        let (t1, at_breakpoint) = schedule.next();
        let start = *hs
            .nodes()
            .last()
            .expect("the delay line starts with the initial state");
        let (t0, x0, dx0) = (now.t, now.x, now.obs.rate);
        let (th1, om1, x1) = rk4_step(
            t0,
            t1,
            (now.theta, now.omega),
            x0,
            (now.obs.sagittal.alpha_radps2, dx0),
            |tt, side, th, om, xx| m.stage(tt, side, th, om, xx, (&mut *hs, &mut *hf)),
        );
        let (th1, om1, x1) = (flush(th1), flush(om1), x1.map(flush));
        let o1 = m.observe(t1, Side::Left, th1, om1, &x1, (&mut *hs, &mut *hf));
        now = State {
            t: t1,
            theta: th1,
            omega: om1,
            x: x1,
            obs: o1,
        };
        let end = Node {
            t: t1,
            theta: th1,
            omega: om1,
            alpha_left: o1.sagittal.alpha_radps2,
            alpha_right: o1.sagittal.alpha_radps2,
            inv_h: 0.0,
        };
        hs.push(end);
        hf.push(frontal_node(t1, &x1, o1.phi_accel_radps2));
        hs.forget_before(t0 - max_delay_s);
        hf.forget_before(t0 - max_delay_s);
        if !sane(&now) {
            return Err(SimulationError::NonFinite {
                time_s: now.t,
                theta_rad: now.theta,
                omega_radps: now.omega,
            });
        }
        let dense = Dense {
            start,
            end,
            x0,
            dx0,
            x1,
            dx1: o1.rate,
        };
        let balanced = watch.foot_off.is_none();
        watch.step(&m, &dense, &now.obs, hs, hf);
        match watch.foot_off {
            Some((tc, _, _)) if balanced => {
                let (th, om, x) = dense.state_at(tc);
                let o = m.observe(tc, Side::Right, th, om, &x, (&mut *hs, &mut *hf));
                peaks.include(tc, th, &x, &o);
            }
            None => peaks.include(t1, now.theta, &now.x, &now.obs),
            Some(_) => {}
        }
        if at_breakpoint {
            let o = m.observe(
                t1,
                Side::Right,
                now.theta,
                now.omega,
                &now.x,
                (&mut *hs, &mut *hf),
            );
            hs.last_mut().alpha_right = o.sagittal.alpha_radps2;
            hf.last_mut().alpha_right = o.phi_accel_radps2;
            let was_balanced = watch.foot_off.is_none();
            watch.restart_at(&m, t1, now.theta, &o);
            if was_balanced {
                peaks.include(t1, now.theta, &now.x, &o);
            }
            now.obs = o;
        }
        if push_row(t1, &now, trajectory).is_break() {
            return stopped(t1);
        }
        if let Some((r, t)) = fall(&m, &dense, &now, hs, hf) {
            (reason, fell) = (r, Some(t));
            break;
        }
    }
    // The breakpoint buffer back into the workspace, for the next run.
    *breakpoints = schedule.take_buffers();
    Ok(finish(
        &m,
        enabled,
        &watch,
        peaks,
        reason,
        &now,
        fell,
        keep.then(|| trajectory.clone()),
    ))
}

/// Finite state and torques, |θ| and |φ| at most 180°.
fn sane(st: &State) -> bool {
    let o = &st.obs;
    (st.theta.abs() <= std::f64::consts::PI)
        & (st.x[PHI].abs() <= std::f64::consts::PI)
        & st.omega.is_finite()
        & st.x.iter().all(|v| v.is_finite())
        & o.sagittal.demand_nm.is_finite()
        & o.sagittal.fz_n.is_finite()
        & o.moment_x_nm.is_finite()
}

/// Whether the run ends in this step: the body reached 90° in either plane
/// (`Fell`, with the direction), or the feet unloaded (`Unloaded`), located inside
/// the step.
fn fall(
    m: &PlanarModel,
    d: &Dense,
    now: &State,
    hs: &mut History,
    hf: &mut History,
) -> Option<(EndReason, (f64, Direction))> {
    let half_pi = std::f64::consts::FRAC_PI_2;
    // The tilt of the body from the vertical: cos = cos θ·cos φ.
    let tilt = |th: f64, x: &PlanarInner| (th.cos() * x[PHI].cos()).acos();
    // Short of 1.5 rad in both planes the tilt is short of 90° by far (cos θ·cos φ
    // > 0.07² = 0.005): the test without its three libm calls (5 % of a
    // population scan's instructions).
    let upright = now.theta.abs() < 1.5 && now.x[PHI].abs() < 1.5;
    let tilted = (!upright).then(|| tilt(now.theta, &now.x));
    if let Some(tilt1) = tilted.filter(|&t| t >= half_pi) {
        let g0 = tilt(d.start.theta, &d.x0) - half_pi;
        let t = crossing(d.start.t, g0, d.end.t, tilt1 - half_pi, |tau| {
            let (th, _, x) = d.state_at(tau);
            tilt(th, &x) - half_pi
        })?;
        let (th, _, x) = d.state_at(t);
        let dir = if th.abs() >= x[PHI].abs() {
            if th >= 0.0 {
                Direction::Forward
            } else {
                Direction::Backward
            }
        } else if x[PHI] >= 0.0 {
            Direction::Left
        } else {
            Direction::Right
        };
        return Some((EndReason::Fell, (t, dir)));
    }
    if now.obs.sagittal.fz_n <= 0.0 {
        let mut unloading = |tau: f64| {
            let (th, om, x) = d.state_at(tau);
            -m.observe(tau, Side::Right, th, om, &x, (&mut *hs, &mut *hf))
                .sagittal
                .fz_n
        };
        let g0 = unloading(d.start.t);
        let t = crossing(d.start.t, g0, d.end.t, -now.obs.sagittal.fz_n, unloading)?;
        let dir = if now.theta >= 0.0 {
            Direction::Forward
        } else {
            Direction::Backward
        };
        return Some((EndReason::Unloaded, (t, dir)));
    }
    None
}

/// The result: as the sagittal engine's, with the frontal peaks and criteria.
#[allow(clippy::too_many_arguments)]
fn finish(
    m: &PlanarModel,
    enabled: &[Criterion],
    watch: &Watch,
    peaks: Peaks,
    reason: EndReason,
    now: &State,
    fell: Option<(f64, Direction)>,
    trajectory: Option<crate::sim::Trajectory>,
) -> SimulationResult {
    let mut p = peaks.sagittal.peaks;
    p.phi_rad = Some(peaks.phi_rad);
    p.cop_lateral_m = Some(peaks.cop_lateral_m);
    let criteria = ALL_CRITERIA
        .iter()
        .filter(|c| enabled.contains(c))
        .map(|&c| {
            let (usage_forward, usage_backward) = m.usage(c, &p);
            CriterionResult {
                criterion: c,
                crossing: watch.crossings[c.index()],
                usage_forward,
                usage_backward,
            }
        })
        .collect();
    let outcome = match (watch.foot_off, fell) {
        (Some((time_s, criterion, direction)), _) => Outcome::LostBalance {
            time_s,
            criterion,
            direction,
        },
        (None, Some((time_s, direction))) => Outcome::Fell { time_s, direction },
        (None, None) => Outcome::Balanced,
    };
    SimulationResult {
        outcome,
        criteria,
        peaks: p,
        end_s: now.t,
        end_reason: reason,
        trajectory,
    }
}
