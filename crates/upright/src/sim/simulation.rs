//! Running a scenario: the stepping core. The pieces are kept apart, in the manner
//! of diffsol and argmin (problem, method and stopping rule):
//!
//! - the problem: `Model` (`crate::sim::equations`, the controller's law in
//!   [`crate::model::controller::Controller::active_torque`], the equation of motion in
//!   [`crate::sim::dynamics`]);
//! - the method: [`rk4_step`] ([`crate::sim::integrator`]), on a step schedule that
//!   ends steps on every breakpoint, with the delay line [`History`];
//! - events: one locator for every criterion and the fall check (`crate::sim::events`);
//! - what is recorded: peaks, trajectory rows, the result (`crate::sim::recorder`);
//! - stopping: the [`StopRule`], the criteria, `duration_s`, a fall, and from
//!   outside the cancellation flag or the trajectory sink ([`RunHooks`]).
//!
//! Losing balance is an [`crate::Outcome`], not an error.

use crate::model::controller::Inner;
use crate::model::profile::Side;
use crate::model::scenario::Scenario;
use crate::sim::breakpoints::{Breakpoints, Corners, Merge};
use crate::sim::equations::{merge_tolerance_s, Model, Observation};
use crate::sim::error::SimulationError;
use crate::sim::events::{fall, Watch};
use crate::sim::history::{self, History, Node};
use crate::sim::integrator::rk4_step;
use crate::sim::outcome::{EndReason, SimulationResult};
use crate::sim::real::Real;
use crate::sim::recorder::{finish, End, PeakTracker, Rows};
use crate::sim::trajectory::{Trajectory, TrajectorySink};
use std::sync::atomic::{AtomicBool, Ordering};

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

/// What a run is connected to while it goes ([`simulate_with`]): a flag that
/// stops it, and a sink its trajectory rows stream to. The default: neither.
#[derive(Default)]
pub struct RunHooks<'a> {
    /// Raised (by another thread, a signal handler's helper, …), it stops the run
    /// within [`CANCEL_CHECK_STEPS`] steps with [`SimulationError::Cancelled`]. A run
    /// started with it raised stops before its first step.
    pub cancel: Option<&'a AtomicBool>,
    /// Every trajectory row, as it is computed (besides the in-memory copy of
    /// [`RunOptions::record_trajectory`]).
    pub rows: Option<&'a mut dyn TrajectorySink>,
}

/// The cancellation flag is read once every this many steps (a few hundred µs of
/// computing; reading it every step would cost more than it saves).
pub const CANCEL_CHECK_STEPS: u64 = 1024;

/// Reusable buffers, so that sweeps allocate once per thread.
#[derive(Debug, Default, Clone)]
pub struct Workspace {
    pub(crate) history: History,
    /// The frontal plane's delay line (planar runs).
    pub(crate) frontal_history: History,
    pub(crate) trajectory: Trajectory,
    /// The step schedule's breakpoints.
    pub(crate) breakpoints: Breakpoints,
    /// Step through a quiet start instead of skipping it (for tests that compare).
    pub(crate) step_quiet_start: bool,
    /// How many steps the last run skipped in its quiet start (for tests).
    pub(crate) skipped_steps: u64,
}

/// Runs a scenario with fresh buffers. See [`simulate_in`].
pub fn simulate(
    scenario: &Scenario,
    options: &RunOptions,
) -> Result<SimulationResult, SimulationError> {
    simulate_in(&mut Workspace::default(), scenario, options)
}

/// Runs a scenario, reusing `ws`'s buffers. See [`simulate_with`].
pub fn simulate_in(
    ws: &mut Workspace,
    s: &Scenario,
    options: &RunOptions,
) -> Result<SimulationResult, SimulationError> {
    simulate_with(ws, s, options, RunHooks::default())
}

/// The state at a step end: time, θ, ω, the controller's internal state, and the
/// model there (its right limit, for the next step).
#[derive(Debug, Clone, Copy)]
pub(crate) struct State {
    pub(crate) t: f64,
    pub(crate) theta: f64,
    pub(crate) omega: f64,
    pub(crate) inner: Inner,
    pub(crate) obs: Observation,
}

/// Runs a scenario, reusing `ws`'s buffers, connected to `hooks`.
///
/// The scenario is validated first. The step is `time_step_s`, shortened so that
/// every breakpoint (profile corners and jumps, controller onset and their delayed
/// copies) falls on a step end. After each step every enabled criterion's signals
/// are checked; a sign change is located inside the step on the Hermite dense
/// output to [`CROSSING_TOLERANCE_S`](crate::sim::CROSSING_TOLERANCE_S). Memory does not grow with the run: the delay
/// line forgets what no delayed query reaches, and rows go to the sink (only
/// [`RunOptions::record_trajectory`] keeps them all).
pub fn simulate_with(
    ws: &mut Workspace,
    s: &Scenario,
    options: &RunOptions,
    hooks: RunHooks,
) -> Result<SimulationResult, SimulationError> {
    s.validate()?;
    if s.is_planar() {
        return crate::sim::planar_simulation::simulate_planar(ws, s, options, hooks);
    }
    let Workspace {
        history,
        frontal_history: _,
        trajectory,
        breakpoints,
        step_quiet_start,
        skipped_steps,
    } = ws;
    let rows = Rows::new(
        options.record_trajectory.then_some(&mut *trajectory),
        hooks.rows,
    );
    let buffers = (std::mem::take(history), std::mem::take(breakpoints));
    let mut run = Run::new(
        s,
        options.stop,
        buffers,
        rows,
        hooks.cancel,
        *step_quiet_start,
    );
    let status = run.begin().and_then(|()| {
        while let Some(t1) = run.next_step()? {
            let step = run.advance(t1.0);
            if !run.after_step(t1, step)? {
                break;
            }
        }
        Ok(())
    });
    let result = status.map(|()| run.result());
    (*history, *breakpoints) = run.take_buffers();
    *skipped_steps = run.skipped;
    let mut result = result?;
    if options.record_trajectory {
        result.trajectory = Some(trajectory.clone());
    }
    Ok(result)
}

