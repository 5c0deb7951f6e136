//! The lanes' step schedule on grid steps, lane-wise.
//!
//! Most of a run's steps end on the uniform grid, far from a breakpoint, with the run
//! going on: for those, [`Run::next_step`](crate::sim::simulation::Run) only counts the
//! step and moves the grid on. [`Clock::next`] does that for every lane at once, with
//! `Run::next_step_from`'s expressions and the functions `Schedule::peek` calls
//! (`grid_point_s`, `next_end`); a lane whose next step is anything else (the run's
//! first step, a step after scalar bookkeeping, the run's end, a breakpoint, the
//! cancellation check every [`CANCEL_CHECK_STEPS`]) takes it from its run's scalar
//! schedule.
//!
//! The invariant, as for the lanes' state and bookkeeping: while a lane takes grid
//! steps here, its copy of the grid index, the last step's end and the step count
//! is the authoritative one, and the run's may be stale; [`Clock::store`] writes
//! it into the run before scalar code reads it, [`Clock::load`] takes it back.

use crate::sim::lanes::mask::{mask, select};
use crate::sim::simulation::{grid_point_s, next_end, Run, CANCEL_CHECK_STEPS};

/// The lanes' schedules (see the module's documentation).
#[derive(Debug, Clone)]
pub struct Clock<const N: usize> {
    /// The grid steps taken, as a float (exact: far below 2⁵³).
    grid: [f64; N],
    last_s: [f64; N],
    steps: [u64; N],
    upcoming_s: [f64; N],
    dt_s: [f64; N],
    duration_s: [f64; N],
    merge_s: [f64; N],
    /// The lane's next step may be taken here: its last step was quiet (so
    /// nothing fired and the run's stop rule has not changed): a mask.
    grid_ok: [u64; N],
}

impl<const N: usize> Default for Clock<N> {
    fn default() -> Self {
        Clock {
            grid: [0.0; N],
            last_s: [0.0; N],
            steps: [0; N],
            upcoming_s: [f64::INFINITY; N],
            dt_s: [1.0; N],
            duration_s: [0.0; N],
            merge_s: [0.0; N],
            grid_ok: [0; N],
        }
    }
}

/// Every lane count's grid steps go through `u64` step counts; the cancellation
/// check's period is a power of two, so `steps % period` is a mask.
const CANCEL_MASK: u64 = CANCEL_CHECK_STEPS - 1;
const _: () = assert!(CANCEL_CHECK_STEPS.is_power_of_two());

impl<const N: usize> Clock<N> {
    /// Lane `l` takes its run's schedule (after scalar code moved it); its next
    /// step is taken by the run.
    #[inline(always)]
    pub fn load(&mut self, l: usize, run: &Run) {
        let c = run.clock();
        self.grid[l] = c.grid as f64;
        self.last_s[l] = c.last_s;
        self.steps[l] = c.steps;
        self.upcoming_s[l] = c.upcoming_s;
        self.dt_s[l] = c.dt_s;
        self.duration_s[l] = c.duration_s;
        self.merge_s[l] = c.merge_s;
        self.grid_ok[l] = 0;
    }

    /// Lane `l`'s schedule into its run (before scalar code reads it).
    #[inline(always)]
    pub fn store(&self, l: usize, run: &mut Run) {
        let mut c = run.clock();
        (c.grid, c.last_s, c.steps) = (self.grid[l] as usize, self.last_s[l], self.steps[l]);
        run.set_clock(&c);
    }

    /// Lane `l`'s last step was quiet: its next may be a grid step here.
    #[inline(always)]
    pub fn quiet(&mut self, l: usize) {
        self.grid_ok[l] = mask(true);
    }

    /// Lane `l` is empty, or its run's next step is the run's to take.
    #[inline(always)]
    pub fn off(&mut self, l: usize) {
        self.grid_ok[l] = 0;
    }

    /// The lanes whose next step, from their last step ends `t`, is a grid step
    /// (see the module's documentation); those are taken (counted, the grid moved
    /// on) and their ends put in `t1`. The others are untouched.
    #[inline(always)]
    pub fn next(&mut self, t: &[f64; N], t1: &mut [f64; N]) -> [bool; N] {
        let mut take = [0u64; N];
        for l in 0..N {
            // `Run::next_step_from`: before the end, no cancellation check due.
            let before_the_end = t[l] < self.duration_s[l];
            let no_check = self.steps[l] & CANCEL_MASK != 0;
            // `Schedule::peek`: the grid point, with no breakpoint before it or
            // within the merge tolerance of it.
            let t_grid = grid_point_s(self.grid[l], self.dt_s[l], self.duration_s[l]);
            let (_, on_grid, at_bp) = next_end(t_grid, self.upcoming_s[l], self.merge_s[l]);
            let k = mask(before_the_end & no_check & on_grid & !at_bp) & self.grid_ok[l];
            take[l] = k;
            // `Schedule::take` and the count.
            t1[l] = select(k, t_grid, t1[l]);
            self.last_s[l] = select(k, t_grid, self.last_s[l]);
            self.grid[l] = select(k, self.grid[l] + 1.0, self.grid[l]);
            self.steps[l] += k & 1;
        }
        take.map(|k| k != 0)
    }
}
