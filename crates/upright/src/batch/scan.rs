//! Scanning fleet logs: split hours of acceleration into events where the vehicle
//! departs from its running baseline, and simulate passengers through each event
//! (docs/scan.md).
//!
//! The pipeline, one row at a time ([`Scanner::push`]), memory bounded by the
//! longest event ([`ScanSettings::max_event_s`]), never by the log:
//!
//! 1. **Segments.** A new segment starts where the vehicle ID changes, where the
//!    clock repeats or goes back, and after a gap longer than
//!    [`ScanSettings::max_gap_s`]. An event open there is closed ([`Cut`]). A new
//!    trip, driver or route ID on the same vehicle does not break the signal: the
//!    events after it carry the new IDs.
//!    Observed time (for events per hour) is summed per ID over the steps inside
//!    segments ([`Exposure`]).
//! 2. **Smoothing.** A centred moving average over [`ScanSettings::smooth_s`].
//! 3. **Baseline.** An exponential running mean of the smoothed longitudinal
//!    acceleration (time constant [`ScanSettings::baseline_time_constant_s`]),
//!    frozen during events: a grade or a sensor offset is absorbed, a manoeuvre is not.
//! 4. **Events.** An event starts when the smoothed acceleration departs from the
//!    baseline by [`ScanSettings::threshold_mps2`]; its start is the last sample
//!    before that within [`ScanSettings::end_threshold_mps2`] of the baseline (the
//!    onset, not the crossing). It ends when the departure stays below
//!    `end_threshold_mps2` for [`ScanSettings::end_quiet_s`].
//! 5. **Simulation.** Each event becomes a scenario ([`event_scenario`], the one
//!    place an event window becomes a profile): a gentle settling ramp from rest to
//!    the acceleration at the start of the lead-in, the lead-in, the event and its
//!    quiet tail, so the passenger enters the event from the preceding steady state.

use crate::batch::population::{wilson, Population, Z_95};
use crate::batch::sweep::{run_case_with, CaseError, CaseResult};
use crate::files::fleet_log::{FleetRow, ID_COLUMNS, ID_KINDS};
use crate::model::profile::{Profile, Samples};
use crate::model::scenario::Scenario;
use crate::sim::simulation::Workspace;
use rayon::prelude::*;
use std::collections::{HashMap, VecDeque};
use std::sync::atomic::AtomicBool;

/// How events are found and simulated. Every default is documented with its
/// reason (docs/scan.md, "Settings").
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ScanSettings {
    /// Width of the centred moving average \[s\].
    pub smooth_s: f64,
    /// Time constant of the running baseline \[s\].
    pub baseline_time_constant_s: f64,
    /// Departure from the baseline that starts an event \[m/s²\].
    pub threshold_mps2: f64,
    /// Departure below which the vehicle counts as back to steady \[m/s²\].
    pub end_threshold_mps2: f64,
    /// How long the departure must stay below `end_threshold_mps2` to end an event
    /// \[s\]; this quiet tail is simulated too.
    pub end_quiet_s: f64,
    /// Log kept before an event's start and simulated with it \[s\].
    pub lead_in_s: f64,
    /// Synthetic ramp from rest to the lead-in's first acceleration \[s\].
    pub settle_s: f64,
    /// Longest event \[s\]: a longer one is closed there ([`Cut::Long`]).
    pub max_event_s: f64,
    /// Longest step between samples inside one segment \[s\].
    pub max_gap_s: f64,
    /// Time base of the jerk \[s\]: slope of the smoothed acceleration over it.
    pub jerk_window_s: f64,
    /// Sample interval of the simulated profile \[s\].
    pub resample_s: f64,
    /// Integration step of the event runs \[s\], shortened to each passenger's
    /// feedback delay where that is shorter; `None`: the scenario's own
    /// `time_step_s` (the CLI passes `None` when the scenario sets it).
    pub time_step_s: Option<f64>,
}

/// Default event threshold \[m/s²\]: 0.5. Our choice: half of everyday 1.0 m/s²
/// service braking (docs/validation.md), above the ±0.3 m/s² of speed keeping in
/// traffic (docs/scan.md, "Settings") and 20× the smoothed sensor noise of the
/// generated fleet (0.1 m/s² raw, ≈ 0.025 m/s² after 0.2 s).
pub const THRESHOLD_DEFAULT_MPS2: f64 = 0.5;

/// Default longest step between samples inside one segment \[s\]: 0.5. Our choice:
/// 5 samples at 10 Hz, the slowest telematics rate in common use. A slower log (1 Hz
/// GPS speed) needs a longer one (`upright scan --max-gap`).
pub const MAX_GAP_DEFAULT_S: f64 = 0.5;

impl Default for ScanSettings {
    fn default() -> Self {
        ScanSettings {
            // Our choice: removes engine and road vibration (≥ 5 Hz), keeps the
            // ramps of braking (≥ 0.3 s at ≤ 10 m/s³).
            smooth_s: 0.2,
            // Our choice: a grade changes over tens of seconds, a manoeuvre in a few.
            baseline_time_constant_s: 10.0,
            threshold_mps2: THRESHOLD_DEFAULT_MPS2,
            // Our choice: half the threshold (hysteresis, so noise does not split events).
            end_threshold_mps2: 0.25,
            // Our choice: the body settles within about 1 s of the end of a pulse.
            end_quiet_s: 1.0,
            // Our choice: 12 feedback delays (0.082 s) and 16 activation time
            // constants (0.064 s) of the default model, so the state at the onset is
            // the one the log's own lead-in gives, not the start's.
            lead_in_s: 1.0,
            // Our choice: the departure at the lead-in's start is near 0 (the baseline
            // is removed), except for an event at a segment's start; a 0.5 s ramp to
            // it instead of a step. Each simulated second costs ≈ 30 µs a passenger.
            settle_s: 0.5,
            // Our choice: a stop from 50 km/h at 0.5 m/s² lasts 28 s; a departure
            // held longer is a new steady state, and the baseline restarts there.
            max_event_s: 30.0,
            max_gap_s: MAX_GAP_DEFAULT_S,
            // Our choice: 5× the smoothing step at 100 Hz, short against a ramp.
            jerk_window_s: 0.1,
            // Our choice: 100 Hz, the rate of the logs we expect.
            resample_s: 0.01,
            // Our choice: the resampled log's interval. Steps end on every sample
            // (and, for a law that needs them, on its delayed copies; the calibrated
            // default gets none: docs/model.md, "Numerical method"). Against a
            // 0.5 ms scan the foot-off times move by 3.9e-7 s, the losses are the
            // same; 5 ms would cost 1.8× the instructions for 3.1e-8 s (docs/scan.md,
            // "How each event is simulated").
            time_step_s: Some(0.01),
        }
    }
}