/// A scenario's run in progress: everything the stepping loop keeps between steps,
/// so that a step can be integrated by the scalar engine ([`Run::advance`]) or by
/// the lane engine (`crate::sim::lanes`, many runs' steps side by side, each then
/// handed its step's end by [`Run::commit`]), with the same bookkeeping after it
/// ([`Run::after_step`]: events, breakpoints, rows, the fall, the quiet start).
pub(crate) struct Run<'a, 'k, 's> {
    s: &'a Scenario,
    /// The equations.
    pub(crate) model: Model<'a>,
    /// The delay line.
    pub(crate) history: History,
    schedule: Schedule<'a>,
    rows: Rows<'k, 's>,
    /// The state at the last step's end.
    pub(crate) now: State,
    rest: Option<State>,
    /// The criteria (the lane engine keeps their signals lane-wise between scalar
    /// steps: `crate::sim::lanes::book`).
    pub(crate) watch: Watch<'a>,
    /// The peaks (likewise kept lane-wise in the lane engine).
    pub(crate) peaks: PeakTracker,
    reason: EndReason,
    fell_s: f64,
    steps: u64,
    skipped: u64,
    cancel: Option<&'s AtomicBool>,
}

impl<'a, 'k, 's> Run<'a, 'k, 's> {
    /// Starts a run of the (validated) scenario `s` at t = 0, in the buffers
    /// (delay line, breakpoints) of an earlier run, stopping by `stop`. (Inlined:
    /// the lane engine then builds the 1.8 kB `Run` in its lane; returned from a
    /// call, it was written twice by `memcpy`.)
    #[inline(always)]
    pub(crate) fn new(
        s: &'a Scenario,
        stop: StopRule,
        (mut history, mut breakpoints): (History, Breakpoints),
        rows: Rows<'k, 's>,
        cancel: Option<&'s AtomicBool>,
        step_quiet_start: bool,
    ) -> Run<'a, 'k, 's> {
        let model = Model::new(s);
        let corners = model.breakpoints_into(s, &mut breakpoints);
        let schedule = Schedule::new(breakpoints, corners, s);
        let now = start(&model, s, &mut history);
        let rest = (!step_quiet_start && !history.keep_all && rows.off()).then_some(now);
        let watch = Watch::new(
            s.criteria.sagittal(),
            stop,
            &model,
            now.t,
            now.theta,
            &now.obs,
        );
        let peaks = PeakTracker::new(now.t, now.theta, &now.obs);
        Run {
            s,
            model,
            history,
            schedule,
            rows,
            now,
            rest,
            watch,
            peaks,
            reason: EndReason::Duration,
            fell_s: f64::NAN,
            steps: 0,
            skipped: 0,
            cancel,
        }
    }

    /// Records the first row (a sink may stop the run there).
    pub(crate) fn begin(&mut self) -> Result<(), SimulationError> {
        let now = &self.now;
        if self
            .rows
            .push(&self.model, now.t, now.theta, now.omega, &now.obs)
            .is_break()
        {
            return Err(SimulationError::Cancelled { time_s: now.t });
        }
        Ok(())
    }

    /// The next step's end and whether it is a breakpoint, or `None` once the run
    /// is over (its duration reached, or the criteria's stop rule).
    #[inline]
    pub(crate) fn next_step(&mut self) -> Result<Option<(f64, bool)>, SimulationError> {
        self.next_step_from(self.now.t)
    }

    /// [`Run::next_step`] from a last step end at `t` (the lane engine's copy of
    /// `now.t`, where `Run::now` may be stale).
    #[inline(always)]
    pub(crate) fn next_step_from(
        &mut self,
        t: f64,
    ) -> Result<Option<(f64, bool)>, SimulationError> {
        let before_the_end = t < self.s.duration_s;
        if !before_the_end {
            return Ok(None);
        }
        if let Some(r) = self.watch.stop() {
            self.reason = r;
            return Ok(None);
        }
        let cancelled = || self.cancel.is_some_and(|c| c.load(Ordering::Relaxed));
        if self.steps.is_multiple_of(CANCEL_CHECK_STEPS) && cancelled() {
            return Err(SimulationError::Cancelled { time_s: t });
        }
        self.steps += 1;
        Ok(Some(self.schedule.next()))
    }

    /// Integrates the step to `t1` ([`rk4_step`]) and [`Run::commit`]s its end.
    #[inline(always)]
    pub(crate) fn advance(&mut self, t1: f64) -> Step {
        let (model, history, now) = (&self.model, &mut self.history, &self.now);
        let (th1, om1, x1) = rk4_step(
            now.t,
            t1,
            (now.theta, now.omega),
            now.inner,
            (now.obs.alpha_radps2, now.obs.inner_rate),
            |tt, side, th, om, x| {
                let q = model.torques(tt, side, th, om, x, history);
                (q.alpha_radps2, q.inner_rate)
            },
        );
        let (th1, om1, x1) = (flush(th1), flush(om1), x1.map(flush));
        let obs = model.observe(t1, Side::Left, th1, om1, &x1, history);
        self.commit(t1, th1, om1, x1, obs)
    }

    /// Makes (θ, ω, x) at `t1`, with the model's left limit `obs` there, the state
    /// (flushed already, as [`Run::advance`] does), appends the new node to the
    /// delay line, which then forgets what no later query (back to t − the delay)
    /// reaches, and returns the step's dense output.
    #[inline(always)]
    pub(crate) fn commit(
        &mut self,
        t1: f64,
        th1: f64,
        om1: f64,
        x1: Inner,
        obs: Observation,
    ) -> Step {
        let start = *self
            .history
            .nodes()
            .last()
            .expect("history starts with the initial state");
        let now = &mut self.now;
        let (t0, x0, dx0) = (now.t, now.inner, now.obs.inner_rate);
        now.obs = obs;
        (now.t, now.theta, now.omega, now.inner) = (t1, th1, om1, x1);
        let end = self.push_node(t0, (t1, th1, om1, obs.alpha_radps2), true);
        Step {
            start,
            end,
            x0,
            dx0,
            x1,
            dx1: obs.inner_rate,
        }
    }

    /// The delay line's node at the end of a step from `t0`: (t1, θ, ω, θ̈ there)
    /// appended (returned), and what no later query reaches forgotten. Only that:
    /// [`Run::commit`] also makes it the state; the lane engine, which keeps the
    /// state of a quiet step in its lanes, calls this alone, with `cache_inv_h`
    /// false ([`History::push_with`]: its readings compute 1/h lane-wise anyway).
    #[inline(always)]
    pub(crate) fn push_node(
        &mut self,
        t0: f64,
        (t1, th1, om1, alpha): (f64, f64, f64, f64),
        cache_inv_h: bool,
    ) -> Node {
        let end = Node {
            t: t1,
            theta: th1,
            omega: om1,
            alpha_left: alpha,
            alpha_right: alpha,
            inv_h: 0.0,
        };
        self.history.push_with(end, cache_inv_h);
        // (The delay only when there is something to forget: its `match` was a
        // part of every lane-step.)
        if self.history.may_forget() {
            self.history.forget_before(t0 - self.s.controller.delay_s());
        }
        end
    }

    /// Everything after a step to `t1` (a breakpoint if `at_breakpoint`): the
    /// sanity check, the criteria's crossings in it, the peaks, the right limit at a
    /// breakpoint, the row, the fall and, after the first step, the quiet start's
    /// skip. `Ok(false)` when the run ended in the step (a fall).
    #[inline]
    pub(crate) fn after_step(
        &mut self,
        (t1, at_breakpoint): (f64, bool),
        step: Step,
    ) -> Result<bool, SimulationError> {
        let (model, history, now) = (&self.model, &mut self.history, &mut self.now);
        let (watch, peaks) = (&mut self.watch, &mut self.peaks);
        if !now.sane() {
            return Err(now.non_finite());
        }
        match watch.step(model, &step, &now.obs, history) {
            Some(f) => peaks.include(f.foot_off.time_s, f.theta_rad, &f.observation),
            None if watch.foot_off().is_none() => peaks.include(t1, now.theta, &now.obs),
            None => {}
        }
        if at_breakpoint {
            // The right limit, for the next step and the record.
            let o = model.observe(t1, Side::Right, now.theta, now.omega, &now.inner, history);
            history.last_mut().alpha_right = o.alpha_radps2;
            let was_balanced = watch.foot_off().is_none();
            watch.restart_at(model, t1, now.theta, &o);
            if was_balanced {
                peaks.include(t1, now.theta, &o);
            }
            now.obs = o;
        }
        if self
            .rows
            .push(model, t1, now.theta, now.omega, &now.obs)
            .is_break()
        {
            return Err(SimulationError::Cancelled { time_s: t1 });
        }
        if let Some((r, t)) = fall(model, &step, &now.obs, history) {
            (self.reason, self.fell_s) = (r, t);
            return Ok(false);
        }
        if self.steps == 1 && watch.foot_off().is_none() && watch.stop().is_none() {
            if let Some(rest) = &self.rest {
                let quiet_s = model.time_invariant_until_s(self.s);
                let n = skip_quiet_start(&mut self.schedule, history, rest, now, quiet_s);
                (self.steps, self.skipped) = (self.steps + n, n);
            }
        }
        Ok(true)
    }

    /// The result of the run that ended (without its trajectory).
    pub(crate) fn result(&self) -> SimulationResult {
        let end = End {
            reason: self.reason,
            time_s: self.now.t,
            theta_rad: self.now.theta,
            fell_s: self.fell_s,
        };
        finish(
            &self.model,
            self.s.criteria.sagittal(),
            &self.watch,
            self.peaks,
            end,
            None,
        )
    }

    /// The step schedule's state (the lane engine takes its grid steps lane-wise:
    /// `crate::sim::lanes::clock`).
    pub(crate) fn clock(&self) -> ScheduleState {
        let sc = &self.schedule;
        ScheduleState {
            grid: sc.grid,
            last_s: sc.last_s,
            steps: self.steps,
            upcoming_s: sc.upcoming,
            dt_s: sc.dt,
            duration_s: sc.duration,
            merge_s: sc.merge,
        }
    }

    /// Takes back the part of [`Run::clock`] that a grid step changes.
    pub(crate) fn set_clock(&mut self, c: &ScheduleState) {
        (self.schedule.grid, self.schedule.last_s, self.steps) = (c.grid, c.last_s, c.steps);
    }

    /// The delay line and breakpoints, for the next run, taken out of a run that is
    /// over, which keeps empty ones (in place: a `Run` is 1.8 kB, and moving it out
    /// of a lane was a `memcpy` each time).
    pub(crate) fn take_buffers(&mut self) -> (History, Breakpoints) {
        (
            std::mem::take(&mut self.history),
            self.schedule.take_buffers(),
        )
    }
}

