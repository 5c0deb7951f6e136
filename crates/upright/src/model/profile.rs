//! Vehicle acceleration profiles a(t): a closed set, so an enum.
//!
//! `a(t)` \[m/s²\] is the vehicle's longitudinal acceleration, positive when it speeds
//! up in its travel direction (braking is negative). Profiles may have corners and
//! jumps; [`Profile::breakpoints`] lists them so the integrator can end a step on
//! each one and sample the input from the correct side ([`Side`]).

use crate::sim::real::Real;
use serde::{Deserialize, Deserializer, Serialize, Serializer};
use std::sync::{Arc, Weak};

/// Which channel of the floor's planar acceleration a profile gives, in the
/// vehicle's frame: along its forward axis (`[profile]`, the sagittal engine's only
/// input) or along its lateral axis, positive to the vehicle's left (`[lateral]`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Channel {
    /// Forward axis: speeding up is positive, braking negative.
    Longitudinal,
    /// Lateral axis: positive to the vehicle's left (a left turn pushes the floor,
    /// and the passenger's feet, to the left).
    Lateral,
}

impl Channel {
    /// The scenario-file section of the channel's profile.
    pub const fn section(self) -> &'static str {
        match self {
            Channel::Longitudinal => "profile",
            Channel::Lateral => "lateral",
        }
    }
}

/// Which one-sided limit to take where the profile may jump.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Side {
    /// The limit from below, `a(t⁻)`: the value at the end of a step.
    Left,
    /// The limit from above, `a(t⁺)`: the value at the start of a step.
    Right,
}

/// A trapezoidal pulse: from `onset_s` the acceleration ramps at `jerk_mps3` to
/// `peak_mps2`, holds it for `hold_s`, and ramps back to 0 at the same jerk.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Trapezoid {
    /// Start of the ramp \[s\].
    pub onset_s: f64,
    /// Magnitude of the jerk on both ramps \[m/s³\], > 0.
    pub jerk_mps3: f64,
    /// Peak acceleration \[m/s²\], signed (negative for braking).
    pub peak_mps2: f64,
    /// Time held at the peak \[s\], ≥ 0.
    pub hold_s: f64,
}

impl Trapezoid {
    /// Duration of one ramp \[s\].
    pub fn ramp_s(&self) -> f64 {
        self.peak_mps2.abs() / self.jerk_mps3
    }

    fn corners(&self) -> [f64; 4] {
        let r = self.ramp_s();
        let t0 = self.onset_s;
        [t0, t0 + r, t0 + r + self.hold_s, t0 + 2.0 * r + self.hold_s]
    }
}

/// A step: the acceleration jumps to `accel_mps2` at `onset_s` and, when
/// `duration_s` is given, back to 0 after it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Step {
    /// Time of the jump \[s\].
    pub onset_s: f64,
    /// Acceleration after the jump \[m/s²\], signed.
    pub accel_mps2: f64,
    /// How long the step lasts \[s\]; `None`: until the end of the run.
    pub duration_s: Option<f64>,
}

/// An immutable series of numbers, shared between its clones: cloning a
/// [`Samples`] profile (a scenario per sweep case, per passenger) copies a pointer,
/// not the log. Build it from a `Vec<f64>` (`vec![0.0, 1.0].into()`, no copy); read
/// it as a `[f64]` slice.
#[derive(Clone, Default)]
pub struct Series(Arc<Values>);

/// A series' numbers and what validation found of them, found once for all the
/// clones (a population scan validates one event's log a thousand times).
#[derive(Default)]
struct Values {
    values: Vec<f64>,
    checks: std::sync::OnceLock<Checks>,
}

/// Facts about a series' values.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Checks {
    /// Every value is finite.
    pub(crate) finite: bool,
    /// Every value is finite and greater than the one before.
    pub(crate) increasing: bool,
}

impl Series {
    /// Whether two series share their storage (not only equal values).
    pub fn ptr_eq(a: &Series, b: &Series) -> bool {
        Arc::ptr_eq(&a.0, &b.0)
    }

    /// A handle that does not keep the values alive (for a cache).
    pub(crate) fn downgrade(&self) -> WeakSeries {
        WeakSeries(Arc::downgrade(&self.0))
    }