impl ScanSettings {
    /// Checks the values; the message names the field, the value and the fix.
    pub fn validate(&self) -> Result<(), String> {
        let positive = [
            ("smooth_s", self.smooth_s),
            ("baseline_time_constant_s", self.baseline_time_constant_s),
            ("threshold_mps2", self.threshold_mps2),
            ("end_threshold_mps2", self.end_threshold_mps2),
            ("end_quiet_s", self.end_quiet_s),
            ("max_event_s", self.max_event_s),
            ("max_gap_s", self.max_gap_s),
            ("jerk_window_s", self.jerk_window_s),
            ("resample_s", self.resample_s),
            ("time_step_s", self.time_step_s.unwrap_or(1.0)),
        ];
        for (name, v) in positive {
            if !(v.is_finite() && v > 0.0) {
                return Err(format!("{name} = {v}: must be a finite number > 0"));
            }
        }
        for (name, v) in [("lead_in_s", self.lead_in_s), ("settle_s", self.settle_s)] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(format!("{name} = {v}: must be a finite number ≥ 0"));
            }
        }
        if self.end_threshold_mps2 > self.threshold_mps2 {
            return Err(format!(
                "end_threshold_mps2 = {} is above threshold_mps2 = {}: an event would end before it starts; give an end threshold at most the threshold",
                self.end_threshold_mps2, self.threshold_mps2
            ));
        }
        Ok(())
    }
}

/// A sample after smoothing.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Smoothed {
    t: f64,
    long: f64,
    /// NaN when the log has no lateral sample in the window.
    lat: f64,
}

/// Why an event was closed before the vehicle was steady again.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Cut {
    /// A gap in the samples longer than [`ScanSettings::max_gap_s`].
    Gap,
    /// The clock repeated or went back.
    ClockJump,
    /// The vehicle ID changed.
    IdChange,
    /// Longer than [`ScanSettings::max_event_s`].
    Long,
    /// The log ended.
    EndOfLog,
}

impl Cut {
    /// The name in outputs.
    pub fn name(self) -> &'static str {
        match self {
            Cut::Gap => "gap",
            Cut::ClockJump => "clock-jump",
            Cut::IdChange => "id-change",
            Cut::Long => "long",
            Cut::EndOfLog => "end-of-log",
        }
    }
}

/// Which way the vehicle departed from its baseline.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EventKind {
    /// Below the baseline.
    Braking,
    /// Above the baseline.
    Accelerating,
}

impl EventKind {
    /// The name in outputs.
    pub fn name(self) -> &'static str {
        match self {
            EventKind::Braking => "braking",
            EventKind::Accelerating => "accelerating",
        }
    }
}

/// One event: its window of smoothed samples and its figures.
#[derive(Debug, Clone, PartialEq)]
pub struct Event {
    /// Which log it came from (the index the caller gave [`Scanner::push`]).
    pub source: usize,
    /// Vehicle, trip, driver and route IDs ([`ID_COLUMNS`]; "" when absent).
    pub ids: [String; ID_KINDS],
    /// Start of the window: `start_s` − lead-in (shorter after a segment start) \[s\].
    pub window_start_s: f64,
    /// Onset \[s\], in the log's clock.
    pub start_s: f64,
    /// Back to steady \[s\] (or where the event was cut).
    pub end_s: f64,
    /// The baseline the departure is measured from \[m/s²\].
    pub baseline_mps2: f64,
    /// Braking or accelerating.
    pub kind: EventKind,
    /// The smoothed longitudinal acceleration at its largest departure \[m/s²\] (signed).
    pub peak_long_mps2: f64,
    /// The smoothed lateral acceleration of largest magnitude \[m/s²\] (signed), if logged.
    pub peak_lat_mps2: Option<f64>,
    /// The jerk of largest magnitude \[m/s³\] (signed).
    pub peak_jerk_mps3: f64,
    /// Speed at the onset \[m/s\], if logged.
    pub speed_start_mps: Option<f64>,
    /// Closed early, and why.
    pub cut: Option<Cut>,
    /// Sample times of the window \[s\], increasing.
    pub time_s: Vec<f64>,
    /// Smoothed longitudinal acceleration \[m/s²\].
    pub long_mps2: Vec<f64>,
    /// Smoothed lateral acceleration \[m/s²\] (NaN where not logged).
    pub lat_mps2: Vec<f64>,
}

impl Event {
    /// The end of the window (the quiet tail included) \[s\].
    pub fn window_end_s(&self) -> f64 {
        *self.time_s.last().expect("an event has samples")
    }

    /// A time of the event's simulation (see [`event_scenario`]) in the log's clock.
    pub fn log_time_s(&self, sim_s: f64, settings: &ScanSettings) -> f64 {
        sim_s - settings.settle_s + self.window_start_s
    }

