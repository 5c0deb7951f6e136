//! A run's breakpoints: the times where the input or a delayed copy of it has a
//! corner or a jump, which steps end on exactly (docs/model.md, "Numerical
//! method"). They come from two kinds of source:
//! - the **jumps**: a trapezoid's or step's corners and jumps, a sampled
//!   profile's first sample, the controller onsets, each with its copies one and
//!   two delays later; a few, sorted into a buffer reused from run to run;
//! - the **corners** of a sampled profile (its later samples), ascending in the
//!   scenario, each reappearing at the delays the law needs
//!   (`Controller::corner_copies`: none, d, or d and 2d): thousands for a log,
//!   never copied.
//!
//! [`Merge`] hands them to the step schedule one at a time, in order, as the run
//! reaches them: the sequence `settle_breakpoints` makes of all of them together
//! (inside the run, sorted, those within the merge tolerance of the last one
//! kept merged into it), to the bit, without building it. A run that stops at
//! foot-off never merges the rest of its log.

use crate::model::scenario::Scenario;
use crate::sim::equations::merge_tolerance_s;

/// The buffers a run's breakpoints use, reused from run to run.
#[derive(Debug, Default, Clone)]
pub struct Breakpoints {
    /// The jumps and their delayed copies (sorted by [`Merge::new`]).
    pub(crate) jumps: Vec<f64>,
    /// Evaluate the right limit at every breakpoint, corners too (for the test
    /// that checks it changes nothing; kept across runs).
    pub(crate) right_limit_everywhere: bool,
    /// How many breakpoints the last run stepped on without evaluating the right
    /// limit (for that test).
    pub(crate) skipped_right_limits: u64,
}

/// The delays by which a sampled profile's corners reappear (0 for the corners
/// themselves): at most the corners, two planes' d and 2d.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Shifts {
    s: [f64; 5],
    n: usize,
}

impl Default for Shifts {
    fn default() -> Self {
        Shifts { s: [0.0; 5], n: 1 }
    }
}

impl Shifts {
    /// Appends to `all` the copies of its entries at each delay (not at 0).
    pub(crate) fn push_copies(&self, all: &mut Vec<f64>) {
        let n = all.len();
        for &shift in &self.s[1..self.n] {
            for i in 0..n {
                all.push(all[i] + shift);
            }
        }
    }

    /// Adds the first `copies` (at most 2) of d and 2d, if d > 0 (where a jump or
    /// corner of the input reappears in the delayed feedback, one derivative
    /// smoother each time), each once.
    pub(crate) fn add(&mut self, d: f64, copies: u8) {
        if d > 0.0 {
            for x in [d, 2.0 * d].into_iter().take(copies.into()) {
                if !self.s[..self.n].iter().any(|y| y.to_bits() == x.to_bits()) {
                    self.s[self.n] = x;
                    self.n += 1;
                }
            }
        }
    }
}

/// A sampled profile's corners (up to two lists: the longitudinal and a lateral
/// one on its own clock) and the delays they reappear at.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Corners<'a> {
    pub(crate) lists: [&'a [f64]; 2],
    pub(crate) shifts: Shifts,
}

/// Most ascending lists a merge takes: the jumps, and two corner lists at five
/// shifts each.
const LISTS: usize = 11;