    /// Whether the values are finite, and strictly increasing; computed at the first
    /// call, then shared by every clone.
    pub(crate) fn checks(&self) -> Checks {
        *self.0.checks.get_or_init(|| {
            let v = &self.0.values;
            let finite = v.iter().all(|x| x.is_finite());
            Checks {
                finite,
                increasing: finite && v.windows(2).all(|w| w[0] < w[1]),
            }
        })
    }
}

/// A [`Series`] that may have been dropped. It holds no values: the numbers are
/// freed with the last [`Series`].
#[derive(Debug, Clone)]
pub(crate) struct WeakSeries(Weak<Values>);

impl WeakSeries {
    /// The series, if a [`Series`] still holds it.
    pub(crate) fn upgrade(&self) -> Option<Series> {
        self.0.upgrade().map(Series)
    }
}

impl std::ops::Deref for Series {
    type Target = [f64];
    fn deref(&self) -> &[f64] {
        &self.0.values
    }
}

impl PartialEq for Series {
    fn eq(&self, other: &Series) -> bool {
        self.0.values == other.0.values
    }
}

impl From<Vec<f64>> for Series {
    fn from(values: Vec<f64>) -> Series {
        Series(Arc::new(Values {
            values,
            checks: std::sync::OnceLock::new(),
        }))
    }
}

impl FromIterator<f64> for Series {
    fn from_iter<I: IntoIterator<Item = f64>>(iter: I) -> Series {
        Series::from(iter.into_iter().collect::<Vec<f64>>())
    }
}

impl<'a> IntoIterator for &'a Series {
    type Item = &'a f64;
    type IntoIter = std::slice::Iter<'a, f64>;
    fn into_iter(self) -> Self::IntoIter {
        self.0.values.iter()
    }
}

impl std::fmt::Debug for Series {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_list().entries(self.0.values.iter()).finish()
    }
}

impl PartialEq<[f64]> for Series {
    fn eq(&self, other: &[f64]) -> bool {
        self.0.values.as_slice() == other
    }
}

impl<const N: usize> PartialEq<[f64; N]> for Series {
    fn eq(&self, other: &[f64; N]) -> bool {
        self.0.values.as_slice() == other
    }
}

impl PartialEq<Vec<f64>> for Series {
    fn eq(&self, other: &Vec<f64>) -> bool {
        self.0.values == *other
    }
}

impl Serialize for Series {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        self.0.values.as_slice().serialize(s)
    }
}

impl<'de> Deserialize<'de> for Series {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Series, D::Error> {
        Vec::<f64>::deserialize(d).map(Series::from)
    }
}

/// Sampled acceleration: linear between points, 0 before the first, the last value
/// held after the last. The two series are shared between clones ([`Series`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Samples {
    /// Sample times \[s\], strictly increasing.
    pub time_s: Series,
    /// Accelerations \[m/s²\] at those times.
    pub accel_mps2: Series,
}

impl Samples {
    fn accel_mps2(&self, t: f64, side: Side) -> f64 {
        self.value(self.after(t, side), t)
    }

    /// Where `t` falls: the index of the first sample strictly after it (the
    /// length past the last), or `None` before the first sample (and at it, from
    /// the left). Two series on one clock ([`Series::ptr_eq`]) share it.
    #[inline]
    pub(crate) fn after(&self, t: f64, side: Side) -> Option<usize> {
        let ts = &self.time_s;
        let first = ts[0];
        if t < first || (t == first && side == Side::Left) {
            return None;
        }
        Some(first_after(ts, t))
    }

    /// The value at `t`, given [`Samples::after`]`(t, _)`.
    #[inline]
    pub(crate) fn value(&self, after: Option<usize>, t: f64) -> f64 {
        let Some(i) = after else { return 0.0 };
        let ts = &self.time_s;
        if i >= ts.len() {
            return *self.accel_mps2.last().expect("validated non-empty");
        }
        let (t0, t1) = (ts[i - 1], ts[i]);
        let (a0, a1) = (self.accel_mps2[i - 1], self.accel_mps2[i]);
        a0 + (a1 - a0) * (t - t0) / (t1 - t0)
    }
}

/// Whether two profiles are sampled series on one clock (the same shared
/// [`Series`] of times): a scan's two channels. Their breakpoints are the same,
/// and one [`Samples::after`] serves both.
pub fn same_clock(a: &Profile, b: &Profile) -> bool {
    matches!((a, b), (Profile::Samples(a), Profile::Samples(b)) if Series::ptr_eq(&a.time_s, &b.time_s))
}