    fn figures(&mut self, settings: &ScanSettings) {
        let (mut peak_dev, mut peak_long) = (0.0f64, 0.0);
        let (mut peak_lat, mut peak_jerk) = (None::<f64>, 0.0f64);
        let mut j = 0;
        for i in 0..self.time_s.len() {
            let t = self.time_s[i];
            if t < self.start_s || t > self.end_s {
                continue;
            }
            let dev = self.long_mps2[i] - self.baseline_mps2;
            if dev.abs() > peak_dev.abs() {
                (peak_dev, peak_long) = (dev, self.long_mps2[i]);
            }
            let lat = self.lat_mps2[i];
            if lat.is_finite() && peak_lat.is_none_or(|p| lat.abs() > p.abs()) {
                peak_lat = Some(lat);
            }
            while j + 1 < i && t - self.time_s[j + 1] >= settings.jerk_window_s {
                j += 1;
            }
            let dt = t - self.time_s[j];
            if dt >= settings.jerk_window_s {
                let jerk = (self.long_mps2[i] - self.long_mps2[j]) / dt;
                if jerk.abs() > peak_jerk.abs() {
                    peak_jerk = jerk;
                }
            }
        }
        self.kind = if peak_dev < 0.0 {
            EventKind::Braking
        } else {
            EventKind::Accelerating
        };
        self.peak_long_mps2 = peak_long;
        self.peak_lat_mps2 = peak_lat;
        self.peak_jerk_mps3 = peak_jerk;
    }
}

/// The scenario of one event for one passenger: `base` (passenger, model,
/// criteria, step) with its profile replaced by the event's window. **The one
/// place an event window becomes a [`Scenario`].**
///
/// The profile is the departure from the baseline, a(t) − baseline: the passenger
/// is taken to have adapted to the steady state before the event (a grade, a
/// sensor offset, a long steady acceleration), as people do by leaning into it.
/// The model cannot lean (lean weight 0, README "What the model does not
/// capture"), and with the baseline in the profile it predicts foot-off in the
/// steady state itself: a forward-facing 50th-percentile man reaches the heel in a
/// sustained 0.2 m/s² (a 2 % grade), before any event.
///
/// On the simulation's clock (0 = the settling ramp's start): 0 m/s² at 0, a
/// linear ramp to the window's first departure at [`ScanSettings::settle_s`],
/// then the window (lead-in, event, quiet tail) resampled every
/// [`ScanSettings::resample_s`]. The run lasts to the window's end.
/// [`Event::log_time_s`] maps a simulated time back to the log's clock.
///
/// A logged lateral channel goes into `[lateral]` on the same grid, also as its
/// departure from the steady state before the event (its first logged value in
/// the window; NaN samples read as that value), so the run is planar
/// (docs/model.md, § "The planar model"); a log without one gives a sagittal run.
pub fn event_scenario(base: &Scenario, event: &Event, settings: &ScanSettings) -> Scenario {
    let (t0, t1) = (event.window_start_s, event.window_end_s());
    let dt = settings.resample_s;
    let n = ((t1 - t0) / dt).floor() as usize + 1;
    let mut time_s = Vec::with_capacity(n + 1);
    let mut accel_mps2 = Vec::with_capacity(n + 1);
    if settings.settle_s > 0.0 {
        time_s.push(0.0);
        accel_mps2.push(0.0);
    }
    let ts = &event.time_s;
    let lat_baseline = event.lat_mps2.iter().copied().find(|a| a.is_finite());
    let mut lateral = Vec::new();
    if lat_baseline.is_some() && settings.settle_s > 0.0 {
        lateral.push(0.0);
    }
    let mut j = 0;
    for k in 0..n {
        let t = t0 + k as f64 * dt;
        while j + 2 < ts.len() && ts[j + 1] <= t {
            j += 1;
        }
        let at = |xs: &[f64]| {
            if ts.len() == 1 || t <= ts[j] {
                xs[j]
            } else {
                let w = ((t - ts[j]) / (ts[j + 1] - ts[j])).min(1.0);
                xs[j] + (xs[j + 1] - xs[j]) * w
            }
        };
        time_s.push(settings.settle_s + k as f64 * dt);
        accel_mps2.push(at(&event.long_mps2) - event.baseline_mps2);
        if let Some(b) = lat_baseline {
            let a = at(&event.lat_mps2);
            lateral.push(if a.is_finite() { a - b } else { 0.0 });
        }
    }
    // One sample (a one-sample window): a second, so the profile is valid.
    if time_s.len() < 2 {
        time_s.push(settings.settle_s + dt);
        accel_mps2.push(*accel_mps2.last().expect("one sample"));
        if let Some(&last) = lateral.last() {
            lateral.push(last);
        }
    }
    let duration_s = *time_s.last().expect("two samples");
    let time_s: crate::model::Series = time_s.into();
    let mut sc = Scenario {
        lateral: lat_baseline.map(|_| {
            Profile::Samples(Samples {
                time_s: time_s.clone(),
                accel_mps2: lateral.into(),
            })
        }),
        profile: Profile::Samples(Samples {
            time_s,
            accel_mps2: accel_mps2.into(),
        }),
        duration_s,
        ..base.clone()
    };
    if let Some(dt) = settings.time_step_s {
        sc.time_step_s = sc.step_within_delays(dt);
    }
    sc
}

// ------------------------------------------------------------------------ scanner

/// Observed time per ID \[s\], for events per hour.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Exposure {
    /// Per ID kind ([`ID_COLUMNS`]), seconds per ID.
    pub seconds: [HashMap<String, f64>; ID_KINDS],
    /// Every segment's time \[s\].
    pub total_s: f64,
}

impl Exposure {
    fn add(&mut self, ids: &[String; ID_KINDS], seconds: f64) {
        self.total_s += seconds;
        for (k, id) in ids.iter().enumerate() {
            if !id.is_empty() {
                *self.seconds[k].entry(id.clone()).or_insert(0.0) += seconds;
            }
        }
    }
}

/// Counts of what the scanner saw.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ScanStats {
    /// Rows read.
    pub rows: u64,
    /// Segments.
    pub segments: u64,
    /// Gaps longer than [`ScanSettings::max_gap_s`].
    pub gaps: u64,
    /// Times that repeated or went back.
    pub clock_jumps: u64,
    /// Events closed.
    pub events: u64,
}

/// An event being recorded.
#[derive(Debug)]
struct Open {
    event: Event,
    quiet_since: Option<f64>,
}

