//! The safe operating envelope: for each jerk, the largest peak acceleration of a
//! trapezoid pulse that keeps a passenger — or a given share of a population —
//! balanced, for braking and acceleration, facing forward and backward; or, with the
//! pulse in the lateral channel ([`EnvelopeSpec::channel`]), for the floor pushed to
//! the left and to the right.
//!
//! Method: bisection on the peak magnitude in \[0, `max_peak_mps2`\] until the
//! bracket is narrower than [`PEAK_TOLERANCE_MPS2`] (0.01 m/s²); the answer is the
//! bracket's lower end, a peak at which the criterion was *seen* to hold. The pulse
//! keeps the base scenario's onset and hold; the run length is re-derived for each
//! peak when the scenario does not fix `duration_s`. A population is a fixed sample
//! (passengers 0..n of the seed, the same passengers at every peak: common random
//! numbers), with every passenger's facing forced to the curve's. Bisection assumes
//! that whoever keeps balance at a peak also keeps it at every smaller peak of the
//! same jerk (true of every case we checked, not proven); where that fails the
//! answer is still a peak that holds, but not necessarily the largest.

use crate::batch::lanes::{run_in_blocks, Engine, BLOCK_CASES};
use crate::batch::population::{Person, Population};
use crate::batch::sweep::{CaseResult, CASE_OPTIONS};
use crate::files::scenario_file::LoadedScenario;
use crate::model::passenger::Facing;
use crate::model::profile::{Channel, Profile, Step, Trapezoid};
use crate::model::scenario::Scenario;
use crate::sim::error::SimulationError;
use crate::sim::simulation::{simulate_with, RunHooks, Workspace};
use rayon::prelude::*;
use std::sync::atomic::AtomicBool;

/// Bisection stops when the bracket is narrower than this \[m/s²\].
pub const PEAK_TOLERANCE_MPS2: f64 = 0.01;

/// Braking (negative acceleration) or pulling away (positive), and for a lateral
/// envelope the floor pushed to the vehicle's left (positive) or right.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Motion {
    /// a < 0.
    Braking,
    /// a > 0.
    Acceleration,
    /// Lateral a > 0: the floor accelerates to the vehicle's left (a left turn).
    ToLeft,
    /// Lateral a < 0: to the vehicle's right.
    ToRight,
}

impl Motion {
    /// Name used in output.
    pub fn name(self) -> &'static str {
        match self {
            Motion::Braking => "braking",
            Motion::Acceleration => "acceleration",
            Motion::ToLeft => "to-left",
            Motion::ToRight => "to-right",
        }
    }

    fn sign(self) -> f64 {
        match self {
            Motion::Braking | Motion::ToRight => -1.0,
            Motion::Acceleration | Motion::ToLeft => 1.0,
        }
    }

    /// The two motions of a channel's envelope.
    pub fn of(channel: Channel) -> [Motion; 2] {
        match channel {
            Channel::Longitudinal => [Motion::Braking, Motion::Acceleration],
            Channel::Lateral => [Motion::ToLeft, Motion::ToRight],
        }
    }
}

/// One point of an envelope curve.
#[derive(Debug, Clone, PartialEq)]
pub struct EnvelopePoint {
    /// Jerk \[m/s³\].
    pub jerk_mps3: f64,
    /// Braking or acceleration.
    pub motion: Motion,
    /// Facing direction.
    pub facing: Facing,
    /// Largest peak magnitude found safe \[m/s²\] (the bracket's lower end).
    pub max_peak_mps2: f64,
    /// Smallest peak magnitude found unsafe \[m/s²\] (`None`: safe up to the cap).
    pub unsafe_peak_mps2: Option<f64>,
    /// Share of the passengers balanced at `max_peak_mps2`.
    pub share_balanced: f64,
    /// Simulations run for this point.
    pub simulations: u64,
    /// Why the point could not be found: a case that could not be simulated (its
    /// message). The bracket then holds what was found before it.
    pub error: Option<String>,
}

/// Who must keep balance.
#[derive(Debug, Clone)]
pub enum Subjects {
    /// The base scenario's passenger.
    One,
    /// A fixed sample of a population, of which `share` must keep balance.
    Sample {
        /// The passengers (drawn once).
        people: Vec<Person>,
        /// Required share balanced, 0 < share ≤ 1.
        share: f64,
    },
}