/// `ts.partition_point(|&x| x <= t)` for `t ≥ ts[0]`, the same index, found by
/// guessing it from a uniform spacing after the first sample and checking the
/// guess and its neighbours; a binary search when they miss. Logs are sampled
/// uniformly, and a scan's event profiles start with one longer settling interval
/// (hence the guess from the second sample); the binary search was 15 % of a
/// population fleet scan's instructions (docs/performance.md, "Fleet scans").
#[inline]
fn first_after(ts: &[f64], t: f64) -> usize {
    let n = ts.len();
    let is_answer = |i: usize| ts[i - 1] <= t && (i == n || ts[i] > t);
    if n >= 3 {
        let span = ts[n - 1] - ts[1];
        // t between ts[1 + j] and ts[2 + j] on a uniform clock: x in [j, j + 1),
        // and the first sample after t is 2 + j (on a sample, rounding may put x
        // just below j: the neighbour check catches it).
        let x = (t - ts[1]) / span * (n - 2) as f64;
        // Before the second sample (or NaN): the first interval.
        let g = if x >= 0.0 {
            (x.min(n as f64) as usize + 2).min(n)
        } else {
            1
        };
        if is_answer(g) {
            return g;
        }
        if g < n && is_answer(g + 1) {
            return g + 1;
        }
        if g > 1 && is_answer(g - 1) {
            return g - 1;
        }
    }
    ts.partition_point(|&x| x <= t)
}

/// A profile prepared for fast evaluation in the integrator's inner loop: the
/// trapezoid's corners and slope are computed once instead of at every call.
#[derive(Debug, Clone, Copy)]
pub enum CompiledProfile<'a> {
    /// Corners t0 ≤ t1 ≤ t2 ≤ t3, signed ramp slope and peak.
    Trapezoid {
        /// Corners \[s\].
        corners: [f64; 4],
        /// Signed jerk \[m/s³\].
        slope: f64,
        /// Peak \[m/s²\].
        peak: f64,
    },
    /// Step.
    Step(&'a Step),
    /// Samples.
    Samples(&'a Samples),
}

impl CompiledProfile<'_> {
    /// a(t) \[m/s²\], as [`Profile::accel_mps2`].
    #[inline]
    pub fn accel_mps2(&self, t: f64, side: Side) -> f64 {
        match *self {
            CompiledProfile::Trapezoid {
                corners: [t0, t1, t2, t3],
                slope,
                peak,
            } => trapezoid_mps2([t0, t1, t2, t3], slope, peak, t),
            CompiledProfile::Step(p) => {
                let end = p.duration_s.map_or(f64::INFINITY, |d| p.onset_s + d);
                let after_on = t > p.onset_s || (t == p.onset_s && side == Side::Right);
                let before_off = t < end || (t == end && side == Side::Left);
                if after_on && before_off {
                    p.accel_mps2
                } else {
                    0.0
                }
            }
            CompiledProfile::Samples(p) => p.accel_mps2(t, side),
        }
    }
}

/// A trapezoid's value at `t` from its corners, signed slope and peak (it does
/// not jump, so the side does not matter). Shared with the lane engine.
#[inline(always)]
pub(crate) fn trapezoid_mps2<R: Real>([t0, t1, t2, t3]: [R; 4], slope: R, peak: R, t: R) -> R {
    // Outside, else rising, else the plateau, else falling: the first that holds.
    // (`#[inline(always)]`: in the lanes' `#[target_feature]` code a closure left
    // to itself was not inlined.)
    R::pick(
        t.at_most(t0) | t.at_least(t3),
        #[inline(always)]
        || R::splat(0.0),
        #[inline(always)]
        || {
            R::pick(
                t.less(t1),
                #[inline(always)]
                || slope * (t - t0),
                #[inline(always)]
                || {
                    R::pick(
                        t.at_most(t2),
                        #[inline(always)]
                        || peak,
                        #[inline(always)]
                        || slope * (t3 - t),
                    )
                },
            )
        },
    )
}

/// A vehicle acceleration profile.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Profile {
    /// Trapezoidal pulse.
    Trapezoid(Trapezoid),
    /// Step, optionally of finite duration.
    Step(Step),
    /// Sampled, linear between samples.
    Samples(Samples),
}