/// The state of one segment.
#[derive(Debug)]
struct Segment {
    ids: [String; ID_KINDS],
    source: usize,
    /// Time observed since the IDs' totals were last updated \[s\].
    pending_s: f64,
    start_t: f64,
    last_t: f64,
    last_speed: Option<f64>,
    /// Raw samples in the smoothing window.
    window: VecDeque<(f64, f64, f64)>,
    sums: (f64, f64, u32),
    baseline: Option<f64>,
    last_smoothed_t: f64,
    /// Smoothed samples before now, for lead-ins (while no event is open), with
    /// the speed and the baseline at their time.
    ring: VecDeque<(Smoothed, Option<f64>, f64)>,
    open: Option<Open>,
}

/// Finds events in fleet logs, one row at a time (module docs).
#[derive(Debug)]
pub struct Scanner {
    settings: ScanSettings,
    seg: Option<Segment>,
    /// Observed time per ID.
    pub exposure: Exposure,
    /// What was seen.
    pub stats: ScanStats,
}

/// Time a departure may take to grow from the end threshold to the threshold and
/// still find its onset in the ring \[s\]: our choice, 5 s (a ramp of 0.05 m/s³).
const ONSET_LOOKBACK_S: f64 = 5.0;

impl Scanner {
    /// A scanner with these settings (validated by the caller,
    /// [`ScanSettings::validate`]).
    pub fn new(settings: ScanSettings) -> Scanner {
        Scanner {
            settings,
            seg: None,
            exposure: Exposure::default(),
            stats: ScanStats::default(),
        }
    }

    /// The settings.
    pub fn settings(&self) -> &ScanSettings {
        &self.settings
    }

    /// Takes one row of log `source`; returns the event it closed, if any.
    pub fn push(&mut self, source: usize, row: &FleetRow) -> Option<Event> {
        self.stats.rows += 1;
        let mut closed = None;
        let t = row.time_s;
        let cut = match &self.seg {
            None => None,
            Some(s) if s.source != source => Some(Cut::EndOfLog),
            Some(s) if s.ids[0] != row.ids[0] => Some(Cut::IdChange),
            Some(s) if t <= s.last_t => {
                self.stats.clock_jumps += 1;
                Some(Cut::ClockJump)
            }
            Some(s) if t - s.last_t > self.settings.max_gap_s => {
                self.stats.gaps += 1;
                Some(Cut::Gap)
            }
            Some(_) => None,
        };
        if let Some(c) = cut {
            closed = self.end_segment(c);
        }
        let settings = self.settings;
        let seg = self.seg.get_or_insert_with(|| Segment {
            ids: row.ids.map(str::to_string),
            source,
            pending_s: 0.0,
            start_t: t,
            last_t: f64::NEG_INFINITY,
            last_speed: None,
            window: VecDeque::new(),
            sums: (0.0, 0.0, 0),
            baseline: None,
            last_smoothed_t: f64::NEG_INFINITY,
            ring: VecDeque::new(),
            open: None,
        });
        // A new trip, driver or route on the same vehicle: the same signal goes on
        // (trips change at stops, where the next pull-away starts at once); later
        // events and time count for the new IDs.
        if seg.ids.iter().zip(&row.ids).any(|(a, b)| a != b) {
            self.exposure
                .add(&seg.ids, std::mem::take(&mut seg.pending_s));
            seg.ids = row.ids.map(str::to_string);
        }
        if seg.last_t.is_finite() {
            // Summed here, added to the IDs' totals when they change or the
            // segment ends (a map lookup per row would cost more than the rest).
            seg.pending_s += t - seg.last_t;
        } else {
            self.stats.segments += 1;
        }
        seg.last_t = t;
        if row.speed_mps.is_some() {
            seg.last_speed = row.speed_mps;
        }
        // Smoothing: the window holds the samples of the last smooth_s.
        let lat = row.lat_mps2.unwrap_or(f64::NAN);
        seg.window.push_back((t, row.long_mps2, lat));
        seg.sums.0 += row.long_mps2;
        if lat.is_finite() {
            seg.sums.1 += lat;
            seg.sums.2 += 1;
        }
        while let Some(&(t_old, a, l)) = seg.window.front() {
            if t - t_old < settings.smooth_s {
                break;
            }
            seg.window.pop_front();
            seg.sums.0 -= a;
            if l.is_finite() {
                seg.sums.1 -= l;
                seg.sums.2 -= 1;
            }
        }
        let n = seg.window.len() as f64;
        let first_t = seg.window.front().expect("just pushed").0;
        let s = Smoothed {
            t: 0.5 * (first_t + t),
            long: seg.sums.0 / n,
            lat: if seg.sums.2 > 0 {
                seg.sums.1 / f64::from(seg.sums.2)
            } else {
                f64::NAN
            },
        };
        // A window whose first sample left as this one came has the same centre;
        // and the first smooth_s of a segment only fills the window (a baseline
        // started from one noisy sample would be off by the noise).
        if s.t <= seg.last_smoothed_t || t - seg.start_t < settings.smooth_s * 0.95 {
            return closed;
        }
        seg.last_smoothed_t = s.t;
        let speed = seg.last_speed;
        if let Some(e) = Self::detect(&settings, seg, s, speed) {
            self.stats.events += 1;
            debug_assert!(closed.is_none(), "one event closed per row");
            closed = Some(e);
        }
        closed
    }

    /// Ends the current log (or segment): closes an open event.
    pub fn finish(&mut self) -> Option<Event> {
        self.end_segment(Cut::EndOfLog)
    }

    fn end_segment(&mut self, cut: Cut) -> Option<Event> {
        let seg = self.seg.take()?;
        self.exposure.add(&seg.ids, seg.pending_s);
        let open = seg.open?;
        let mut e = open.event;
        e.cut = Some(cut);
        e.end_s = open.quiet_since.unwrap_or_else(|| e.window_end_s());
        e.figures(&self.settings);
        self.stats.events += 1;
        Some(e)
    }

