//! The lanes' bookkeeping between steps, lane-wise: the criteria's signals held at
//! the last step's end, which criteria can still fire, the peaks; and the test
//! whether a step needs the scalar bookkeeping ([`crate::sim::simulation::Run::after_step`])
//! at all.
//!
//! Most steps are *quiet*: the state is sane, no signal of a criterion still to fire
//! reached zero, the step does not end on a breakpoint where the model's right limit
//! may differ from its left one (`Consts::right_limit_is_left`: at one where it cannot,
//! `Run::after_step` only redoes the quiet bookkeeping on the same values), the body is
//! short of 90° with the feet loaded, and it is not the run's first step (where the
//! quiet start may be skipped). For such a step `Run::after_step` would only store the
//! criteria's signals at the step's end ([`crate::sim::events::Watch::step`]) and widen
//! the peaks ([`crate::sim::recorder::PeakTracker::include`]); [`Book::quiet`] does
//! exactly that for every lane at once, with the same expressions and compares. Every
//! other step runs the scalar `after_step` for its lane only.
//!
//! The invariant: while a run is in a lane, the lane's copy here of its held
//! signals and peaks is the authoritative one and the run's own (`Run::watch`,
//! `Run::peaks`) may be stale. [`Book::store`] writes the lane's copy into the run
//! before any scalar code reads it (a non-quiet step's `after_step`, the result);
//! [`Book::load`] takes the run's state back after scalar code changed it (a new
//! run, a non-quiet step).

use crate::model::criteria::Criterion;
use crate::model::scenario::Scenario;
use crate::sim::lanes::kernel::Now;
use crate::sim::lanes::mask::{mask, select};
use crate::sim::outcome::{Extremum, Range};
use crate::sim::simulation::Run;

/// The criteria with signals in the sagittal plane, in [`Criterion::index`] order
/// (the frontal ones, `unload` and `edge`, are never among a sagittal run's).
const SIGNALLED: usize = 4;

/// The peaks' quantities, in the order of [`Book::peak`]: θ, the ankle torque, the
/// torque demand, the CoP, the XCoM.
const PEAKS: usize = 5;

/// One range per lane: `[min, max]`, each `[value, time]`.
type Ranges<const N: usize> = [[[f64; N]; 2]; 2];

/// The lanes' bookkeeping (see the module's documentation).
#[derive(Debug, Clone)]
pub struct Book<const N: usize> {
    /// The criteria's limits, as `Model::signals` reads them: the angle limits,
    /// the toe and heel distances, the strength limits.
    forward_limit: [f64; N],
    backward_limit: [f64; N],
    toe: [f64; N],
    heel: [f64; N],
    plantar: [f64; N],
    dorsi: [f64; N],
    /// Criterion `c` (by index) can still fire in the lane, enabled and not
    /// crossed: a [`mask`].
    pending: [[u64; N]; SIGNALLED],
    /// The (forward, backward) signals of criterion `c` at the lane's last step end.
    held: [[[f64; N]; 2]; SIGNALLED],
    /// The peaks still widen (no foot-off yet): a [`mask`].
    tracking: [u64; N],
    /// The lane's next step is its run's first: a [`mask`].
    first: [u64; N],
    /// The peaks so far.
    peak: [Ranges<N>; PEAKS],
}

impl<const N: usize> Default for Book<N> {
    fn default() -> Self {
        Book {
            forward_limit: [1.0; N],
            backward_limit: [1.0; N],
            toe: [1.0; N],
            heel: [1.0; N],
            plantar: [1.0; N],
            dorsi: [1.0; N],
            pending: [[0; N]; SIGNALLED],
            held: [[[0.0; N]; 2]; SIGNALLED],
            tracking: [0; N],
            first: [0; N],
            peak: [[[[0.0; N]; 2]; 2]; PEAKS],
        }
    }
}

impl<const N: usize> Book<N> {
    /// Lane `l` takes a new run of `s`, about to take its first step.
    pub fn start(&mut self, l: usize, s: &Scenario, run: &Run) {
        let (c, a) = (&s.criteria, &s.ankle);
        self.forward_limit[l] = c.forward_limit_rad;
        self.backward_limit[l] = c.backward_limit_rad;
        self.toe[l] = a.toe_m;
        self.heel[l] = a.heel_m;
        self.plantar[l] = run.model.plant.max_plantar_nm;
        self.dorsi[l] = run.model.plant.max_dorsi_nm;
        self.load(l, run);
        self.first[l] = mask(true);
    }

    /// Lane `l` takes its run's held signals, pending criteria and peaks (after
    /// scalar code changed them).
    pub fn load(&mut self, l: usize, run: &Run) {
        let pending = run.watch.pending();
        // (The first `SIGNALLED` criteria: `zip` stops there.)
        for (p, &c) in self.pending.iter_mut().zip(&pending) {
            p[l] = mask(c);
        }
        for (c, g) in run.watch.held() {
            if c.index() < SIGNALLED {
                (self.held[c.index()][0][l], self.held[c.index()][1][l]) = g;
            }
        }
        self.tracking[l] = mask(run.watch.foot_off().is_none());
        self.first[l] = mask(false);
        let p = &run.peaks.peaks;
        let ranges = [
            &p.theta_rad,
            &p.ankle_torque_nm,
            &p.torque_demand_nm,
            &p.cop_m,
            &p.xcom_m,
        ];
        for (q, r) in ranges.into_iter().enumerate() {
            for (e, x) in [r.min, r.max].into_iter().enumerate() {
                self.peak[q][e][0][l] = x.value;
                self.peak[q][e][1][l] = x.time_s;
            }
        }
    }