impl Profile {
    /// Vehicle acceleration a(t) \[m/s²\], the one-sided limit `side` where it jumps.
    pub fn accel_mps2(&self, t: f64, side: Side) -> f64 {
        self.compile().accel_mps2(t, side)
    }

    /// Prepares the profile for repeated evaluation.
    pub fn compile(&self) -> CompiledProfile<'_> {
        match self {
            Profile::Trapezoid(p) => CompiledProfile::Trapezoid {
                corners: p.corners(),
                slope: p.peak_mps2.signum() * p.jerk_mps3,
                peak: p.peak_mps2,
            },
            Profile::Step(p) => CompiledProfile::Step(p),
            Profile::Samples(p) => CompiledProfile::Samples(p),
        }
    }

    /// Times where the profile has a corner or a jump, ascending.
    pub fn breakpoints(&self) -> Vec<f64> {
        let mut out = Vec::new();
        self.breakpoints_into(&mut out);
        out
    }

    /// [`Profile::breakpoints`], appended to `out` (no allocation once `out` has
    /// room).
    pub fn breakpoints_into(&self, out: &mut Vec<f64>) {
        self.jumps_into(out);
        out.extend_from_slice(self.kinks());
    }

    /// The breakpoints whose copies one and two delays later the integrator also
    /// steps on: every corner and jump of a trapezoid or step, and a sampled
    /// profile's first sample (where it may jump from 0).
    pub fn jumps_into(&self, out: &mut Vec<f64>) {
        match self {
            Profile::Samples(p) => out.push(p.time_s[0]),
            _ => self.shape_breakpoints_into(out),
        }
    }

    /// A sampled profile's later samples: corners (the acceleration is continuous,
    /// its rate jumps). The integrator steps on them, and on as many of their copies
    /// one and two delays later as the controller's law needs
    /// (`Controller::corner_copies`: a 100 Hz log has one every 10 ms; docs/model.md,
    /// "Numerical method").
    pub fn kinks(&self) -> &[f64] {
        match self {
            Profile::Samples(p) => &p.time_s[1..],
            _ => &[],
        }
    }

    fn shape_breakpoints_into(&self, out: &mut Vec<f64>) {
        match self {
            Profile::Trapezoid(p) => {
                // As `Vec::dedup`: consecutive equal corners once.
                let mut prev: Option<f64> = None;
                for c in p.corners() {
                    if prev != Some(c) {
                        out.push(c);
                    }
                    prev = Some(c);
                }
            }
            Profile::Step(p) => {
                out.push(p.onset_s);
                if let Some(d) = p.duration_s {
                    out.push(p.onset_s + d);
                }
            }
            Profile::Samples(_) => unreachable!("sampled profiles split their breakpoints"),
        }
    }

    /// The first instant the acceleration becomes non-zero, if it ever does.
    pub fn start_s(&self) -> Option<f64> {
        match self {
            Profile::Trapezoid(p) => (p.peak_mps2 != 0.0).then_some(p.onset_s),
            Profile::Step(p) => {
                (p.accel_mps2 != 0.0 && p.duration_s != Some(0.0)).then_some(p.onset_s)
            }
            Profile::Samples(p) => {
                let i = p.accel_mps2.iter().position(|&a| a != 0.0)?;
                // Linear interpolation from a zero sample: non-zero right after it.
                Some(if i == 0 { p.time_s[0] } else { p.time_s[i - 1] })
            }
        }
    }

    /// The time after which the acceleration no longer changes \[s\].
    pub fn settled_s(&self) -> f64 {
        self.breakpoints().last().copied().unwrap_or(0.0)
    }

    /// The same profile with every acceleration multiplied by `factor`.
    pub fn scaled(&self, factor: f64) -> Profile {
        match self {
            Profile::Trapezoid(p) => Profile::Trapezoid(Trapezoid {
                // Same corners: scale the jerk with the peak.
                jerk_mps3: p.jerk_mps3 * factor.abs(),
                peak_mps2: p.peak_mps2 * factor,
                ..p.clone()
            }),
            Profile::Step(p) => Profile::Step(Step {
                accel_mps2: p.accel_mps2 * factor,
                ..p.clone()
            }),
            Profile::Samples(p) => Profile::Samples(Samples {
                time_s: p.time_s.clone(),
                accel_mps2: p.accel_mps2.iter().map(|a| a * factor).collect(),
            }),
        }
    }

    /// Name of the profile kind as written in scenario files.
    pub fn kind(&self) -> &'static str {
        match self {
            Profile::Trapezoid(_) => "trapezoid",
            Profile::Step(_) => "step",
            Profile::Samples(_) => "samples",
        }
    }
}