    fn detect(
        settings: &ScanSettings,
        seg: &mut Segment,
        s: Smoothed,
        speed: Option<f64>,
    ) -> Option<Event> {
        let baseline = *seg.baseline.get_or_insert(s.long);
        if let Some(open) = &mut seg.open {
            let e = &mut open.event;
            e.time_s.push(s.t);
            e.long_mps2.push(s.long);
            e.lat_mps2.push(s.lat);
            let dev = s.long - e.baseline_mps2;
            if dev.abs() >= settings.end_threshold_mps2 {
                open.quiet_since = None;
            } else if open.quiet_since.is_none() {
                open.quiet_since = Some(s.t);
            }
            let quiet_end = open
                .quiet_since
                .filter(|&q| s.t - q >= settings.end_quiet_s);
            let long = s.t - e.start_s >= settings.max_event_s;
            if quiet_end.is_none() && !long {
                return None;
            }
            let mut open = seg.open.take().expect("open");
            let e = &mut open.event;
            match quiet_end {
                Some(q) => e.end_s = q,
                None => {
                    e.end_s = s.t;
                    e.cut = Some(Cut::Long);
                    // The new steady state.
                    seg.baseline = Some(s.long);
                }
            }
            e.figures(settings);
            // The quiet tail is the next event's lead-in.
            seg.ring.clear();
            let base = seg.baseline.expect("set above");
            let from = e.time_s.partition_point(|&t| t < e.end_s);
            for i in from..e.time_s.len() {
                let r = Smoothed {
                    t: e.time_s[i],
                    long: e.long_mps2[i],
                    lat: e.lat_mps2[i],
                };
                seg.ring.push_back((r, None, base));
            }
            return Some(open.event);
        }
        let dev = s.long - baseline;
        if dev.abs() >= settings.threshold_mps2 {
            // The onset: the last sample within the end threshold of the baseline;
            // the departure is measured from the baseline there.
            let quiet = seg
                .ring
                .iter()
                .rposition(|(r, _, b)| (r.long - b).abs() < settings.end_threshold_mps2);
            let (start_s, speed_start, baseline) = match quiet {
                Some(i) => {
                    let (r, v, b) = seg.ring[i];
                    (r.t, v.or(speed), b)
                }
                None => (seg.ring.front().map_or(s.t, |r| r.0.t), speed, baseline),
            };
            let from = seg
                .ring
                .iter()
                .position(|r| r.0.t >= start_s - settings.lead_in_s)
                .unwrap_or(seg.ring.len());
            let mut e = Event {
                source: seg.source,
                ids: seg.ids.clone(),
                window_start_s: s.t,
                start_s,
                end_s: s.t,
                baseline_mps2: baseline,
                kind: EventKind::Braking,
                peak_long_mps2: 0.0,
                peak_lat_mps2: None,
                peak_jerk_mps3: 0.0,
                speed_start_mps: speed_start,
                cut: None,
                time_s: Vec::new(),
                long_mps2: Vec::new(),
                lat_mps2: Vec::new(),
            };
            for r in seg
                .ring
                .iter()
                .skip(from)
                .map(|r| &r.0)
                .chain(std::iter::once(&s))
            {
                e.time_s.push(r.t);
                e.long_mps2.push(r.long);
                e.lat_mps2.push(r.lat);
            }
            e.window_start_s = e.time_s[0];
            seg.ring.clear();
            seg.baseline = Some(baseline);
            seg.open = Some(Open {
                event: e,
                quiet_since: None,
            });
            return None;
        }
        // Steady: the baseline follows, the ring keeps the lead-in.
        let dt = (s.t - seg.ring.back().map_or(s.t, |r| r.0.t)).max(0.0);
        let w = 1.0 - (-dt / settings.baseline_time_constant_s).exp();
        seg.ring.push_back((s, speed, baseline));
        seg.baseline = Some(baseline + (s.long - baseline) * w);
        let keep = settings.lead_in_s + ONSET_LOOKBACK_S;
        while seg.ring.front().is_some_and(|r| s.t - r.0.t > keep) {
            seg.ring.pop_front();
        }
        None
    }
}

// ------------------------------------------------------------------------ evaluation

/// The passengers simulated through every event.
#[derive(Debug, Clone)]
pub struct EventSubjects {
    /// Named passengers (e.g. `male-50th-forward`), each a full scenario whose
    /// profile [`event_scenario`] replaces.
    pub defaults: Vec<(String, Scenario)>,
    /// A population: the scenario its passengers are drawn around, the population,
    /// how many, and the seed (the same passengers at every event).
    pub population: Option<(Scenario, Population, u64, u64)>,
}

impl EventSubjects {
    /// Cases per event.
    pub fn cases(&self) -> u64 {
        self.defaults.len() as u64 + self.population.as_ref().map_or(0, |p| p.2)
    }
}

/// What one default passenger did in an event.
#[derive(Debug, Clone, PartialEq)]
pub struct PassengerOutcome {
    /// Foot-off \[s\] in the log's clock, if balance was lost.
    pub foot_off_s: Option<f64>,
    /// The largest share of the foot's support used: centre of pressure over the
    /// toe (or heel) distance, 1 when balance was lost.
    pub support_use: f64,
    /// Foot-off − the event's onset \[s\], if balance was lost (negative: in the lead-in).
    pub after_onset_s: Option<f64>,
    /// The case could not be simulated (the message).
    pub error: Option<CaseError>,
}

/// Time to foot-off after an event's onset below which a loss scores higher \[s\]:
/// 2. Our choice: about the time a standing passenger needs to notice the pulse,
/// reach and grip a handhold (a reaction of 0.2–0.3 s and a reach of about a
/// second); a loss sooner than that leaves less of it.
pub const REACTION_WINDOW_S: f64 = 2.0;