/// A value that has decayed below the smallest normal number, flushed to 0:
/// subnormal arithmetic is 40× slower here, and such a state is at rest to 1e-308
/// rad (docs/model.md, "Numerical method").
#[inline(always)]
pub(crate) fn flush<R: Real>(v: R) -> R {
    R::pick(
        v.abs().less(R::splat(f64::MIN_POSITIVE)),
        #[inline(always)]
        || R::splat(0.0),
        #[inline(always)]
        || v,
    )
}

impl State {
    /// A run stops when |θ| reaches 90°, so one step past 180° (or a non-finite
    /// state or torque) is the integrator failing, not the passenger falling.
    #[inline]
    fn sane(&self) -> bool {
        // `&`, not `&&`: no branch per test (the run rarely fails).
        let (o, x) = (&self.obs, &self.inner);
        (self.theta.abs() <= std::f64::consts::PI)
            & self.omega.is_finite()
            & x[0].is_finite()
            & x[1].is_finite()
            & x[2].is_finite()
            & o.demand_nm.is_finite()
            & o.fz_n.is_finite()
            & o.xcom_m.is_finite()
    }

    /// The error of a state that is not [`State::sane`].
    #[cold]
    fn non_finite(&self) -> SimulationError {
        SimulationError::NonFinite {
            time_s: self.t,
            theta_rad: self.theta,
            omega_radps: self.omega,
        }
    }
}