/// The run's breakpoints, merged lazily from their ascending lists (the module
/// docs). Each list has its next index and value (∞ once done). Validated times
/// are finite, so `<` orders them as `total_cmp` does except for ±0.0, which the
/// range drops.
#[derive(Debug)]
pub(crate) struct Merge<'a> {
    /// List 0: the jumps, sorted (the buffer, handed back by [`Merge::take_buffers`]).
    buffers: Breakpoints,
    /// Lists 1..k: a corner list and its shift.
    corners: [(&'a [f64], f64); LISTS - 1],
    k: usize,
    next: [usize; LISTS],
    head: [f64; LISTS],
    /// The last breakpoint handed out (−∞ before the first).
    last: f64,
    merge: f64,
    end: f64,
}

impl<'a> Merge<'a> {
    /// The merge of `buffers.jumps` (any order; sorted here) and `corners`, for
    /// the run of `s` (its range and merge tolerance).
    pub(crate) fn new(mut buffers: Breakpoints, corners: Corners<'a>, s: &Scenario) -> Merge<'a> {
        buffers.jumps.sort_by(f64::total_cmp);
        buffers.skipped_right_limits = 0;
        let merge = merge_tolerance_s(s.time_step_s);
        let mut m = Merge {
            buffers,
            corners: [(&[], 0.0); LISTS - 1],
            k: 1,
            next: [0; LISTS],
            head: [f64::INFINITY; LISTS],
            last: f64::NEG_INFINITY,
            merge,
            end: s.duration_s - merge,
        };
        for &c in corners.lists.iter().filter(|c| !c.is_empty()) {
            for &shift in &corners.shifts.s[..corners.shifts.n] {
                m.corners[m.k - 1] = (c, shift);
                m.k += 1;
            }
        }
        for h in 0..m.k {
            m.head[h] = m.at(h, 0);
        }
        m
    }

    /// List `h`'s value `i` (∞ past its end). A shifted corner is `x + shift`, as
    /// a jump's copy is ([`Shifts::push_copies`]; x + 0.0 is x, but for −0.0, which
    /// the range drops).
    #[inline]
    fn at(&self, h: usize, i: usize) -> f64 {
        if h == 0 {
            self.buffers.jumps.get(i).copied().unwrap_or(f64::INFINITY)
        } else {
            let (list, shift) = self.corners[h - 1];
            list.get(i).map_or(f64::INFINITY, |&x| x + shift)
        }
    }

    /// The next breakpoint, or ∞ when there are no more: the smallest head, kept
    /// if it is inside the run and more than the merge tolerance after the last
    /// one kept (`settle_breakpoints`' tests, in its order).
    #[inline]
    pub(crate) fn pull(&mut self) -> f64 {
        loop {
            let mut h = 0;
            for j in 1..self.k {
                if self.head[j] < self.head[h] {
                    h = j;
                }
            }
            let b = self.head[h];
            // Every later value of every list is at least b: past the end, done.
            if b >= self.end || b.is_nan() {
                return f64::INFINITY;
            }
            self.next[h] += 1;
            self.head[h] = self.at(h, self.next[h]);
            if b > self.merge && b - self.last > self.merge {
                self.last = b;
                return b;
            }
        }
    }

    /// Whether every breakpoint is a jump (no corner lists).
    pub(crate) fn only_jumps(&self) -> bool {
        self.k == 1
    }

    /// The jumps, sorted (not settled: a jump merged into a nearby breakpoint is
    /// still listed).
    pub(crate) fn jumps(&self) -> &[f64] {
        &self.buffers.jumps
    }

    /// Whether the test setting asks for the right limit at every breakpoint.
    pub(crate) fn right_limit_everywhere(&self) -> bool {
        self.buffers.right_limit_everywhere
    }

    /// Counts a breakpoint stepped on without the right limit.
    pub(crate) fn count_skipped_right_limit(&mut self) {
        self.buffers.skipped_right_limits += 1;
    }

    /// The buffers back, for the next run (empty ones left).
    pub(crate) fn take_buffers(&mut self) -> Breakpoints {
        std::mem::take(&mut self.buffers)
    }
}

/// Keeps the breakpoints inside the run (0, duration), sorted, each once (those
/// within the merge tolerance of another merged). The definition [`Merge`]
/// follows (its test compares them).
#[cfg(test)]
pub(crate) fn settle_breakpoints(all: &mut Vec<f64>, s: &Scenario) {
    let merge = merge_tolerance_s(s.time_step_s);
    all.retain(|&b| b > merge && b < s.duration_s - merge);
    all.sort_by(f64::total_cmp);
    all.dedup_by(|b, a| *b - *a <= merge);
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng};

    /// [`Merge`] hands out `settle_breakpoints`' sequence of the jumps and the
    /// shifted corner lists together, to the bit, whatever the lists: the step
    /// schedule, and so every result, must not depend on how the list was built. Random lists with repeats, signed zeros, values out of the
    /// run, near-coincidences within the merge tolerance (chains of them too),
    /// shifts that make copies coincide.
    #[test]
    fn settling_by_merging_gives_the_settled_union() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        let mut s = Scenario::builtin_default();
        for case in 0..600 {
            s.time_step_s = [0.005, 0.01, 0.001][case % 3];
            s.duration_s = rng.random_range(0.5..4.0);
            let merge = merge_tolerance_s(s.time_step_s);
            let list = |rng: &mut rand_chacha::ChaCha8Rng| {
                let len = rng.random_range(0..300);
                let mut t: f64 = rng.random_range(-0.5..1.0);
                let mut v = Vec::new();
                for _ in 0..len {
                    match rng.random_range(0..12) {
                        0 => {}
                        1 => t += merge * rng.random_range(0.0..1.5),
                        2 if t <= 0.0 => t = -0.0,
                        _ => {
                            t += if case % 4 == 0 {
                                0.01
                            } else {
                                rng.random_range(0.0..0.03)
                            }
                        }
                    }
                    v.push(t);
                }
                v
            };
            let corners = [
                list(&mut rng),
                if case % 2 == 0 {
                    list(&mut rng)
                } else {
                    vec![]
                },
            ];
            let mut shifts = Shifts::default();
            for _ in 0..rng.random_range(0..3) {
                let d = match rng.random_range(0..3) {
                    0 => 0.01 * rng.random_range(1..20) as f64,
                    1 => rng.random_range(0.0..0.3),
                    _ => 0.0,
                };
                shifts.add(d, rng.random_range(0..3));
            }
            let jumps: Vec<f64> = (0..rng.random_range(0..12))
                .map(|_| match rng.random_range(0..4) {
                    0 => corners[0].first().copied().unwrap_or(0.0) + merge * 0.5,
                    _ => rng.random_range(-0.1..4.0),
                })
                .collect();
            let mut want = jumps.clone();
            for c in &corners {
                for &d in &shifts.s[..shifts.n] {
                    want.extend(c.iter().map(|&x| if d == 0.0 { x } else { x + d }));
                }
            }
            settle_breakpoints(&mut want, &s);
            let buffers = Breakpoints {
                jumps,
                ..Breakpoints::default()
            };
            let corners = Corners {
                lists: [&corners[0], &corners[1]],
                shifts,
            };
            let mut m = Merge::new(buffers, corners, &s);
            let got: Vec<f64> =
                std::iter::from_fn(|| Some(m.pull()).filter(|b| b.is_finite())).collect();
            let bits = |x: &[f64]| x.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&got), bits(&want), "case {case}");
            assert_eq!(m.pull(), f64::INFINITY, "case {case}: done stays done");
            let no_corners = corners.lists.iter().all(|c| c.is_empty());
            assert_eq!(m.only_jumps(), no_corners, "case {case}");
        }
    }
}