impl PassengerOutcome {
    /// This passenger's risk, 0–100: balanced, 50 × the support used (0–50); lost,
    /// 50 + 50 × (1 − time to foot-off after the onset / [`REACTION_WINDOW_S`]),
    /// clamped (50–100; 100 for a loss at the onset or in the lead-in).
    pub fn risk(&self) -> f64 {
        match self.after_onset_s {
            None => 50.0 * self.support_use,
            Some(dt) => 50.0 + 50.0 * (1.0 - dt.clamp(0.0, REACTION_WINDOW_S) / REACTION_WINDOW_S),
        }
    }
}

/// What an event did to the passengers.
#[derive(Debug, Clone, PartialEq)]
pub struct EventOutcome {
    /// One per [`EventSubjects::defaults`].
    pub defaults: Vec<PassengerOutcome>,
    /// With a population: (drawn, lost, invalid).
    pub population: Option<(u64, u64, u64)>,
}

impl EventOutcome {
    /// The risk score, 0–100, the mean over the default passengers of
    /// [`PassengerOutcome::risk`] (docs/scan.md, "The risk score").
    pub fn risk_score(&self) -> f64 {
        let valid: Vec<f64> = self
            .defaults
            .iter()
            .filter(|d| d.error.is_none())
            .map(PassengerOutcome::risk)
            .collect();
        if valid.is_empty() {
            return f64::NAN;
        }
        valid.iter().sum::<f64>() / valid.len() as f64
    }

    /// Share of the population who lost balance and its 95 % Wilson interval.
    pub fn population_share(&self) -> Option<(f64, (f64, f64))> {
        let (n, lost, invalid) = self.population?;
        let valid = n - invalid;
        let share = if valid > 0 {
            lost as f64 / valid as f64
        } else {
            f64::NAN
        };
        Some((share, wilson(lost, valid, Z_95)))
    }

    /// The share of standing passengers thrown: the population's with
    /// `--population`, else the share of the default passengers who lost balance.
    pub fn share_thrown(&self) -> f64 {
        if let Some((s, _)) = self.population_share() {
            return s;
        }
        let valid = self.defaults.iter().filter(|d| d.error.is_none()).count();
        let lost = self
            .defaults
            .iter()
            .filter(|d| d.foot_off_s.is_some())
            .count();
        if valid == 0 {
            f64::NAN
        } else {
            lost as f64 / valid as f64
        }
    }
}

fn support_use(r: &CaseResult, s: &Scenario) -> f64 {
    if r.foot_off_s().is_some() {
        return 1.0;
    }
    let toe = r.peaks.cop_m.max.value.max(0.0) / s.ankle.toe_m;
    let heel = (-r.peaks.cop_m.min.value).max(0.0) / s.ankle.heel_m;
    toe.max(heel).min(1.0)
}

/// Simulates every subject through every event, on `pool` (the global pool when
/// `None`); `None` when `cancel` stopped it.
pub fn evaluate_events(
    pool: Option<&rayon::ThreadPool>,
    events: &[Event],
    subjects: &EventSubjects,
    settings: &ScanSettings,
    cancel: Option<&AtomicBool>,
) -> Option<Vec<EventOutcome>> {
    let per = subjects.cases();
    let nd = subjects.defaults.len() as u64;
    // Per event: the defaults' scenarios and the population's base.
    let scenarios: Vec<(Vec<Scenario>, Option<Scenario>)> = events
        .iter()
        .map(|e| {
            (
                subjects
                    .defaults
                    .iter()
                    .map(|(_, s)| event_scenario(s, e, settings))
                    .collect(),
                subjects
                    .population
                    .as_ref()
                    .map(|p| event_scenario(&p.0, e, settings)),
            )
        })
        .collect();
    let total = events.len() as u64 * per;
    let run = || -> Vec<Option<(bool, Result<CaseResult, CaseError>)>> {
        (0..total)
            .into_par_iter()
            .map_init(Workspace::default, |ws, k| {
                // Stopped: the cases not started yet are dropped without being built.
                if cancel.is_some_and(|c| c.load(std::sync::atomic::Ordering::Relaxed)) {
                    return None;
                }
                let (ev, case) = ((k / per) as usize, k % per);
                let (defaults, pop_base) = &scenarios[ev];
                if case < nd {
                    let s = &defaults[case as usize];
                    run_case_with(ws, s, cancel).map(|r| (true, r))
                } else {
                    let (_, population, _, seed) = subjects.population.as_ref().expect("cases");
                    let person = population.draw(*seed, case - nd);
                    let s = person.scenario(pop_base.as_ref().expect("population"));
                    run_case_with(ws, &s, cancel).map(|r| (false, r))
                }
            })
            .collect()
    };
    let results = match pool {
        Some(p) => p.install(run),
        None => run(),
    };
    let mut out = Vec::with_capacity(events.len());
    for (ev, chunk) in results.chunks(per.max(1) as usize).enumerate() {
        let e = &events[ev];
        let mut defaults = Vec::new();
        let mut pop = subjects.population.as_ref().map(|p| (p.2, 0, 0));
        for (case, r) in chunk.iter().enumerate() {
            let (is_default, r) = r.as_ref()?;
            if *is_default {
                let s = &scenarios[ev].0[case];
                defaults.push(match r {
                    Ok(c) => {
                        let foot_off_s = c.foot_off_s().map(|t| e.log_time_s(t, settings));
                        PassengerOutcome {
                            foot_off_s,
                            support_use: support_use(c, s),
                            after_onset_s: foot_off_s.map(|t| t - e.start_s),
                            error: None,
                        }
                    }
                    Err(m) => PassengerOutcome {
                        foot_off_s: None,
                        support_use: f64::NAN,
                        after_onset_s: None,
                        error: Some(m.clone()),
                    },
                });
            } else if let Some((_, lost, invalid)) = &mut pop {
                match r {
                    Ok(c) if c.foot_off_s().is_some() => *lost += 1,
                    Ok(_) => {}
                    Err(_) => *invalid += 1,
                }
            }
        }
        out.push(EventOutcome {
            defaults,
            population: pop,
        });
    }
    Some(out)
}

// ------------------------------------------------------------------------ ranking