/// The initial state, pushed as the delay line's first node.
fn start(model: &Model, s: &Scenario, history: &mut History) -> State {
    let (theta, omega) = (s.initial.theta_rad, s.initial.omega_radps);
    history.clear();
    history.push(Node {
        t: 0.0,
        theta,
        omega,
        alpha_left: 0.0,
        alpha_right: 0.0,
        inv_h: 0.0,
    });
    let inner = model.initial_inner();
    let obs = model.observe(0.0, Side::Right, theta, omega, &inner, history);
    let n0 = history.last_mut();
    n0.alpha_left = obs.alpha_radps2;
    n0.alpha_right = obs.alpha_radps2;
    State {
        t: 0.0,
        theta,
        omega,
        inner,
        obs,
    }
}

/// The grid point after `grid` grid steps (a float: exact for any step count), the
/// run's end at the latest \[s\]. [`Schedule`]'s, and the lane engine's
/// (`crate::sim::lanes::clock`).
#[inline(always)]
pub(crate) fn grid_point_s(grid: f64, dt_s: f64, duration_s: f64) -> f64 {
    ((grid + 1.0) * dt_s).min(duration_s)
}

/// The next step's end from the next grid point `t_grid` and the next breakpoint
/// `b`: (the end, whether on the grid, whether on the breakpoint): the breakpoint
/// if it comes more than the merge tolerance before the grid point, the
/// breakpoint in the grid point's place within the tolerance of it, else the
/// grid point. [`Schedule`]'s, and the lane engine's.
#[inline(always)]
pub(crate) fn next_end(t_grid: f64, b: f64, merge_s: f64) -> (f64, bool, bool) {
    if b < t_grid - merge_s {
        (b, false, true)
    } else if b <= t_grid + merge_s {
        (b, true, true)
    } else {
        (t_grid, true, false)
    }
}

/// A run's step schedule as [`Run::clock`] gives it: what [`Run::next_step`] reads
/// on a grid step.
#[derive(Debug, Clone, Copy)]
pub(crate) struct ScheduleState {
    /// The grid steps taken ([`Schedule`]'s `grid`).
    pub grid: usize,
    /// The last step's end \[s\].
    pub last_s: f64,
    /// The run's steps so far (for the cancellation check).
    pub steps: u64,
    /// The next breakpoint (∞: none left) \[s\].
    pub upcoming_s: f64,
    /// The grid's step \[s\].
    pub dt_s: f64,
    /// The run's duration \[s\].
    pub duration_s: f64,
    /// The breakpoints' merge tolerance \[s\].
    pub merge_s: f64,
}

/// The step ends: the uniform grid n·dt, with steps shortened to end exactly on
/// every breakpoint; the grid resumes afterwards (no accumulated rounding).
pub(crate) struct Schedule<'a> {
    breakpoints: Merge<'a>,
    /// The next breakpoint (∞: none left).
    upcoming: f64,
    /// The first of the jumps not yet passed.
    next_jump: usize,
    /// The last step's end: the next step's start \[s\].
    last_s: f64,
    /// The run's feedback delays, sagittal and frontal (∞ for none) \[s\].
    delays_s: [f64; 2],
    grid: usize,
    dt: f64,
    duration: f64,
    merge: f64,
}