/// A named built-in profile.
#[derive(Debug, Clone)]
pub struct ProfilePreset {
    /// Name used in scenario files (`profile.name` with `kind = "preset"`).
    pub name: &'static str,
    /// The pulse.
    pub pulse: Trapezoid,
    /// One line on what it is.
    pub description: &'static str,
    /// Where the numbers come from, and whether they are reconstructed.
    pub source: &'static str,
}

impl ProfilePreset {
    /// Looks a preset up by name.
    pub fn find(name: &str) -> Option<&'static ProfilePreset> {
        PROFILE_PRESETS.iter().find(|p| p.name == name)
    }

    /// The profile.
    pub fn profile(&self) -> Profile {
        Profile::Trapezoid(self.pulse.clone())
    }
}

/// The built-in profiles.
pub const PROFILE_PRESETS: &[ProfilePreset] = &[
    ProfilePreset {
        name: "report-low",
        pulse: Trapezoid {
            onset_s: 0.5,
            jerk_mps3: 1.0,
            peak_mps2: -2.6,
            hold_s: 2.0,
        },
        description:
            "the report's low-profile braking pulse (RECONSTRUCTED): gradual, 2.6 s to its peak",
        source:
            "reconstructed: the report gives no samples. Its text: gradual, takes long to reach \
                 its peak; balance lost ≈ 2.6 m/s² (§3.3); volunteer foot-off 3.2–3.4 s. We take \
                 peak −2.6 m/s² reached 2.6 s after a 0.5 s onset (jerk 1 m/s³), held 2 s",
    },
    ProfilePreset {
        name: "report-high",
        pulse: Trapezoid {
            onset_s: 0.0,
            jerk_mps3: 11.3,
            peak_mps2: -2.6,
            hold_s: 2.0,
        },
        description: "the report's high-profile braking pulse (RECONSTRUCTED): abrupt, high jerk",
        source:
            "reconstructed: the report gives no samples. Its text: abrupt, high jerk; volunteer \
                 foot-off 0.42–0.52 s. We take the same −2.6 m/s² peak at the 11.3 m/s³ jerk of \
                 Krašna et al. 2021's high pulse, from t = 0, held 2 s",
    },
    ProfilePreset {
        name: "bus-accel-1.5",
        pulse: Trapezoid {
            onset_s: 0.5,
            jerk_mps3: 5.6,
            peak_mps2: 1.5,
            hold_s: 2.0,
        },
        description: "bus pull-away, 1.5 m/s² at 5.6 m/s³",
        source: "Krašna et al. 2021 (Front Bioeng Biotechnol 9:680883) volunteer sled pulse; \
                 onset and hold: our choice",
    },
    ProfilePreset {
        name: "bus-accel-3.0",
        pulse: Trapezoid {
            onset_s: 0.5,
            jerk_mps3: 11.3,
            peak_mps2: 3.0,
            hold_s: 2.0,
        },
        description: "hard bus pull-away, 3.0 m/s² at 11.3 m/s³",
        source: "Krašna et al. 2021 volunteer sled pulse; onset and hold: our choice",
    },
    ProfilePreset {
        name: "bus-brake-1.0",
        pulse: Trapezoid {
            onset_s: 0.5,
            jerk_mps3: 3.7,
            peak_mps2: -1.0,
            hold_s: 2.0,
        },
        description: "normal bus braking, −1.0 m/s²",
        source: "peak: Krašna et al. 2021 braking pulse; jerk: our choice, the same 0.27 s rise \
                 as their acceleration pulses (their braking jerk is not in our references)",
    },
    ProfilePreset {
        name: "bus-brake-2.5",
        pulse: Trapezoid {
            onset_s: 0.5,
            jerk_mps3: 9.3,
            peak_mps2: -2.5,
            hold_s: 2.0,
        },
        description: "hard bus braking, −2.5 m/s²",
        source: "peak: Krašna et al. 2021 braking pulse, also the top of Karekla & Tyler 2018's \
                 in-service range; jerk: our choice, 0.27 s rise as their acceleration pulses",
    },
];