/// One line of a ranked summary.
#[derive(Debug, Clone, PartialEq)]
pub struct RankLine {
    /// The ID kind (`vehicle_id`, …, or `fleet` for everything).
    pub by: &'static str,
    /// The ID.
    pub id: String,
    /// Observed time \[h\].
    pub hours: f64,
    /// Events.
    pub events: u64,
    /// Events whose [`EventOutcome::share_thrown`] exceeds the threshold.
    pub events_over: u64,
    /// Events per hour \[1/h\].
    pub events_per_hour: f64,
    /// Events over the threshold per hour \[1/h\].
    pub over_per_hour: f64,
    /// Mean risk score of its events (0–100).
    pub mean_risk: f64,
}

/// Accumulates events for the ranked summaries.
#[derive(Debug, Clone, Default)]
pub struct Ranking {
    /// Per ID kind: id → (events, over, sum of risk, events with a risk).
    tallies: [HashMap<String, (u64, u64, f64, u64)>; ID_KINDS],
    fleet: (u64, u64, f64, u64),
    /// The share above which an event counts as "over".
    pub threshold_share: f64,
}

impl Ranking {
    /// An empty ranking; an event counts when its share thrown is above `threshold_share`.
    pub fn new(threshold_share: f64) -> Ranking {
        Ranking {
            threshold_share,
            ..Ranking::default()
        }
    }

    /// Adds one event.
    pub fn add(&mut self, e: &Event, o: &EventOutcome) {
        let over = o.share_thrown() > self.threshold_share;
        let risk = o.risk_score();
        let add = |t: &mut (u64, u64, f64, u64)| {
            t.0 += 1;
            t.1 += u64::from(over);
            if risk.is_finite() {
                t.2 += risk;
                t.3 += 1;
            }
        };
        add(&mut self.fleet);
        for (k, id) in e.ids.iter().enumerate() {
            if !id.is_empty() {
                add(self.tallies[k].entry(id.clone()).or_default());
            }
        }
    }

    /// The ranked lines: per ID kind the log has, every ID (also those without
    /// events), most events over the threshold per hour first; then the fleet.
    pub fn lines(&self, exposure: &Exposure) -> Vec<RankLine> {
        let line = |by: &'static str, id: &str, seconds: f64, t: (u64, u64, f64, u64)| {
            let hours = seconds / 3600.0;
            let per = |n: u64| {
                if hours > 0.0 {
                    n as f64 / hours
                } else {
                    f64::NAN
                }
            };
            RankLine {
                by,
                id: id.to_string(),
                hours,
                events: t.0,
                events_over: t.1,
                events_per_hour: per(t.0),
                over_per_hour: per(t.1),
                mean_risk: if t.3 > 0 { t.2 / t.3 as f64 } else { f64::NAN },
            }
        };
        let mut out = Vec::new();
        for (k, names) in ID_COLUMNS.iter().enumerate() {
            let mut lines: Vec<RankLine> = exposure.seconds[k]
                .iter()
                .map(|(id, &s)| {
                    let t = self.tallies[k].get(id).copied().unwrap_or_default();
                    line(names[0], id, s, t)
                })
                .collect();
            // IDs whose only samples were events' edges have no time: still listed.
            for (id, &t) in &self.tallies[k] {
                if !exposure.seconds[k].contains_key(id) {
                    lines.push(line(names[0], id, 0.0, t));
                }
            }
            let key = |x: f64| if x.is_nan() { f64::NEG_INFINITY } else { x };
            lines.sort_by(|a, b| {
                key(b.over_per_hour)
                    .total_cmp(&key(a.over_per_hour))
                    .then(key(b.events_per_hour).total_cmp(&key(a.events_per_hour)))
                    .then_with(|| a.id.cmp(&b.id))
            });
            out.extend(lines);
        }
        out.push(line("fleet", "all", exposure.total_s, self.fleet));
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Rows of one vehicle at 100 Hz: `accel(t)`.
    fn scan(duration_s: f64, accel: impl Fn(f64) -> f64) -> (Vec<Event>, Scanner) {
        let mut sc = Scanner::new(ScanSettings::default());
        let mut events = Vec::new();
        let n = (duration_s * 100.0) as u64;
        for i in 0..n {
            let t = i as f64 * 0.01;
            let row = FleetRow {
                line: i + 2,
                time_s: t,
                long_mps2: accel(t),
                lat_mps2: None,
                speed_mps: None,
                ids: ["bus-1", "", "", ""],
            };
            events.extend(sc.push(0, &row));
        }
        events.extend(sc.finish());
        (events, sc)
    }

    fn pulse(t: f64, onset: f64, peak: f64, ramp: f64, hold: f64) -> f64 {
        let x = t - onset;
        if x <= 0.0 {
            0.0
        } else if x < ramp {
            peak * x / ramp
        } else if x < ramp + hold {
            peak
        } else if x < 2.0 * ramp + hold {
            peak * (2.0 * ramp + hold - x) / ramp
        } else {
            0.0
        }
    }

    #[test]
    fn a_braking_pulse_is_one_event_with_its_onset_peak_and_lead_in() {
        let (events, sc) = scan(30.0, |t| 0.1 + pulse(t, 10.0, -1.5, 0.5, 2.0));
        assert_eq!(events.len(), 1, "{events:?}");
        let e = &events[0];
        assert_eq!(e.kind, EventKind::Braking);
        // The baseline drifts a little while the departure is still inside the end band.
        assert!((e.baseline_mps2 - 0.1).abs() < 0.005, "{}", e.baseline_mps2);
        // Onset: where the smoothed pulse left the band of ±0.25 m/s².
        assert!(e.start_s > 9.9 && e.start_s < 10.2, "start {}", e.start_s);
        assert!((e.window_start_s - (e.start_s - 1.0)).abs() < 0.011);
        assert!(e.end_s > 12.8 && e.end_s < 13.2, "end {}", e.end_s);
        assert!(
            (e.peak_long_mps2 + 1.4).abs() < 1e-9,
            "{}",
            e.peak_long_mps2
        );
        // 1.5 m/s² over 0.5 s, smoothed by 0.2 s: 3 m/s³.
        assert!(
            (e.peak_jerk_mps3 + 3.0).abs() < 0.05,
            "{}",
            e.peak_jerk_mps3
        );
        assert_eq!(e.cut, None);
        assert!((sc.exposure.total_s - 29.99).abs() < 1e-6);
    }