impl<'a> Schedule<'a> {
    /// The schedule of `s`, whose breakpoints ([`Model::breakpoints_into`]) are given:
    /// the jumps in `buffers`, and `corners`.
    pub(crate) fn new(buffers: Breakpoints, corners: Corners<'a>, s: &Scenario) -> Schedule<'a> {
        let mut breakpoints = Merge::new(buffers, corners, s);
        let delay = |d: f64| if d > 0.0 { d } else { f64::INFINITY };
        Schedule {
            upcoming: breakpoints.pull(),
            breakpoints,
            next_jump: 0,
            last_s: 0.0,
            delays_s: [delay(s.controller.delay_s()), delay(s.frontal.delay_s())],
            grid: 0,
            dt: s.time_step_s,
            duration: s.duration_s,
            merge: merge_tolerance_s(s.time_step_s),
        }
    }

    /// The breakpoint buffers back, for the next run (empty ones left).
    pub(crate) fn take_buffers(&mut self) -> Breakpoints {
        self.breakpoints.take_buffers()
    }

    /// The next step end, and whether the model is evaluated there again from the
    /// right: the next grid point, or an earlier breakpoint (one within the merge
    /// tolerance of it replaces it); true at a breakpoint where the input may jump,
    /// false at a corner of a sampled profile, where the right limit is the left
    /// one (crate::sim::breakpoints), if the delayed times the end reads, t1 − d,
    /// come before the step's start. (A step of the delay or longer, which a
    /// breakpoint just after a grid point makes of a step equal to the delay,
    /// reads its own end's delayed state beyond the delay line's last node at the
    /// left limit and inside it at the right: the two differ.)
    #[inline]
    pub(crate) fn next(&mut self) -> (f64, bool) {
        let (t1, on_grid, at_bp) = self.peek();
        let t0 = self.last_s;
        self.take(t1, on_grid, at_bp);
        // The model's own expression for the delayed time.
        let reads_the_step = self.delays_s.iter().any(|&d| t1 - d >= t0);
        let right = at_bp && (reads_the_step || self.may_jump_at(t1));
        if at_bp && !right {
            self.breakpoints.count_skipped_right_limit();
        }
        (t1, right)
    }

    /// The next step end, whether it is on the grid and whether on a breakpoint,
    /// without taking it.
    #[inline]
    fn peek(&self) -> (f64, bool, bool) {
        let t_grid = grid_point_s(self.grid as f64, self.dt, self.duration);
        next_end(t_grid, self.upcoming, self.merge)
    }

    /// Takes the step to `t1` that [`Schedule::peek`] gave.
    #[inline]
    fn take(&mut self, t1: f64, on_grid: bool, at_bp: bool) {
        self.last_s = t1;
        if at_bp {
            self.upcoming = self.breakpoints.pull();
        }
        if on_grid {
            self.grid += 1;
        }
    }

    /// Whether breakpoint `b` is within the merge tolerance of a jump (the jumps
    /// are not merged among themselves, so one merged into a nearby breakpoint is
    /// still found).
    #[inline]
    fn may_jump_at(&mut self, b: f64) -> bool {
        let bp = &self.breakpoints;
        if bp.only_jumps() || bp.right_limit_everywhere() {
            return true;
        }
        let jumps = bp.jumps();
        while self.next_jump < jumps.len() && jumps[self.next_jump] < b - self.merge {
            self.next_jump += 1;
        }
        self.next_jump < jumps.len() && jumps[self.next_jump] <= b + self.merge
    }
}

impl State {
    /// Whether `self` is `start` one step later, to the bit, and at rest: θ, ω and
    /// θ̈ are +0 (so every delay-line node is +0 and any delayed reading is +0), and
    /// the internal state and the whole observation are unchanged.
    fn stays_at_rest(&self, start: &State) -> bool {
        let zero = |v: f64| v.to_bits() == 0;
        let same = |a: f64, b: f64| a.to_bits() == b.to_bits();
        let same3 = |a: &Inner, b: &Inner| (0..a.len()).all(|i| same(a[i], b[i]));
        // Every field, by name: a new one does not compile until it is compared.
        let Observation {
            accel_mps2,
            accel_body_mps2,
            passive_nm,
            active_demand_nm,
            demand_nm,
            muscle_nm,
            ankle_nm,
            alpha_radps2,
            fz_n,
            xcom_m,
            inner_rate,
        } = self.obs;
        let b = &start.obs;
        zero(start.theta)
            && zero(start.omega)
            && zero(b.alpha_radps2)
            && zero(self.theta)
            && zero(self.omega)
            && same3(&self.inner, &start.inner)
            && same3(&inner_rate, &b.inner_rate)
            && same(accel_mps2, b.accel_mps2)
            && same(accel_body_mps2, b.accel_body_mps2)
            && same(passive_nm, b.passive_nm)
            && same(active_demand_nm, b.active_demand_nm)
            && same(demand_nm, b.demand_nm)
            && same(muscle_nm, b.muscle_nm)
            && same(ankle_nm, b.ankle_nm)
            && same(alpha_radps2, b.alpha_radps2)
            && same(fz_n, b.fz_n)
            && same(xcom_m, b.xcom_m)
    }
}

impl Schedule<'_> {
    /// Advances the schedule over the steps that end before `until_s` and before the
    /// run's end, without integrating them; returns the last one's end and how many
    /// there were (`None` if none).
    fn skip_until(&mut self, until_s: f64) -> Option<(f64, u64)> {
        let mut last = None;
        let mut n = 0;
        loop {
            // The grid steps up to the next breakpoint in one jump, then one step
            // by `next` (the breakpoint's, or the last ones').
            if let (Some(t), k) = self.skip_grid_until(until_s) {
                (last, n) = (Some(t), n + k);
            }
            let (t1, on_grid, at_bp) = self.peek();
            if !(t1 < until_s && t1 < self.duration) {
                return last.map(|t| (t, n));
            }
            self.take(t1, on_grid, at_bp);
            last = Some(t1);
            n += 1;
        }
    }
}