impl Subjects {
    /// Passengers 0..n of `seed` from `population`.
    pub fn sample(population: &Population, seed: u64, n: u64, share: f64) -> Subjects {
        Subjects::Sample {
            people: (0..n).map(|i| population.draw(seed, i)).collect(),
            share,
        }
    }
}

/// What an envelope is computed over.
#[derive(Debug, Clone)]
pub struct EnvelopeSpec {
    /// The base scenario; its profile must be a trapezoid.
    pub base: Scenario,
    /// Re-derive the run length for each pulse (the scenario does not fix it).
    pub rederive_duration: bool,
    /// Jerks \[m/s³\].
    pub jerks: Vec<f64>,
    /// Largest peak magnitude searched \[m/s²\].
    pub max_peak_mps2: f64,
    /// Which channel the pulse is in: longitudinal (the base's profile), or lateral
    /// (`envelope --lateral`: the pulse in `[lateral]`, with the base trapezoid's
    /// onset and hold, and no longitudinal acceleration).
    pub channel: Channel,
}

impl EnvelopeSpec {
    /// The envelope spec of a loaded scenario, as `upright envelope` builds it: the
    /// scenario as resolved (a preset profile, with any overrides, is already its
    /// trapezoid), the run length re-derived per pulse unless the scenario fixes
    /// `duration_s`. Check it with [`check`].
    pub fn of(loaded: &LoadedScenario, jerks: Vec<f64>, max_peak_mps2: f64) -> EnvelopeSpec {
        EnvelopeSpec {
            base: loaded.scenario.clone(),
            rederive_duration: !loaded.table.contains_key("duration_s"),
            jerks,
            max_peak_mps2,
            channel: Channel::Longitudinal,
        }
    }
}

/// Why an envelope cannot be computed.
pub fn check(spec: &EnvelopeSpec) -> Result<(), String> {
    if shape(spec).is_none() {
        return Err(format!(
            "the scenario's profile is `{}`; the envelope varies a trapezoid's jerk and peak. Fix: use [profile] kind = \"trapezoid\" or a profile preset",
            spec.base.profile.kind()
        ));
    }
    if !(spec.max_peak_mps2 > PEAK_TOLERANCE_MPS2 && spec.max_peak_mps2.is_finite()) {
        return Err(format!(
            "--max-peak {} must be a number above {PEAK_TOLERANCE_MPS2}",
            spec.max_peak_mps2
        ));
    }
    if let Some(j) = spec.jerks.iter().find(|j| !(**j > 0.0 && j.is_finite())) {
        return Err(format!("jerk {j} must be greater than 0"));
    }
    Ok(())
}

/// The trapezoid whose onset and hold the envelope's pulses keep: the base's
/// `[lateral]` one for a lateral envelope when it has one, else its `[profile]`'s.
fn shape(spec: &EnvelopeSpec) -> Option<&Trapezoid> {
    match (spec.channel, &spec.base.lateral, &spec.base.profile) {
        (Channel::Lateral, Some(Profile::Trapezoid(t)), _) => Some(t),
        (_, _, Profile::Trapezoid(t)) => Some(t),
        _ => None,
    }
}

/// The two facings of an envelope's curves: forward and backward for braking and
/// acceleration; for a lateral envelope forward (a lateral push is then frontal;
/// backward is its mirror image) and facing the left wall, 90° (the push is then
/// sagittal, towards the heels or the toes).
pub fn facings(channel: Channel) -> [Facing; 2] {
    match channel {
        Channel::Longitudinal => [Facing::Forward, Facing::Backward],
        Channel::Lateral => [Facing::Forward, Facing::Degrees(90.0)],
    }
}

/// The scenario of one pulse, facing `facing`: the pulse in the envelope's
/// channel, nothing in the other (a base's other channel is dropped), the base's
/// facing replaced.
pub fn pulse_scenario(
    spec: &EnvelopeSpec,
    base: &Scenario,
    jerk: f64,
    peak: f64,
    facing: Facing,
) -> Scenario {
    let mut s = base.clone();
    if let Some(t) = shape(spec) {
        let pulse = Profile::Trapezoid(Trapezoid {
            jerk_mps3: jerk,
            peak_mps2: peak,
            ..t.clone()
        });
        match spec.channel {
            Channel::Longitudinal => {
                s.profile = pulse;
                s.lateral = None;
            }
            Channel::Lateral => {
                s.profile = Profile::Step(Step {
                    onset_s: 0.0,
                    accel_mps2: 0.0,
                    duration_s: None,
                });
                s.lateral = Some(pulse);
            }
        }
    }
    if spec.rederive_duration {
        s.duration_s = s.default_duration();
    }
    s.passenger.facing = facing;
    s
}

