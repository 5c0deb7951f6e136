//! Events: when a signal that is negative while nothing has happened reaches zero.
//!
//! One locator, [`crossing`], serves every event of a run: each balance criterion's
//! forward and backward signals ([`Watch`]), the body reaching 90° and the feet
//! unloading ([`fall`]). A crossing inside a step is located on the step's cubic
//! Hermite dense output (Chandrupatla's method, [`locate_crossing`]) to a bracket of
//! [`CROSSING_TOLERANCE_S`], not rounded to the step; a signal already at or past
//! zero at an instant (the start, or just after a jump at a breakpoint) fires there.

use crate::model::criteria::{Criterion, Direction, ALL_CRITERIA};
use crate::model::profile::Side;
use crate::sim::equations::{Model, Observation};
use crate::sim::history::History;
use crate::sim::outcome::{Crossing, EndReason};
use crate::sim::simulation::{Step, StopRule};

/// Crossings are located to a bracket narrower than this \[s\].
pub const CROSSING_TOLERANCE_S: f64 = 1e-12;

/// The first time in `[t0, t1]` at which the signal `g` is at or past zero, given
/// its values `g0 = g(t0)` and `g1 = g(t1)`: `t0` if `g0 ≥ 0`, `None` if `g1 < 0`,
/// else located inside by [`locate_crossing`] on `g`, which is evaluated only
/// then. With `t0 = t1` it says whether the signal fires at that instant.
#[inline]
pub fn crossing(t0: f64, g0: f64, t1: f64, g1: f64, g: impl FnMut(f64) -> f64) -> Option<f64> {
    if g1 < 0.0 {
        None
    } else if g0 >= 0.0 {
        Some(t0)
    } else {
        Some(locate_crossing(g, t0, g0, t1, g1, CROSSING_TOLERANCE_S))
    }
}

/// Trials in a row that may leave the bracket wider than half its width before
/// them, after which [`locate_crossing`] bisects (our choice: interpolation narrows
/// the bracket only once its estimate has the crossing, so a guard after three, as
/// session 11's model of Anderson–Björck had, cost a smooth steep cubic two more
/// trials, and this one costs it one; the default population's 20,000 foot-offs
/// take 79,961 trials without a guard, 79,963 with this one, 79,971 with three. No
/// signal tried triggers it, the tests' hard ones included: Chandrupatla's own test
/// turns them into bisections first. It makes the bound a guarantee).
const STALLED_TRIALS: usize = 4;