impl Schedule<'_> {
    /// The first part of [`Schedule::skip_until`] in one jump: the run of grid
    /// steps that [`Schedule::next`] would take next without reaching a
    /// breakpoint (each ending more than the merge tolerance before it), before
    /// `until_s` and the run's end. Exact: whether grid step g qualifies is
    /// monotone in g (every expression in it is), so the steps that qualify are a
    /// prefix, found from an estimate of its length and checked with
    /// [`Schedule::next`]'s own expression at both of its ends. Returns the last
    /// one's end and how many (`None`, 0 when the estimate misses or there are
    /// none; the step-by-step loop after it finds the rest).
    fn skip_grid_until(&mut self, until_s: f64) -> (Option<f64>, u64) {
        let bp = Some(self.upcoming).filter(|b| b.is_finite());
        let t_grid = |g: usize| grid_point_s(g as f64, self.dt, self.duration);
        let quiet = |g: usize| {
            let t = t_grid(g);
            t < until_s && t < self.duration && bp.is_none_or(|b| b > t + self.merge)
        };
        let limit = until_s.min(self.duration).min(bp.unwrap_or(f64::INFINITY));
        // Grid steps g..e (ending before `limit`, about), two short to be safe.
        let estimate = (limit / self.dt).floor() - 3.0;
        if !(estimate >= self.grid as f64 + 1.0 && estimate < 1e15) {
            return (None, 0);
        }
        let mut e = estimate as usize;
        if !quiet(self.grid) || !quiet(e) {
            return (None, 0);
        }
        while quiet(e + 1) {
            e += 1;
        }
        let n = (e + 1 - self.grid) as u64;
        let end = t_grid(e);
        self.grid = e + 1;
        self.last_s = end;
        (Some(end), n)
    }
}

/// The quiet start, skipped: after a first step (nothing fired) that left the state
/// exactly at rest ([`State::stays_at_rest`]), every further step before `quiet_s`
/// ([`Model::time_invariant_until_s`]) would repeat it to the bit, breakpoint steps
/// included: a step's inputs are its start state (the same), its length (which
/// multiplies zero rates only) and delayed readings of +0 nodes (+0), and at a
/// breakpoint the right limit equals the left one. So the schedule jumps to the
/// last such step's end, the state stays, and the delay line gets the node there
/// that the steps would have written (the nodes in between are +0 like their
/// neighbours, so every delayed reading between them is +0 either way). Returns
/// the number of steps skipped.
fn skip_quiet_start(
    schedule: &mut Schedule,
    history: &mut History,
    rest: &State,
    now: &mut State,
    quiet_s: f64,
) -> u64 {
    if !now.stays_at_rest(rest) {
        return 0;
    }
    let Some((t, n)) = schedule.skip_until(quiet_s) else {
        return 0;
    };
    now.t = t;
    history.push(Node {
        t,
        theta: now.theta,
        omega: now.omega,
        alpha_left: now.obs.alpha_radps2,
        alpha_right: now.obs.alpha_radps2,
        inv_h: 0.0,
    });
    n
}

/// One step's dense output: its two ends (as delay-line nodes) and the internal
/// state and its rate at both (`N` values: the sagittal controller's [`Inner`], or
/// the planar run's φ, φ̇ and both controllers' states). Between the ends θ and ω
/// are the delay line's cubic Hermite, and so is the internal state: events are
/// located on it.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Step<const N: usize = 3> {
    /// The left end.
    pub start: Node,
    /// The right end.
    pub end: Node,
    pub(crate) x0: [f64; N],
    pub(crate) dx0: [f64; N],
    pub(crate) x1: [f64; N],
    pub(crate) dx1: [f64; N],
}

impl<const N: usize> Step<N> {
    /// (θ, ω, x) at the left end.
    #[inline]
    pub fn start_state(&self) -> (f64, f64, [f64; N]) {
        (self.start.theta, self.start.omega, self.x0)
    }

    /// (θ, ω, x) at `tau` inside the step, by cubic Hermite.
    #[inline]
    pub fn at(&self, tau: f64) -> (f64, f64, [f64; N]) {
        let (th, om) = history::interpolate(&self.start, &self.end, tau);
        let x = history::hermite_all(
            (self.start.t, self.end.t),
            (&self.x0, &self.dx0),
            (&self.x1, &self.dx1),
            tau,
        );
        (th, om, x)
    }