/// Why [`holds`] has no answer.
enum NoAnswer {
    /// The cancellation flag was raised: a run stopped, or did not start.
    Cancelled,
    /// A case could not be simulated: its message.
    Error(String),
}

/// Whether the subjects keep balance at this pulse; returns (ok, share balanced,
/// simulations), or the first case's error if any case could not be simulated (an
/// error is never counted as "lost balance"). Every run stops when `cancel` is
/// raised (and one started after does not run).
fn holds(
    spec: &EnvelopeSpec,
    subjects: &Subjects,
    (jerk, peak, facing): (f64, f64, Facing),
    cancel: Option<&AtomicBool>,
) -> Result<(bool, f64, u64), NoAnswer> {
    let balanced = |ws: &mut Workspace, s: &Scenario| {
        let hooks = RunHooks { cancel, rows: None };
        match simulate_with(ws, s, &CASE_OPTIONS, hooks) {
            Ok(r) => Ok(CaseResult::of(&r).foot_off_s().is_none()),
            Err(SimulationError::Cancelled { .. }) => Err(NoAnswer::Cancelled),
            Err(e) => Err(NoAnswer::Error(e.to_string())),
        }
    };
    match subjects {
        Subjects::One => {
            let s = pulse_scenario(spec, &spec.base, jerk, peak, facing);
            let ok = balanced(&mut Workspace::default(), &s)?;
            Ok(subjects.verdict(u64::from(ok)))
        }
        Subjects::Sample { people, .. } => {
            let results: Vec<Result<bool, NoAnswer>> = people
                .par_iter()
                .map_init(Workspace::default, |ws, p| {
                    balanced(
                        ws,
                        &pulse_scenario(spec, &p.scenario(&spec.base), jerk, peak, facing),
                    )
                })
                .collect();
            if results
                .iter()
                .any(|r| matches!(r, Err(NoAnswer::Cancelled)))
            {
                return Err(NoAnswer::Cancelled);
            }
            let mut kept = 0u64;
            for r in results {
                kept += u64::from(r?);
            }
            Ok(subjects.verdict(kept))
        }
    }
}

/// One envelope point by bisection.
pub fn bisect(
    spec: &EnvelopeSpec,
    subjects: &Subjects,
    jerk: f64,
    motion: Motion,
    facing: Facing,
) -> EnvelopePoint {
    bisect_with(spec, subjects, jerk, motion, facing, None).expect("nothing cancels it")
}

/// [`bisect`], stopped when `cancel` is raised: then `None` (every run in flight
/// stops within a fraction of a second, and no new one starts). Its runs are the
/// scalar engine's, one pulse at a time ([`envelope_with`] runs many points' steps
/// side by side on the lane engine, with the same answers).
pub fn bisect_with(
    spec: &EnvelopeSpec,
    subjects: &Subjects,
    jerk: f64,
    motion: Motion,
    facing: Facing,
    cancel: Option<&AtomicBool>,
) -> Option<EnvelopePoint> {
    let mut search = Search::new(jerk, motion, facing);
    while let Some(peak) = search.next_peak(spec) {
        match holds(spec, subjects, (jerk, motion.sign() * peak, facing), cancel) {
            Ok(answer) => search.record(spec, Ok(answer)),
            Err(NoAnswer::Cancelled) => return None,
            Err(NoAnswer::Error(e)) => search.record(spec, Err(e)),
        }
    }
    search.point()
}

/// One point's bisection as data: the peak it needs tried next and what it makes
/// of the answer, so that many points can run their steps side by side.
#[derive(Debug, Clone)]
struct Search {
    jerk: f64,
    motion: Motion,
    facing: Facing,
    phase: Phase,
    /// The bracket: `lo` seen to hold, `hi` seen to fail \[m/s²\].
    lo: f64,
    hi: f64,
    /// Share balanced at `lo` (NaN until a peak above 0 held).
    share_lo: f64,
    sims: u64,
}