/// Finds `t` in `(a, b]` where `g` crosses zero, given `g(a) < 0 ≤ g(b)`, to a
/// bracket no wider than `tol_s` (or two neighbouring floats, where those are
/// further apart): Chandrupatla's method (1997; inverse quadratic interpolation
/// where the last three points allow it, else bisection), its first trial by
/// regula falsi, every trial at least `tol_s / 2` inside the bracket (so that once
/// the estimate has found the crossing, the next trial lands across it and closes
/// the bracket), and a bisection whenever [`STALLED_TRIALS`] trials in a row have
/// not halved the bracket (so it halves at least every fifth trial: at most ≈ 5 ×
/// 33 trials for a 5 ms step, within the loop's 200). Returns the bracket's upper
/// end, the earliest time known to be at or past the crossing.
pub fn locate_crossing(
    mut g: impl FnMut(f64) -> f64,
    a: f64,
    ga: f64,
    b: f64,
    gb: f64,
    tol_s: f64,
) -> f64 {
    // The bracket: g(lo) < 0 ≤ g(hi).
    let (mut lo, mut hi) = (a, b);
    // Chandrupatla's points: the newest trial, the bracket's other end, and the
    // point the newest one replaced; the next trial is `x1 + t·(x2 − x1)`.
    let (mut x1, mut f1) = (b, gb);
    let (mut x2, mut f2) = (a, ga);
    let (mut x3, mut f3): (f64, f64);
    let mut t = gb / (gb - ga);
    // The bracket's width when it last halved, and the trials since.
    let (mut halved_at, mut since) = (b - a, 0);
    for _ in 0..200 {
        let width = hi - lo;
        // (A NaN width, from NaN ends, stops too.)
        if width.is_nan() || width <= tol_s {
            break;
        }
        if since == STALLED_TRIALS {
            t = 0.5;
        }
        let margin = 0.5 * tol_s / width;
        let t_in = if t.is_finite() {
            t.clamp(margin, 1.0 - margin)
        } else {
            0.5
        };
        let mut xt = x1 + t_in * (x2 - x1);
        if !(xt > lo && xt < hi) {
            xt = 0.5 * (lo + hi);
            if !(xt > lo && xt < hi) {
                // Two neighbouring floats.
                break;
            }
        }
        let ft = g(xt);
        if (ft >= 0.0) == (f1 >= 0.0) {
            (x3, f3) = (x1, f1);
        } else {
            (x3, f3) = (x2, f2);
            (x2, f2) = (x1, f1);
        }
        (x1, f1) = (xt, ft);
        if ft >= 0.0 {
            hi = xt;
        } else {
            lo = xt;
        }
        since += 1;
        // (A forced bisection resets the count even where rounding leaves the
        // bracket a hair over half: otherwise the count would pass the limit and
        // never force another.)
        if hi - lo <= 0.5 * halved_at || since > STALLED_TRIALS {
            (halved_at, since) = (hi - lo, 0);
        }
        // Inverse quadratic interpolation through the three points where it is
        // monotone between them (Chandrupatla's test), else bisection.
        let xi = (x1 - x2) / (x3 - x2);
        let phi = (f1 - f2) / (f3 - f2);
        t = if phi * phi < xi && (1.0 - phi) * (1.0 - phi) < 1.0 - xi {
            f1 / (f2 - f1) * f3 / (f2 - f3)
                + (x3 - x1) / (x2 - x1) * f1 / (f3 - f1) * f2 / (f3 - f2)
        } else {
            0.5
        };
    }
    hi
}

/// The earlier of a criterion's two crossings in `[t0, t1]` (the first on a tie),
/// from its two signals at both ends; `g(τ)` gives both inside. `directions` name
/// the two signals ([`Criterion::directions`]).
#[inline]
pub(crate) fn pair_crossing(
    directions: (Direction, Direction),
    t0: f64,
    (f0, b0): (f64, f64),
    t1: f64,
    (f1, b1): (f64, f64),
    mut g: impl FnMut(f64) -> (f64, f64),
) -> Option<(f64, Direction)> {
    let forward = crossing(t0, f0, t1, f1, |tau| g(tau).0).map(|t| (t, directions.0));
    let backward = crossing(t0, b0, t1, b1, |tau| g(tau).1).map(|t| (t, directions.1));
    match (forward, backward) {
        (Some(f), Some(b)) => Some(if b.0 < f.0 { b } else { f }),
        (f, b) => f.or(b),
    }
}

/// Foot-off: the earliest crossing of any enabled criterion.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FootOff {
    /// When \[s\].
    pub time_s: f64,
    /// The criterion that fired first.
    pub criterion: Criterion,
    /// Which way.
    pub direction: Direction,
}

/// A foot-off found inside a step, with the state there (for the peaks).
#[derive(Debug, Clone, Copy)]
pub struct FootOffAt {
    /// The foot-off.
    pub foot_off: FootOff,
    /// θ there \[rad\].
    pub theta_rad: f64,
    /// The model there.
    pub observation: Observation,
}

/// The enabled criteria: their signals at the last step's end and their first
/// crossings.
#[derive(Debug, Clone)]
pub struct Watch<'c> {
    enabled: &'c [Criterion],
    /// (forward, backward) signals per enabled criterion, double-buffered:
    /// `signals[cur]` at the current time; a step writes the other and flips `cur`
    /// (no copy per step).
    signals: [[(f64, f64); 4]; 2],
    cur: usize,
    crossings: [Option<Crossing>; ALL_CRITERIA.len()],
    crossed: usize,
    foot_off: Option<FootOff>,
    rule: StopRule,
    /// Why the run should stop now, kept up to date as criteria fire.
    stop: Option<EndReason>,
}