    /// (θ, ω, x) at `tau`: the left end's own values at or before it (a crossing
    /// found at the step's start), else [`Step::at`].
    #[inline]
    pub fn state_at(&self, tau: f64) -> (f64, f64, [f64; N]) {
        if tau <= self.start.t {
            self.start_state()
        } else {
            self.at(tau)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::controller::{Controller, ReportController};
    use crate::model::passenger::Facing;
    use crate::model::profile::{Profile, Samples, Step, Trapezoid};

    /// A small deterministic generator (no dependency for one test).
    struct Lcg(u64);
    impl Lcg {
        fn u(&mut self) -> f64 {
            self.0 = self
                .0
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (self.0 >> 11) as f64 / (1u64 << 53) as f64
        }
    }

    /// A random valid scenario around the reference cases: every controller kind,
    /// profile kind, onsets at 0 and later (also −0.0 accelerations), delays, steps,
    /// facings, lean-and-release starts, both stop rules.
    fn random_scenario(r: &mut Lcg, i: usize) -> (Scenario, RunOptions) {
        use crate::sim::reference;
        let mut s = match i % 8 {
            0 => reference::delayed_pd_braking(),
            1 => reference::delayed_pd_balanced(),
            2 => reference::calibrated_balanced(),
            3 => reference::clamped_braking(),
            4 => reference::steady_lean().0,
            5 => reference::free_oscillation().0,
            6 => reference::large_oscillation(),
            _ => reference::passive_fall().0,
        };
        if r.u() < 0.85 {
            let onset = if r.u() < 0.2 { 0.0 } else { r.u() * 1.5 };
            let peak = match r.u() {
                u if u < 0.05 => -0.0,
                u if u < 0.8 => -(0.1 + 3.0 * r.u()),
                _ => 0.1 + 3.0 * r.u(),
            };
            s.profile = match r.u() {
                u if u < 0.6 => Profile::Trapezoid(Trapezoid {
                    onset_s: onset,
                    jerk_mps3: 1.0 + 9.0 * r.u(),
                    peak_mps2: peak,
                    hold_s: 2.0 * r.u(),
                }),
                u if u < 0.85 => Profile::Step(Step {
                    onset_s: onset,
                    accel_mps2: peak,
                    duration_s: (r.u() < 0.5).then(|| 0.05 + r.u()),
                }),
                _ => Profile::Samples(Samples {
                    time_s: vec![onset, onset + 0.2, onset + 0.5 + r.u(), onset + 2.0].into(),
                    accel_mps2: vec![if r.u() < 0.5 { 0.0 } else { -0.0 }, 0.0, peak, 0.0].into(),
                }),
            };
        }
        if r.u() < 0.1 {
            s.controller = Controller::Report(ReportController::default());
        } else if r.u() < 0.05 {
            s.controller = Controller::None;
        }
        if let Controller::DelayedPd(pd) = &mut s.controller {
            if r.u() < 0.5 {
                pd.onset_s = if r.u() < 0.3 { 0.0 } else { r.u() };
            }
            if r.u() < 0.3 {
                pd.delay_s = s.time_step_s * (1.0 + 20.0 * r.u());
            }
            if r.u() < 0.2 {
                pd.accel_gain_nms2_per_rad = 5.0 * r.u();
            }
        }
        if r.u() < 0.1 {
            s.initial.theta_rad = 0.02 * (r.u() - 0.5);
        }
        if r.u() < 0.3 {
            s.passenger.facing = Facing::Backward;
        }
        if r.u() < 0.3 {
            s.duration_s = 0.2 + 5.0 * r.u();
        }
        if r.u() < 0.2 {
            s.time_step_s *= 0.2 + 0.8 * r.u();
        }
        let options = RunOptions {
            record_trajectory: false,
            stop: if r.u() < 0.5 {
                StopRule::FootOff
            } else {
                StopRule::AllCriteria
            },
        };
        (s, options)
    }

    /// Skipping the quiet start changes nothing, to the bit: the results of many
    /// random scenarios (their `Debug` form, which tells −0.0 from 0.0) are the same
    /// as those of the same runs stepping through it, and most runs did skip.
    #[test]
    fn skipping_the_quiet_start_is_exact() {
        let mut r = Lcg(20261216);
        let (mut skipping, mut stepping) = (Workspace::default(), Workspace::default());
        stepping.step_quiet_start = true;
        let (mut runs, mut skipped) = (0, 0);
        for i in 0..3000 {
            let (s, options) = random_scenario(&mut r, i);
            if s.validate().is_err() {
                continue;
            }
            let a = simulate_in(&mut skipping, &s, &options);
            let b = simulate_in(&mut stepping, &s, &options);
            assert_eq!(format!("{a:?}"), format!("{b:?}"), "case {i}: {s:?}");
            assert_eq!(stepping.skipped_steps, 0);
            runs += 1;
            skipped += usize::from(skipping.skipped_steps > 0);
        }
        assert!(runs > 2500, "{runs} valid runs");
        assert!(skipped > runs / 3, "{skipped} of {runs} runs skipped");
    }

    /// At a sampled profile's corners (its samples after the first, and their
    /// delayed copies) the model's right limit is its left limit to the bit, so
    /// the schedule does not evaluate it there (`Breakpoints::jumps`): runs that
    /// do evaluate it at every breakpoint give the same results and trajectories,
    /// to the bit, for random noisy logs with every law that reads the input or
    /// its history differently (lean reference filtered and not, acceleration
    /// feedback, activation dynamics, onsets), sagittal and planar (a lateral log
    /// on the same clock or its own, a lateral trapezoid, any facing), with delays
    /// that put the copies on samples, on the step grid and between.
    #[test]
    fn a_sampled_profile_s_corners_need_no_right_limit() {
        use crate::model::human_model::HumanModel;
        let mut r = Lcg(161226);
        let (mut skipping, mut everywhere) = (Workspace::default(), Workspace::default());
        everywhere.breakpoints.right_limit_everywhere = true;
        let options = RunOptions {
            record_trajectory: true,
            stop: StopRule::AllCriteria,
        };
        let (mut runs, mut planar, mut skipped) = (0, 0, 0);
        for i in 0..240 {
            let model = if i % 3 == 0 {
                HumanModel::calibrated()
            } else {
                HumanModel::quiet_stance()
            };
            let mut s = crate::sim::reference::sampled_log(&model);
            // Every sixth log a step equal to the delay, with the samples just
            // after grid points (within the merge tolerance: they replace them and
            // lengthen the step past the delay).
            let step_is_delay = i % 6 == 5;
            let log = |r: &mut Lcg, scale: f64| {
                let (n, dt) = (300, 0.01);
                let t0 = if step_is_delay {
                    0.01 + 0.3 * merge_tolerance_s(0.01)
                } else {
                    0.05 * r.u()
                };
                let t: Vec<f64> = (0..n).map(|k| t0 + k as f64 * dt).collect();
                let a: Vec<f64> = (0..n).map(|_| scale * (r.u() - 0.5)).collect();
                (t, a)
            };
            let scale = 3.0 * r.u();
            let (t, a) = log(&mut r, scale);
            let time_s: crate::model::Series = t.into();
            s.profile = Profile::Samples(Samples {
                time_s: time_s.clone(),
                accel_mps2: a.into(),
            });
            s.duration_s = 3.2;
            if step_is_delay {
                s.time_step_s = 0.01;
            }
            if let Controller::DelayedPd(pd) = &mut s.controller {
                pd.delay_s = match i % 4 {
                    _ if step_is_delay => 0.01,
                    0 => 0.1,   // copies on samples and on the grid
                    1 => 0.105, // on the grid, between samples
                    _ => 0.06 + 0.15 * r.u(),
                };
                if r.u() < 0.4 {
                    pd.lean_weight = 0.8 * r.u();
                    pd.lean_time_constant_s = if r.u() < 0.5 { 0.0 } else { 0.3 * r.u() };
                }
                if r.u() < 0.3 {
                    pd.accel_gain_nms2_per_rad = 5.0 * r.u();
                }
                if r.u() < 0.3 {
                    pd.onset_s = 0.5 * r.u();
                }
            }
            match i % 5 {
                0 | 1 => {}
                2 => {
                    let scale = 2.0 * r.u();
                    let (_, l) = log(&mut r, scale);
                    s.lateral = Some(Profile::Samples(Samples {
                        time_s: time_s.clone(),
                        accel_mps2: l.into(),
                    }));
                }
                3 => {
                    let scale = 2.0 * r.u();
                    let (t, l) = log(&mut r, scale);
                    s.lateral = Some(Profile::Samples(Samples {
                        time_s: t.into(),
                        accel_mps2: l.into(),
                    }));
                }
                _ => {
                    s.lateral = Some(Profile::Trapezoid(Trapezoid {
                        onset_s: 0.3 + r.u(),
                        jerk_mps3: 2.0 + 8.0 * r.u(),
                        peak_mps2: 2.0 * (r.u() - 0.5),
                        hold_s: r.u(),
                    }));
                }
            }
            if r.u() < 0.5 {
                s.passenger.facing = Facing::Degrees(360.0 * r.u() - 180.0);
            }
            if s.validate().is_err() {
                continue;
            }
            let a = simulate_in(&mut skipping, &s, &options);
            let b = simulate_in(&mut everywhere, &s, &options);
            assert_eq!(format!("{a:?}"), format!("{b:?}"), "case {i}: {s:?}");
            assert_eq!(everywhere.breakpoints.skipped_right_limits, 0);
            skipped += usize::from(skipping.breakpoints.skipped_right_limits > 100);
            runs += 1;
            planar += usize::from(s.is_planar());
        }
        assert!(runs > 200, "{runs} runs (each a 300-sample log)");
        assert!(
            skipped > runs / 2,
            "{skipped} of {runs} runs skipped right limits"
        );
        assert!(planar > 100, "{planar} planar runs");
    }

    /// The reference cases that start at rest skip their quiet start up to the
    /// step that reaches the pulse's onset.
    #[test]
    fn the_reference_cases_skip_to_the_onset() {
        let mut ws = Workspace::default();
        let s = crate::sim::reference::delayed_pd_balanced();
        simulate_in(&mut ws, &s, &RunOptions::default()).unwrap();
        // Onset 0.5 s, step 5 ms: steps 2..=99 skipped, the 100th ends on the onset.
        assert_eq!(ws.skipped_steps, 98);
        let traced = RunOptions {
            record_trajectory: true,
            ..RunOptions::default()
        };
        simulate_in(&mut ws, &s, &traced).unwrap();
        assert_eq!(ws.skipped_steps, 0, "a run with rows steps every step");
    }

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