/// Where a [`Search`] is.
#[derive(Debug, Clone)]
enum Phase {
    /// Trying the cap.
    Cap,
    /// Bisecting the bracket.
    Bisect,
    /// No peak above 0 held: trying no pulse at all.
    Zero,
    /// The answer.
    Done(EnvelopePoint),
}

impl Search {
    fn new(jerk: f64, motion: Motion, facing: Facing) -> Search {
        Search {
            jerk,
            motion,
            facing,
            phase: Phase::Cap,
            lo: 0.0,
            hi: f64::NAN,
            share_lo: f64::NAN,
            sims: 0,
        }
    }

    fn make(&self, lo: f64, hi: Option<f64>, share: f64, error: Option<String>) -> Phase {
        Phase::Done(EnvelopePoint {
            jerk_mps3: self.jerk,
            motion: self.motion,
            facing: self.facing,
            max_peak_mps2: lo,
            unsafe_peak_mps2: hi,
            share_balanced: share,
            simulations: self.sims,
            error,
        })
    }

    /// The peak magnitude to try next \[m/s²\]; `None` when the point is found.
    fn next_peak(&self, spec: &EnvelopeSpec) -> Option<f64> {
        match self.phase {
            Phase::Cap => Some(spec.max_peak_mps2),
            Phase::Bisect => Some(0.5 * (self.lo + self.hi)),
            Phase::Zero => Some(0.0),
            Phase::Done(_) => None,
        }
    }

    /// Takes the answer at [`Search::next_peak`]: (whether the subjects held, the
    /// share balanced, simulations run), or the message of a case that could not
    /// be simulated (the point then ends with what was found before it).
    fn record(&mut self, spec: &EnvelopeSpec, answer: Result<(bool, f64, u64), String>) {
        let (ok, share) = match answer {
            Ok((ok, share, n)) => {
                self.sims += n;
                (ok, share)
            }
            Err(e) => {
                self.phase = match self.phase {
                    Phase::Cap => self.make(0.0, None, f64::NAN, Some(e)),
                    Phase::Bisect => self.make(self.lo, Some(self.hi), self.share_lo, Some(e)),
                    _ => self.make(0.0, Some(self.hi), f64::NAN, Some(e)),
                };
                return;
            }
        };
        match self.phase {
            Phase::Cap if ok => self.phase = self.make(spec.max_peak_mps2, None, share, None),
            Phase::Cap => {
                (self.lo, self.hi) = (0.0, spec.max_peak_mps2);
                self.after_step();
            }
            Phase::Bisect => {
                let mid = 0.5 * (self.lo + self.hi);
                if ok {
                    self.lo = mid;
                    self.share_lo = share;
                } else {
                    self.hi = mid;
                }
                self.after_step();
            }
            Phase::Zero => {
                self.share_lo = share;
                self.phase = if ok {
                    self.make(self.lo, Some(self.hi), share, None)
                } else {
                    // Balance is lost even without a pulse (e.g. a tilted initial
                    // state): unsafe at every peak, said as the smallest unsafe
                    // peak being 0.
                    self.make(0.0, Some(0.0), share, None)
                };
            }
            Phase::Done(_) => {}
        }
    }

    /// Bisects on while the bracket is wider than the tolerance; then the answer,
    /// or the check of 0 when no peak above it held.
    fn after_step(&mut self) {
        self.phase = if self.hi - self.lo > PEAK_TOLERANCE_MPS2 {
            Phase::Bisect
        } else if self.share_lo.is_nan() {
            Phase::Zero
        } else {
            self.make(self.lo, Some(self.hi), self.share_lo, None)
        };
    }

    fn point(self) -> Option<EnvelopePoint> {
        match self.phase {
            Phase::Done(p) => Some(p),
            _ => None,
        }
    }
}

/// Every point: for each jerk, braking and acceleration (to the left and to the
/// right for a lateral envelope), at the channel's two [`facings`] (in that order),
/// on the current rayon pool and the default [`Engine`].
pub fn envelope(spec: &EnvelopeSpec, subjects: &Subjects) -> Vec<EnvelopePoint> {
    envelope_with(spec, subjects, Engine::default(), None)
        .into_iter()
        .map(|p| p.expect("nothing cancels it"))
        .collect()
}