impl<'c> Watch<'c> {
    /// Starts watching at `t` in state θ with the model's `o`, for a run that stops
    /// by `rule`; a criterion already past its limit there fires at `t`.
    pub fn new(
        enabled: &'c [Criterion],
        rule: StopRule,
        model: &Model,
        t: f64,
        theta: f64,
        o: &Observation,
    ) -> Self {
        let mut w = Watch {
            enabled,
            signals: [[(0.0, 0.0); 4]; 2],
            cur: 0,
            crossings: [None; ALL_CRITERIA.len()],
            crossed: 0,
            foot_off: None,
            rule,
            stop: None,
        };
        w.restart_at(model, t, theta, o);
        w
    }

    /// The first crossings, indexed by [`Criterion::index`].
    pub fn crossings(&self) -> &[Option<Crossing>; ALL_CRITERIA.len()] {
        &self.crossings
    }

    /// The earliest crossing, if any criterion has fired.
    pub fn foot_off(&self) -> Option<FootOff> {
        self.foot_off
    }

    /// Why the run should stop now, if it should: at foot-off by
    /// [`StopRule::FootOff`], or once every enabled criterion has fired.
    #[inline]
    pub fn stop(&self) -> Option<EndReason> {
        self.stop
    }

    /// Which criteria, by [`Criterion::index`], can still fire: enabled and not
    /// crossed yet (the lane engine's mask of the signals to test).
    pub(crate) fn pending(&self) -> [bool; ALL_CRITERIA.len()] {
        let mut p = [false; ALL_CRITERIA.len()];
        for &c in self.enabled {
            p[c.index()] = self.crossings[c.index()].is_none();
        }
        p
    }

    /// The signals held at the current time (the last step's end), by criterion.
    pub(crate) fn held(&self) -> impl Iterator<Item = (Criterion, (f64, f64))> + '_ {
        let cur = &self.signals[self.cur];
        self.enabled.iter().enumerate().map(|(k, &c)| (c, cur[k]))
    }

    /// Replaces the signals held at the current time by `g(criterion)`: what
    /// [`Watch::step`] would have stored at a step's end where nothing fired (the
    /// lane engine computes them lane-wise and hands them over before the lane's
    /// next scalar step).
    pub(crate) fn hold(&mut self, g: impl Fn(Criterion) -> (f64, f64)) {
        let cur = self.cur;
        for (k, &c) in self.enabled.iter().enumerate() {
            self.signals[cur][k] = g(c);
        }
    }

    fn fire(&mut self, c: Criterion, time_s: f64, direction: Direction) {
        self.crossings[c.index()] = Some(Crossing { time_s, direction });
        self.crossed += 1;
    }

    /// [`Watch::stop`] after a criterion fired.
    fn update_stop(&mut self) {
        self.stop = if self.foot_off.is_some() && self.rule == StopRule::FootOff {
            Some(EndReason::FootOff)
        } else if !self.enabled.is_empty() && self.crossed == self.enabled.len() {
            Some(EndReason::AllCriteria)
        } else {
            None
        };
    }

    /// Takes the signals at `t` from `o` (the right limit after a jump at a
    /// breakpoint, or the start): a jump can push a signal past zero at `t` itself
    /// (and it may fall back within the next step), so it fires at `t`.
    pub fn restart_at(&mut self, model: &Model, t: f64, theta: f64, o: &Observation) {
        for (k, &c) in self.enabled.iter().enumerate() {
            let g = model.signals(c, theta, o);
            self.signals[self.cur][k] = g;
            if self.crossings[c.index()].is_none() {
                if let Some((_, direction)) = pair_crossing(c.directions(), t, g, t, g, |_| g) {
                    self.fire(c, t, direction);
                    self.foot_off.get_or_insert(FootOff {
                        time_s: t,
                        criterion: c,
                        direction,
                    });
                    self.update_stop();
                }
            }
        }
    }

    /// The crossings inside `step`, from its left end (whose signals are held) to
    /// its right end, where the model is `left` (its left limit there). Returns the
    /// foot-off if it happened in this step, with the state there.
    #[inline]
    pub fn step(
        &mut self,
        model: &Model,
        step: &Step,
        left: &Observation,
        history: &mut History,
    ) -> Option<FootOffAt> {
        let (t0, t1) = (step.start.t, step.end.t);
        let n = self.enabled.len();
        // Fast path: no signal of a criterion still to fire reached zero.
        let (cur, next) = (self.cur, 1 - self.cur);
        let mut fired = false;
        #[allow(clippy::needless_range_loop)] // (the iterator form is 1 % slower)
        for k in 0..n {
            let c = self.enabled[k];
            let g1 = model.signals(c, step.end.theta, left);
            fired |= (g1.0 >= 0.0 || g1.1 >= 0.0) && self.crossings[c.index()].is_none();
            self.signals[next][k] = g1;
        }
        let mut found: Option<FootOffAt> = None;
        if fired {
            for (k, &c) in self.enabled.iter().enumerate() {
                if self.crossings[c.index()].is_some() {
                    continue;
                }
                let hit = pair_crossing(
                    c.directions(),
                    t0,
                    self.signals[cur][k],
                    t1,
                    self.signals[next][k],
                    |tau| {
                        let (th, om, x) = step.at(tau);
                        let o = model.observe(tau, Side::Right, th, om, &x, history);
                        model.signals(c, th, &o)
                    },
                );
                let Some((tc, direction)) = hit else { continue };
                self.fire(c, tc, direction);
                if self.foot_off.is_none() && found.as_ref().is_none_or(|f| tc < f.foot_off.time_s)
                {
                    let (th, om, x) = step.state_at(tc);
                    found = Some(FootOffAt {
                        foot_off: FootOff {
                            time_s: tc,
                            criterion: c,
                            direction,
                        },
                        theta_rad: th,
                        observation: model.observe(tc, Side::Right, th, om, &x, history),
                    });
                }
            }
        }
        // The step's end is now the current time (a copy of `[..n]`, with a runtime
        // `n`, was a libc `memmove` call every step).
        self.cur = next;
        if fired {
            if let Some(f) = &found {
                self.foot_off = Some(f.foot_off);
            }
            self.update_stop();
        }
        found
    }
}