    /// Lane `l`'s held signals and peaks into its run (before scalar code reads
    /// them).
    pub fn store(&self, l: usize, run: &mut Run) {
        let held = &self.held;
        run.watch.hold(|c: Criterion| match c.index() {
            i if i < SIGNALLED => (held[i][0][l], held[i][1][l]),
            // `Model::signals` of a frontal criterion: never fires.
            _ => (-1.0, -1.0),
        });
        let range = |q: usize| {
            let e = |i: usize| Extremum {
                value: self.peak[q][i][0][l],
                time_s: self.peak[q][i][1][l],
            };
            Range {
                min: e(0),
                max: e(1),
            }
        };
        let p = &mut run.peaks.peaks;
        p.theta_rad = range(0);
        p.ankle_torque_nm = range(1);
        p.torque_demand_nm = range(2);
        p.cop_m = range(3);
        p.xcom_m = range(4);
    }

    /// Which lanes' steps, ending at `t1` (on a breakpoint that needs its right limit
    /// where `right_limit`) in `end`, are quiet (see the module's documentation); for
    /// those, the bookkeeping `Run::after_step` would do: the signals at the step's end
    /// held, the peaks widened. The other lanes' copies stay as they were at the step's
    /// start, for their scalar `after_step`.
    #[inline(always)]
    #[allow(clippy::needless_range_loop)] // (lane loops; the iterator form compiled worse)
    pub fn quiet(&mut self, t1: &[f64; N], right_limit: &[bool; N], end: &Now<N>) -> [bool; N] {
        let o = &end.obs;
        let half_pi = std::f64::consts::FRAC_PI_2;
        // Lane masks as all-ones or zero words, selects as bit operations: the
        // compiler keeps these in vector registers (with `bool`s and `if`s it
        // made a branch per lane and quantity).
        let mut quiet = [0u64; N];
        let mut g = [[[0.0; N]; 2]; SIGNALLED];
        for l in 0..N {
            let theta = end.theta[l];
            // `Model::signals`, criterion by criterion (`ALL_CRITERIA` order).
            let (muscle, fz, xcom, demand) = (o.muscle[l], o.fz[l], o.xcom[l], o.demand[l]);
            let (toe, heel) = (self.toe[l], self.heel[l]);
            let signals = [
                (
                    theta - self.forward_limit[l],
                    -theta - self.backward_limit[l],
                ),
                (muscle - fz * toe, -muscle - fz * heel),
                (xcom - toe, -xcom - heel),
                (demand - self.plantar[l], -demand - self.dorsi[l]),
            ];
            // `Watch::step`'s test: a signal of a criterion still to fire at or
            // past zero.
            let mut fired = 0u64;
            for (c, s) in signals.into_iter().enumerate() {
                fired |= mask((s.0 >= 0.0) | (s.1 >= 0.0)) & self.pending[c][l];
                (g[c][0][l], g[c][1][l]) = s;
            }
            // `State::sane`.
            let x = &end.inner;
            let sane = (theta.abs() <= std::f64::consts::PI)
                & end.omega[l].is_finite()
                & x[0][l].is_finite()
                & x[1][l].is_finite()
                & x[2][l].is_finite()
                & demand.is_finite()
                & fz.is_finite()
                & xcom.is_finite();
            // `fall`'s tests (a NaN fails `fz > 0` too: scalar code decides).
            let standing = (theta.abs() < half_pi) & (fz > 0.0);
            quiet[l] = mask(sane & standing & !right_limit[l]) & !fired & !self.first[l];
        }
        for c in 0..SIGNALLED {
            for d in 0..2 {
                for l in 0..N {
                    self.held[c][d][l] = select(quiet[l], g[c][d][l], self.held[c][d][l]);
                }
            }
        }
        // `PeakTracker::include`, at the step's end.
        let mut widen = [0u64; N];
        let mut cop = [0.0; N];
        for l in 0..N {
            widen[l] = quiet[l] & self.tracking[l];
            cop[l] = o.ankle[l] / o.fz[l];
        }
        let values = [&end.theta, &o.ankle, &o.demand, &cop, &o.xcom];
        for (q, v) in values.into_iter().enumerate() {
            let [[min, min_t], [max, max_t]] = &mut self.peak[q];
            for l in 0..N {
                let (v, t) = (v[l], t1[l]);
                let lower = widen[l] & mask(v < min[l]);
                let higher = widen[l] & mask(v > max[l]);
                min[l] = select(lower, v, min[l]);
                min_t[l] = select(lower, t, min_t[l]);
                max[l] = select(higher, v, max[l]);
                max_t[l] = select(higher, t, max_t[l]);
            }
        }
        quiet.map(|m| m != 0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::criteria::ALL_CRITERIA;

    /// The frontal criteria come after the sagittal ones, so the first
    /// [`SIGNALLED`] indices are the criteria with signals here.
    #[test]
    fn the_signalled_criteria_come_first() {
        for c in ALL_CRITERIA {
            assert_eq!(c.index() < SIGNALLED, !c.is_frontal(), "{c:?}");
        }
    }
}