/// [`envelope`] on `engine`, stopped when `cancel` is raised: the points it did not
/// finish are `None` (the runs in flight stop within a fraction of a second, no
/// new one starts). The points' bisections run side by side: each round takes
/// every unfinished point's next pulse for every subject and runs them together
/// (docs/sweeps.md). Since the points advance together, most of them finish in
/// the last rounds: a stopped envelope has few points.
pub fn envelope_with(
    spec: &EnvelopeSpec,
    subjects: &Subjects,
    engine: Engine,
    cancel: Option<&AtomicBool>,
) -> Vec<Option<EnvelopePoint>> {
    let mut searches: Vec<Search> = spec
        .jerks
        .iter()
        .flat_map(|&j| {
            Motion::of(spec.channel)
                .into_iter()
                .flat_map(move |m| facings(spec.channel).into_iter().map(move |f| (j, m, f)))
        })
        .map(|(j, m, f)| Search::new(j, m, f))
        .collect();
    let people = match subjects {
        Subjects::One => None,
        Subjects::Sample { people, .. } => Some(people),
    };
    // Cases per point and round: the subjects.
    let per = people.map_or(1, |p| p.len() as u64);
    let threads = rayon::current_num_threads().max(1) as u64;
    let mut cancelled = vec![false; searches.len()];
    loop {
        // This round's points and their signed peaks; case i is point i / per's
        // pulse for subject i % per, its scenario built only when it runs.
        let active: Vec<(usize, f64)> = searches
            .iter()
            .enumerate()
            .filter_map(|(k, s)| s.next_peak(spec).map(|p| (k, s.motion.sign() * p)))
            .collect();
        if active.is_empty() {
            break;
        }
        let total = active.len() as u64 * per;
        // Per point: (kept, the first error in subject order, a case stopped).
        let mut tally: Vec<(u64, Option<String>, bool)> = vec![(0, None, false); active.len()];
        let done = run_in_blocks(
            None,
            engine,
            // Blocks small enough to spread a small round over every thread.
            (
                total,
                ROUND_CHUNK_CASES,
                total.div_ceil(4 * threads).min(BLOCK_CASES),
            ),
            cancel,
            |i| {
                let (k, peak) = active[(i / per) as usize];
                let s = &searches[k];
                let base = match people {
                    None => spec.base.clone(),
                    Some(p) => p[(i % per) as usize].scenario(&spec.base),
                };
                (Ok(pulse_scenario(spec, &base, s.jerk, peak, s.facing)), ())
            },
            |_, (), r| r.map(|r| r.map(|c| c.foot_off_s().is_none())),
            |start, rows| {
                for (j, a) in rows.into_iter().enumerate() {
                    let (kept, err, stop) = &mut tally[((start + j as u64) / per) as usize];
                    match a {
                        Some(Ok(b)) => *kept += u64::from(b),
                        Some(Err(e)) => {
                            err.get_or_insert(e);
                        }
                        None => *stop = true,
                    }
                }
                true
            },
        );
        for (&(k, _), (kept, err, stop)) in active.iter().zip(tally) {
            // A case the flag stopped (or never started): the point has no answer.
            if stop || done < total {
                cancelled[k] = true;
                continue;
            }
            let answer = match err {
                Some(e) => Err(e),
                None => Ok(subjects.verdict(kept)),
            };
            searches[k].record(spec, answer);
        }
        if cancelled.iter().any(|&c| c) {
            break;
        }
    }
    searches
        .into_iter()
        .zip(cancelled)
        .map(|(s, c)| if c { None } else { s.point() })
        .collect()
}

/// Cases per chunk of one round of [`envelope_with`]: its answers are tallied
/// per point as each chunk comes back, so a round holds one chunk's results.
const ROUND_CHUNK_CASES: u64 = 8192;

impl Subjects {
    /// Whether `kept` of the subjects balanced is enough: (ok, share balanced,
    /// subjects). One passenger must keep balance; a sample needs its share.
    fn verdict(&self, kept: u64) -> (bool, f64, u64) {
        match self {
            Subjects::One => (kept == 1, kept as f64, 1),
            Subjects::Sample { people, share } => {
                let n = people.len() as u64;
                let f = kept as f64 / n.max(1) as f64;
                // Integer comparison: kept ≥ ⌈share·n⌉, no rounding surprises.
                let needed = (share * n as f64 - 1e-9).ceil().max(0.0) as u64;
                (kept >= needed, f, n)
            }
        }
    }
}