/// Whether the run ends in this step because the body reached 90° (`Fell`) or the
/// feet unloaded (`Unloaded`), and when, located inside the step like a criterion's
/// crossing; `end` is the model at the step's end (its right limit at a breakpoint).
#[inline]
pub fn fall(
    model: &Model,
    step: &Step,
    end: &Observation,
    history: &mut History,
) -> Option<(EndReason, f64)> {
    let (start, stop) = (&step.start, &step.end);
    let half_pi = std::f64::consts::FRAC_PI_2;
    if stop.theta.abs() >= half_pi {
        let g = |tau| crate::sim::history::interpolate(start, stop, tau).0.abs() - half_pi;
        let g0 = start.theta.abs() - half_pi;
        let t = crossing(start.t, g0, stop.t, stop.theta.abs() - half_pi, g);
        return t.map(|t| (EndReason::Fell, t));
    }
    if end.fz_n <= 0.0 {
        let mut unloading = |tau: f64| {
            let (th, om, x) = step.at(tau);
            -model.observe(tau, Side::Right, th, om, &x, history).fz_n
        };
        let g0 = unloading(start.t);
        let t = crossing(start.t, g0, stop.t, -end.fz_n, unloading);
        return t.map(|t| (EndReason::Unloaded, t));
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A test signal of time.
    type Signal = Box<dyn Fn(f64) -> f64>;

    /// `locate_crossing` on `g` over `[a, b]`: the time and the number of
    /// evaluations.
    fn locate(g: impl Fn(f64) -> f64, a: f64, b: f64) -> (f64, usize) {
        let mut n = 0;
        let t = locate_crossing(
            |t| {
                n += 1;
                g(t)
            },
            a,
            g(a),
            b,
            g(b),
            CROSSING_TOLERANCE_S,
        );
        (t, n)
    }

    /// The locator's contract on signals whose crossing is known in closed form:
    /// it returns a time at or past the crossing (the signal is ≥ 0 there) and
    /// within the tolerance of it, however the signal bends, and finds smooth
    /// crossings in a step of 5 ms in a few evaluations (a regression guard on
    /// the method, not a timing: the count does not depend on the machine).
    #[test]
    fn crossings_are_bracketed_to_the_tolerance() {
        let h = 0.005;
        type Case = (&'static str, Signal, f64, f64, f64);
        let cases: Vec<Case> = vec![
            ("line", Box::new(|t| t - 0.7021), 0.7, 0.7 + h, 0.7021),
            (
                "square",
                Box::new(|t| t * t - 2.0),
                1.413,
                1.413 + h,
                2f64.sqrt(),
            ),
            (
                "cube",
                Box::new(|t| (t - 1.0).powi(3) + 1e-3 * (t - 1.0)),
                0.999,
                0.999 + h,
                1.0,
            ),
            (
                "sine",
                Box::new(|t: f64| (40.0 * t).sin() - 0.5),
                0.0125,
                0.0125 + h,
                (0.5f64).asin() / 40.0,
            ),
            (
                "steep end",
                Box::new(|t: f64| (t - 0.9).exp() - 1.0 + 1e4 * (t - 0.9).powi(3)),
                0.897,
                0.897 + h,
                0.9,
            ),
            (
                "root on the end",
                Box::new(|t| t - 0.505),
                0.5,
                0.505,
                0.505,
            ),
        ];
        for (name, g, a, b, root) in cases {
            let (t, n) = locate(&*g, a, b);
            assert!(g(t) >= 0.0, "{name}: g({t}) = {} < 0", g(t));
            assert!(
                t >= root - 1e-15 && t - root <= CROSSING_TOLERANCE_S,
                "{name}: {t} against {root}"
            );
            assert!(n <= 6, "{name}: {n} evaluations");
        }
    }

    /// A signal that jumps (no interpolation helps) is still bracketed, by
    /// bisection, in about log2(5 ms / 1e-12 s) ≈ 33 evaluations, and so are
    /// signals that defeat interpolation, in at most 50 (the hardest here, a
    /// kink, takes 43); and with times
    /// so large that neighbouring floats are further apart than the tolerance,
    /// the locator stops at two neighbours instead of looping.
    #[test]
    fn jumps_and_coarse_times_are_bracketed() {
        let root = 0.701_234_567;
        let step = |t: f64| if t < root { -1.0 } else { 1.0 };
        let (t, n) = locate(step, 0.7, 0.705);
        assert!(t >= root && t - root <= CROSSING_TOLERANCE_S, "{t}");
        assert!(n <= 40, "{n} evaluations");
        // Signals that defeat interpolation: kinks (steep on one side, flat on
        // the other), a high odd power, a cube root, a flat zero past the
        // crossing, a side all but zero. Chandrupatla's test turns these into
        // bisections (the bisection after stalled trials, which bounds any
        // signal at ≈ 5 × 33 trials for a 5 ms step, is not needed by them).
        let x = move |t: f64| t - root;
        let hard: [(&str, Signal); 8] = [
            (
                "kink 1e-3",
                Box::new(move |t| if x(t) < 0.0 { 1e-3 * x(t) } else { x(t) }),
            ),
            (
                "kink 1e-6",
                Box::new(move |t| if x(t) < 0.0 { 1e-6 * x(t) } else { x(t) }),
            ),
            (
                "kink 1e-9",
                Box::new(move |t| if x(t) < 0.0 { 1e-9 * x(t) } else { x(t) }),
            ),
            ("x^9", Box::new(move |t| x(t).powi(9))),
            ("cbrt", Box::new(move |t| x(t).cbrt())),
            ("x^9 + x", Box::new(move |t| 1e18 * x(t).powi(9) + x(t))),
            (
                "flat zero",
                Box::new(move |t| if x(t) >= 0.0 { 0.0 } else { x(t).powi(3) }),
            ),
            (
                "near zero",
                Box::new(move |t| if x(t) >= 0.0 { 1.0 } else { 1e-200 * x(t) }),
            ),
        ];
        for (name, g) in hard {
            let (t, n) = locate(&*g, 0.7, 0.705);
            assert!(t >= root && t - root <= CROSSING_TOLERANCE_S, "{name}: {t}");
            assert!(n <= 50, "{name}: {n} evaluations");
        }
        let (a, root) = (1e6, 1e6 + 0.002);
        let (t, n) = locate(|t| t - root, a, a + 0.005);
        assert!(t >= root && t - root <= 2.0 * f64::EPSILON * root, "{t}");
        assert!(n <= 200, "{n} evaluations");
    }
}