    /// A logged lateral channel makes the event's run planar: its departure from the
    /// value before the event, on the longitudinal grid; without one the run stays
    /// sagittal.
    #[test]
    fn a_logged_lateral_channel_is_simulated() {
        let mut sc = Scanner::new(ScanSettings::default());
        let mut events = Vec::new();
        for i in 0..3000u64 {
            let t = i as f64 * 0.01;
            let row = FleetRow {
                line: i + 2,
                time_s: t,
                long_mps2: pulse(t, 10.0, -1.5, 0.5, 2.0),
                lat_mps2: Some(0.3 + pulse(t, 10.2, 1.0, 0.5, 2.0)),
                speed_mps: None,
                ids: ["bus-1", "", "", ""],
            };
            events.extend(sc.push(0, &row));
        }
        events.extend(sc.finish());
        assert_eq!(events.len(), 1);
        let s = ScanSettings::default();
        let planar = event_scenario(&Scenario::builtin_default(), &events[0], &s);
        assert!(planar.is_planar());
        let Some(Profile::Samples(lat)) = &planar.lateral else {
            panic!("no lateral channel")
        };
        let Profile::Samples(long) = &planar.profile else {
            panic!("not samples")
        };
        assert!(upright_series_eq(&lat.time_s, &long.time_s));
        let peak = lat.accel_mps2.iter().fold(0.0f64, |m, a| m.max(*a));
        assert!((peak - 1.0).abs() < 0.02, "lateral departure peak {peak}");
        assert!(lat.accel_mps2[0].abs() < 1e-12);
        let (quiet, _) = scan(30.0, |t| pulse(t, 10.0, -1.5, 0.5, 2.0));
        assert!(event_scenario(&Scenario::builtin_default(), &quiet[0], &s)
            .lateral
            .is_none());
    }

    fn upright_series_eq(a: &[f64], b: &[f64]) -> bool {
        a.len() == b.len() && a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits())
    }

    #[test]
    fn the_baseline_follows_a_grade_and_noise_below_the_threshold_is_quiet() {
        // A slow grade to 0.6 m/s² over 60 s and ±0.3 m/s² speed keeping: no event.
        let (events, _) = scan(200.0, |t| 0.6 * (t / 60.0).min(1.0) + 0.3 * (t * 0.7).sin());
        assert!(events.is_empty(), "{events:?}");
    }

    #[test]
    fn a_gap_cuts_the_open_event_and_starts_a_segment() {
        let mut sc = Scanner::new(ScanSettings::default());
        let mut events = Vec::new();
        for i in 0..2000u64 {
            // 0–10 s, then 15–20 s: the braking at 9 s is cut by the gap.
            let t = if i < 1000 {
                i as f64 * 0.01
            } else {
                5.0 + i as f64 * 0.01
            };
            let row = FleetRow {
                line: i,
                time_s: t,
                long_mps2: if (9.0..10.0).contains(&t) { -1.0 } else { 0.0 },
                lat_mps2: None,
                speed_mps: None,
                ids: ["a", "", "", ""],
            };
            events.extend(sc.push(0, &row));
        }
        events.extend(sc.finish());
        assert_eq!(events.len(), 1);
        assert_eq!(events[0].cut, Some(Cut::Gap));
        assert_eq!(sc.stats.gaps, 1);
        assert_eq!(sc.stats.segments, 2);
    }

    #[test]
    fn the_event_scenario_ramps_from_rest_then_follows_the_window() {
        let (events, _) = scan(30.0, |t| -0.2 + pulse(t, 10.0, -1.5, 0.5, 2.0));
        let s = ScanSettings::default();
        let sc = event_scenario(&Scenario::builtin_default(), &events[0], &s);
        let Profile::Samples(p) = &sc.profile else {
            panic!("samples")
        };
        assert_eq!((p.time_s[0], p.accel_mps2[0]), (0.0, 0.0));
        assert_eq!(p.time_s[1], s.settle_s);
        // The departure from the baseline (−0.2 m/s², drifted by the onset): ≈ 0 in the lead-in.
        assert!(p.accel_mps2[1].abs() < 0.005, "{}", p.accel_mps2[1]);
        let peak = p.accel_mps2.iter().fold(0.0f64, |m, &a| m.min(a));
        assert!((peak + 1.5).abs() < 0.01, "{peak}");
        let end = events[0].window_end_s() - events[0].window_start_s + s.settle_s;
        assert!((sc.duration_s - end).abs() <= s.resample_s);
        assert!(sc.validate().is_ok());
        // Log time of the event's onset in the simulation's clock.
        let t_sim = s.settle_s + events[0].start_s - events[0].window_start_s;
        assert!((events[0].log_time_s(t_sim, &s) - events[0].start_s).abs() < 1e-9);
    }

    /// The event runs take the scan's step, shortened to a shorter feedback delay,
    /// or the scenario's own when the settings give none.
    #[test]
    fn the_event_runs_take_the_scan_s_step_within_the_delay() {
        let (events, _) = scan(30.0, |t| pulse(t, 10.0, -1.5, 0.5, 2.0));
        let mut base = Scenario::builtin_default();
        let mut s = ScanSettings::default();
        assert_eq!(base.time_step_s, 0.005);
        assert_eq!(event_scenario(&base, &events[0], &s).time_step_s, 0.01);
        if let crate::Controller::DelayedPd(pd) = &mut base.controller {
            pd.delay_s = 0.008;
        }
        base.time_step_s = 0.004;
        assert_eq!(event_scenario(&base, &events[0], &s).time_step_s, 0.008);
        s.time_step_s = None;
        assert_eq!(event_scenario(&base, &events[0], &s).time_step_s, 0.004);
    }
}
