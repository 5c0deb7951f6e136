//! Sweeps: a full grid over scenario keys, evaluated case by case.
//!
//! Physics-free orchestration. A sweep is a base scenario table (a scenario file
//! with its `--set` overrides applied) and a list of [`Axis`]es, each a dotted
//! scenario key with its values. The cases are the cartesian product of the axes,
//! numbered in row-major order: the **first** axis varies slowest, the last fastest.
//! A case is evaluated as: base table + one value of every axis → resolved scenario
//! → [`simulate_in`] with [`StopRule::FootOff`] and no trajectory.
//!
//! Axis values:
//! - `KEY=START:END:COUNT`: `COUNT` numbers `start + i·(end − start)/(count − 1)`,
//!   computed from `i` (no accumulated error); the last is `END` exactly.
//! - `KEY=v1,v2,v3`: the listed values, each read as `--set` reads a value (a TOML
//!   value, else a bare string: `passenger.facing=forward,backward`). Commas inside
//!   `[...]` do not split.
//!
//! Speed: resolving a TOML table costs about as much as a short simulation, so keys
//! whose effect is local (profile, controller, ankle, criteria, timing, initial
//! state, facing) are set directly on a copy of the resolved base scenario (the
//! *fast path*), re-deriving the defaults that depend on them (run length from the
//! profile, time step from the delay) exactly as the file resolver does. Any other
//! key (e.g. `passenger.mass_kg`, whose change rescales the default ankle and
//! controller) goes through table overrides and the full resolver, for every axis of
//! that sweep. Tests check that both paths give the same scenario.
//!
//! A profile given as a preset (or the default profile) is expanded to its
//! trapezoid table when a `profile.*` key is varied, so `profile.peak_mps2` can be
//! swept on `crates/upright/presets/default.toml`.

use crate::files::keys::{self, Setter};
use crate::files::scenario_file::{
    all_keys, did_you_mean, resolve_table, FileError, LoadedScenario, Override,
    DEFAULT_PROFILE_PRESET,
};
use crate::model::criteria::{Criterion, Direction};
use crate::model::profile::ProfilePreset;
use crate::model::scenario::Scenario;
use crate::sim::error::SimulationError;
use crate::sim::outcome::{EndReason, Outcome, Peaks, SimulationResult};
use crate::sim::simulation::{
    simulate_in, simulate_with, RunHooks, RunOptions, StopRule, Workspace,
};
use rayon::prelude::*;
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use toml::{Table, Value};

/// Run options of every sweep, population and envelope case.
pub const CASE_OPTIONS: RunOptions = RunOptions {
    record_trajectory: false,
    stop: StopRule::FootOff,
};

/// One varied key and its values.
#[derive(Debug, Clone, PartialEq)]
pub struct Axis {
    /// Dotted scenario key.
    pub key: String,
    /// The values, in order.
    pub values: Vec<Value>,
}

/// The `i`-th of `count` evenly spaced values from `start` to `end`:
/// `start + i·(end − start)/(count − 1)`, and exactly `end` for the last.
pub fn grid_value(start: f64, end: f64, count: u64, i: u64) -> f64 {
    if count <= 1 || i == 0 {
        start
    } else if i + 1 == count {
        end
    } else {
        start + i as f64 * (end - start) / (count - 1) as f64
    }
}

/// Parses `START:END:COUNT` into numbers (shared by `--vary` and `--jerk`).
pub fn parse_range(text: &str) -> Result<(f64, f64, u64), String> {
    let parts: Vec<&str> = text.split(':').map(str::trim).collect();
    if parts.len() != 3 {
        return Err(format!("`{text}` is not START:END:COUNT"));
    }
    let num = |s: &str, what: &str| {
        s.parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .ok_or_else(|| format!("{what} `{s}` is not a number"))
    };
    let start = num(parts[0], "START")?;
    let end = num(parts[1], "END")?;
    let count: u64 = parts[2]
        .parse()
        .ok()
        .filter(|&c| c >= 1)
        .ok_or_else(|| format!("COUNT `{}` is not a whole number ≥ 1", parts[2]))?;
    if count == 1 && start != end {
        return Err(format!(
            "COUNT 1 with START {start} ≠ END {end}: one value cannot span a range"
        ));
    }
    Ok((start, end, count))
}

fn vary_error(text: &str, message: String, fix: &str) -> FileError {
    FileError {
        file: None,
        line: None,
        key: None,
        message: format!("--vary {text}: {message}"),
        fix: fix.to_string(),
    }
}

const VARY_FIX: &str = "write --vary KEY=START:END:COUNT (e.g. --vary profile.peak_mps2=-1:-3:21) or --vary KEY=v1,v2,v3 (e.g. --vary passenger.facing=forward,backward)";

/// Splits at commas outside brackets.
fn split_list(raw: &str) -> Vec<&str> {
    let mut out = Vec::new();
    let (mut depth, mut quoted, mut from) = (0i32, false, 0usize);
    for (i, c) in raw.char_indices() {
        match c {
            '"' => quoted = !quoted,
            '[' | '{' if !quoted => depth += 1,
            ']' | '}' if !quoted => depth -= 1,
            ',' if depth == 0 && !quoted => {
                out.push(&raw[from..i]);
                from = i + 1;
            }
            _ => {}
        }
    }
    out.push(&raw[from..]);
    out
}

/// Whether a `--vary` value list is a `START:END:COUNT` range.
fn looks_like_range(raw: &str) -> bool {
    raw.contains(':') && !raw.starts_with('"') && !raw.starts_with('[') && !raw.contains(',')
}

impl Axis {
    /// How many values a `--vary` expression has, without building them (so a
    /// mistyped `:100000000` is refused at once); `None` when it does not parse
    /// ([`Axis::parse`] then says why).
    pub fn value_count(text: &str) -> Option<u64> {
        let raw = text.split_once('=')?.1.trim();
        if looks_like_range(raw) {
            parse_range(raw).ok().map(|(_, _, count)| count)
        } else {
            Some(split_list(raw).len() as u64)
        }
    }

    /// Parses a `--vary` expression. The key must be a scenario key (the error
    /// suggests the closest one); values are checked later, against the scenario.
    pub fn parse(text: &str) -> Result<Axis, FileError> {
        let (key, raw) = text
            .split_once('=')
            .ok_or_else(|| vary_error(text, "has no `=`".into(), VARY_FIX))?;
        let key = key.trim();
        let raw = raw.trim();
        if raw.is_empty() {
            return Err(vary_error(text, "has no values".into(), VARY_FIX));
        }
        let known = all_keys();
        if !known.iter().any(|k| k == key) || is_table_key(key) {
            let hint = did_you_mean(key, known.iter().map(String::as_str))
                .filter(|h| !is_table_key(h))
                .map(|h| format!("did you mean `{h}`? "))
                .unwrap_or_default();
            return Err(vary_error(
                text,
                format!("`{key}` is not a scenario key that takes a value"),
                &format!(
                    "{hint}use a dotted key as in docs/scenario-format.md, e.g. profile.peak_mps2, controller.delay_s, passenger.mass_kg"
                ),
            ));
        }
        let values = if looks_like_range(raw) {
            let (start, end, count) =
                parse_range(raw).map_err(|m| vary_error(text, m, VARY_FIX))?;
            (0..count)
                .map(|i| Value::Float(grid_value(start, end, count, i)))
                .collect()
        } else {
            let mut values = Vec::new();
            for piece in split_list(raw) {
                let piece = piece.trim();
                if piece.is_empty() {
                    return Err(vary_error(text, "has an empty value".into(), VARY_FIX));
                }
                let o = Override::parse(&format!("{key}={piece}"))
                    .map_err(|e| vary_error(text, e.message, &e.fix))?;
                values.push(o.value);
            }
            values
        };
        Ok(Axis {
            key: key.to_string(),
            values,
        })
    }
}

/// Keys a sweep cannot vary: whole tables, and the names and presets that only
/// label a scenario or replace all of it.
fn is_table_key(key: &str) -> bool {
    matches!(key, "preset" | "name" | "description")
        // Read by `upright population` only: a sweep case is one passenger.
        || key == "population"
        || key.starts_with("population.")
        || keys::KEYS
            .iter()
            .any(|k| k.name == key && !k.ty.takes_a_value())
}

/// The registry's setter of `key`, when the base scenario's kinds take it and every
/// value is of the setter's type (anything else goes through the resolver, which
/// gives the proper error).
fn fast_setter(
    key: &str,
    base: &Scenario,
    table: &Table,
    axes: &[Axis],
    values: &[Value],
) -> Option<Setter> {
    let kind_of = |section: &str| match section {
        "profile" => Some(base.profile.kind()),
        "lateral" => base.lateral.as_ref().map(|l| l.kind()),
        "controller" => Some(base.controller.kind()),
        "frontal" => Some(if base.frontal.controller.is_some() {
            "delayed-pd"
        } else {
            "none"
        }),
        _ => None,
    };
    let k = keys::find(key, kind_of)?;
    if !k.of_kind(kind_of(k.section())) {
        return None;
    }
    let given = |name: &str| {
        let (section, leaf) = name.split_once('.').unwrap_or(("", name));
        let in_file = match section {
            "" => table.contains_key(leaf),
            _ => table
                .get(section)
                .and_then(Value::as_table)
                .is_some_and(|t| t.contains_key(leaf)),
        };
        in_file || axes.iter().any(|a| a.key == name)
    };
    if k.yields_to.iter().any(|other| given(other)) {
        return None;
    }
    let setter = k.setter?;
    let mut probe = base.clone();
    values
        .iter()
        .all(|v| apply_setter(setter, &mut probe, v))
        .then_some(setter)
}

/// Sets one value with a registry setter; `false` when the value is not of its type
/// or the scenario's kinds do not take the key.
fn apply_setter(setter: Setter, s: &mut Scenario, v: &Value) -> bool {
    match (setter, v) {
        (Setter::Number(f), Value::Float(x)) => f(s, *x),
        (Setter::Number(f), Value::Integer(i)) => f(s, *i as f64),
        (Setter::Text(f), Value::String(x)) => f(s, x),
        _ => false,
    }
}

/// Replaces a preset (or absent) profile by its trapezoid table, so its keys can
/// be set one by one. Trapezoid keys the preset table already overrides (e.g.
/// `--set profile.peak_mps2=-0.3`) keep their values. Does nothing to other
/// profiles.
pub fn expand_profile_preset(table: &mut Table) {
    let given = match table.get("profile") {
        None => Table::new(),
        Some(Value::Table(p)) if p.get("kind").and_then(Value::as_str) == Some("preset") => {
            p.clone()
        }
        _ => return,
    };
    let name = match given.get("name") {
        None if !table.contains_key("profile") => DEFAULT_PROFILE_PRESET,
        Some(Value::String(n)) => n.as_str(),
        _ => return,
    };
    let Some(preset) = ProfilePreset::find(name) else {
        return;
    };
    let t = &preset.pulse;
    let mut p = Table::new();
    p.insert("kind".into(), "trapezoid".into());
    for (key, value) in [
        ("onset_s", t.onset_s),
        ("jerk_mps3", t.jerk_mps3),
        ("peak_mps2", t.peak_mps2),
        ("hold_s", t.hold_s),
    ] {
        let v = given.get(key).cloned().unwrap_or(value.into());
        p.insert(key.into(), v);
    }
    table.insert("profile".into(), Value::Table(p));
}

/// The fast path of a sweep: one setter per axis, and which defaults to re-derive.
#[derive(Debug, Clone)]
struct FastPlan {
    setters: Vec<Setter>,
    rederive_duration: bool,
    rederive_step: bool,
}

/// The cases of a grid, ready to evaluate.
#[derive(Debug, Clone)]
pub struct Sweep {
    base_table: Table,
    base: Scenario,
    path: Option<PathBuf>,
    axes: Vec<Axis>,
    len: u64,
    fast: Option<FastPlan>,
}

/// What one case gives: the parts of a [`SimulationResult`] a sweep keeps.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CaseResult {
    /// Balanced or lost balance (when, by which criterion, which way).
    pub outcome: Outcome,
    /// Extremes up to foot-off.
    pub peaks: Peaks,
    /// Why the run ended.
    pub end_reason: EndReason,
}

impl CaseResult {
    /// Keeps what a sweep reports of a result.
    pub fn of(r: &SimulationResult) -> CaseResult {
        CaseResult {
            outcome: r.outcome,
            peaks: r.peaks,
            end_reason: r.end_reason,
        }
    }

    /// Foot-off time \[s\], if balance was lost.
    pub fn foot_off_s(&self) -> Option<f64> {
        self.outcome.foot_off_s()
    }

    /// Criterion and direction of the loss, if an enabled criterion fired
    /// (`None` when balanced, and for a fall no criterion caught).
    pub fn loss(&self) -> Option<(Criterion, Direction)> {
        match self.outcome {
            Outcome::Balanced | Outcome::Fell { .. } => None,
            Outcome::LostBalance {
                criterion,
                direction,
                ..
            } => Some((criterion, direction)),
        }
    }
}

/// A case that could not be simulated (an invalid combination of values, or a
/// non-finite state): the message names the key and the fix.
pub type CaseError = String;

/// Runs one scenario as a sweep case.
pub fn run_case(ws: &mut Workspace, s: &Scenario) -> Result<CaseResult, CaseError> {
    simulate_in(ws, s, &CASE_OPTIONS)
        .map(|r| CaseResult::of(&r))
        .map_err(|e| e.to_string())
}

/// Runs one scenario as a sweep case that `cancel` can stop inside the run: `None`
/// when it did (the case has no result; a batch drops it and every later case, so
/// its output stays a prefix).
pub fn run_case_with(
    ws: &mut Workspace,
    s: &Scenario,
    cancel: Option<&AtomicBool>,
) -> Option<Result<CaseResult, CaseError>> {
    let hooks = RunHooks { cancel, rows: None };
    case_outcome(simulate_with(ws, s, &CASE_OPTIONS, hooks))
}

/// A run's result as a sweep case's: `None` when the cancellation flag stopped it.
pub(crate) fn case_outcome(
    r: Result<SimulationResult, SimulationError>,
) -> Option<Result<CaseResult, CaseError>> {
    match r {
        Ok(r) => Some(Ok(CaseResult::of(&r))),
        Err(SimulationError::Cancelled { .. }) => None,
        Err(e) => Some(Err(e.to_string())),
    }
}

/// Most cases a sweep may have without being asked explicitly (`--yes`).
pub const LARGE_SWEEP_CASES: u64 = 1_000_000;

impl Sweep {
    /// Prepares a sweep of `loaded` (a scenario file with its overrides) over
    /// `axes`. Every value of every axis is checked on its own against the base
    /// scenario, so a bad value or a key the scenario's kinds do not take is
    /// reported before anything runs. Combinations are checked per case.
    pub fn new(
        loaded: &LoadedScenario,
        path: Option<&Path>,
        axes: Vec<Axis>,
    ) -> Result<Sweep, FileError> {
        let mut base_table = loaded.table.clone();
        // Varying a preset's trapezoid values: expand it (or the default profile).
        // Varying the preset itself (`profile.name`) or the kind: keep the table.
        let keeps_preset = |a: &Axis| matches!(a.key.as_str(), "profile.kind" | "profile.name");
        if axes.iter().any(|a| a.key.starts_with("profile.")) && !axes.iter().any(keeps_preset) {
            expand_profile_preset(&mut base_table);
        }
        for (i, a) in axes.iter().enumerate() {
            if axes[..i].iter().any(|b| b.key == a.key) {
                return Err(vary_error(
                    &a.key,
                    "is varied twice".into(),
                    "give each key one --vary; list all its values there",
                ));
            }
        }
        let base = resolve_table(&base_table, path)?.scenario;
        let mut len: u64 = 1;
        for a in &axes {
            len = len.checked_mul(a.values.len() as u64).ok_or_else(|| {
                vary_error(
                    &a.key,
                    "makes more than 2⁶⁴ cases".into(),
                    "use fewer values",
                )
            })?;
        }
        for a in &axes {
            for v in &a.values {
                let mut t = base_table.clone();
                Override {
                    key: a.key.clone(),
                    value: v.clone(),
                }
                .apply(&mut t)?;
                resolve_table(&t, path).map_err(|e| FileError {
                    message: format!("--vary {}: value {v}: {}", a.key, e.message),
                    ..e
                })?;
            }
        }
        let fast = axes
            .iter()
            .map(|a| fast_setter(&a.key, &base, &base_table, &axes, &a.values))
            .collect::<Option<Vec<Setter>>>()
            .map(|setters| {
                let varies = |k: &str| axes.iter().any(|a| a.key == k);
                FastPlan {
                    // The defaults follow the case (its profiles, delays, and whether
                    // it is planar), as the resolver derives them: re-derived for every
                    // case unless the file gives them or a sweep varies them.
                    rederive_duration: !base_table.contains_key("duration_s")
                        && !varies("duration_s"),
                    rederive_step: !base_table.contains_key("time_step_s")
                        && !varies("time_step_s"),
                    setters,
                }
            });
        Ok(Sweep {
            base_table,
            base,
            path: path.map(Path::to_path_buf),
            axes,
            len,
            fast,
        })
    }

    /// Number of cases.
    pub fn len(&self) -> u64 {
        self.len
    }

    /// Whether there are no cases (an axis with no values).
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// The axes.
    pub fn axes(&self) -> &[Axis] {
        &self.axes
    }

    /// The base scenario (no axis applied).
    pub fn base(&self) -> &Scenario {
        &self.base
    }

    /// Whether every case is set up without the TOML resolver.
    pub fn uses_fast_path(&self) -> bool {
        self.fast.is_some()
    }

    /// The value index of each axis for a case (first axis slowest).
    pub fn indices(&self, case: u64) -> Vec<usize> {
        let mut rest = case;
        let mut idx = vec![0usize; self.axes.len()];
        for (k, a) in self.axes.iter().enumerate().rev() {
            let n = a.values.len() as u64;
            idx[k] = (rest % n) as usize;
            rest /= n;
        }
        idx
    }

    /// The values of every axis for a case, in axis order.
    pub fn values(&self, case: u64) -> Vec<&Value> {
        self.indices(case)
            .into_iter()
            .zip(&self.axes)
            .map(|(i, a)| &a.values[i])
            .collect()
    }

    /// The scenario of a case, by the fast path when the sweep has one.
    pub fn scenario(&self, case: u64) -> Result<Scenario, CaseError> {
        match &self.fast {
            Some(plan) => {
                let mut s = self.base.clone();
                for ((f, a), i) in plan.setters.iter().zip(&self.axes).zip(self.indices(case)) {
                    let done = apply_setter(*f, &mut s, &a.values[i]);
                    debug_assert!(done, "fast_setter checked the kinds");
                }
                if plan.rederive_duration {
                    s.duration_s = s.default_duration();
                }
                if plan.rederive_step {
                    s.time_step_s = s.default_time_step();
                }
                Ok(s)
            }
            None => self.scenario_via_table(case),
        }
    }

    /// The scenario of a case through table overrides and the full resolver (the
    /// reference the fast path must match).
    pub fn scenario_via_table(&self, case: u64) -> Result<Scenario, CaseError> {
        let mut t = self.base_table.clone();
        for (a, i) in self.axes.iter().zip(self.indices(case)) {
            Override {
                key: a.key.clone(),
                value: a.values[i].clone(),
            }
            .apply(&mut t)
            .map_err(|e| e.to_string())?;
        }
        resolve_table(&t, self.path.as_deref())
            .map(|l| l.scenario)
            .map_err(|e| e.to_string())
    }

    /// Simulates a case.
    pub fn evaluate(&self, ws: &mut Workspace, case: u64) -> Result<CaseResult, CaseError> {
        run_case(ws, &self.scenario(case)?)
    }

    /// [`Sweep::evaluate`] that `cancel` can stop inside the run ([`run_case_with`]).
    pub fn evaluate_with(
        &self,
        ws: &mut Workspace,
        case: u64,
        cancel: Option<&AtomicBool>,
    ) -> Option<Result<CaseResult, CaseError>> {
        match self.scenario(case) {
            Ok(s) => run_case_with(ws, &s, cancel),
            Err(e) => Some(Err(e)),
        }
    }
}

/// Evaluates cases `0..n` in parallel on the current rayon pool, in chunks of
/// `chunk` cases, and hands each chunk's results to `sink` in case order (first
/// case index of the chunk, results). `eval` gets a per-thread [`Workspace`].
/// `sink` returns `false` to stop after that chunk. Returns the number of cases
/// handed to `sink`. Results do not depend on the number of threads: every case
/// is computed on its own, and order is restored before `sink` sees it.
pub fn run_chunked<T: Send>(
    n: u64,
    chunk: u64,
    eval: impl Fn(&mut Workspace, u64) -> T + Sync + Send,
    sink: impl FnMut(u64, Vec<T>) -> bool,
) -> u64 {
    run_chunked_in(None, n, chunk, eval, sink)
}

/// [`run_chunked`] with each chunk evaluated on `pool` (the current pool when
/// `None`), while `sink` runs on the calling thread (it need not be `Send`).
pub fn run_chunked_in<T: Send>(
    pool: Option<&rayon::ThreadPool>,
    n: u64,
    chunk: u64,
    eval: impl Fn(&mut Workspace, u64) -> T + Sync + Send,
    sink: impl FnMut(u64, Vec<T>) -> bool,
) -> u64 {
    let work = |start: u64, end: u64| -> Vec<T> {
        (start..end)
            .into_par_iter()
            .map_init(Workspace::default, |ws, i| eval(ws, i))
            .collect()
    };
    each_chunk(pool, n, chunk, work, sink)
}

/// Runs `work(start, end)` on `pool` (the current pool when `None`) for each chunk
/// of `chunk` cases of `0..n` and hands its results to `sink` on the calling thread,
/// in order; `sink` returns `false` to stop. Returns the number of cases handed on.
///
/// While `sink` takes one chunk, the pool works on [`CHUNKS_AHEAD`] more (so
/// neither the writing nor the slowest block of a chunk leaves a core idle), and
/// memory holds at most `2 × CHUNKS_AHEAD + 1` chunks of results (the chunks
/// started and not yet handed on, at most twice as many as run at once, and the
/// one in the sink). When `sink` stops, the chunks already started are finished
/// and dropped. Called from a thread of the pool itself (which must not block),
/// the chunks run one after another instead.
pub(crate) fn each_chunk<T: Send>(
    pool: Option<&rayon::ThreadPool>,
    n: u64,
    chunk: u64,
    work: impl Fn(u64, u64) -> Vec<T> + Sync,
    mut sink: impl FnMut(u64, Vec<T>) -> bool,
) -> u64 {
    let chunk = chunk.max(1);
    match pool {
        Some(p) if p.current_thread_index().is_none() => {
            let (ahead, done) = Ahead::new(n, chunk, &work);
            p.in_place_scope(|scope| chunks_ahead(scope, &ahead, &done, &mut sink))
        }
        None if rayon::current_thread_index().is_none() => {
            let (ahead, done) = Ahead::new(n, chunk, &work);
            rayon::in_place_scope(|scope| chunks_ahead(scope, &ahead, &done, &mut sink))
        }
        _ => {
            let mut start = 0u64;
            while start < n {
                let end = start.saturating_add(chunk).min(n);
                let out = match pool {
                    Some(p) => p.install(|| work(start, end)),
                    None => work(start, end),
                };
                let go_on = sink(start, out);
                start = end;
                if !go_on {
                    break;
                }
            }
            start
        }
    }
}

/// Chunks running at once, at most, while the sink takes one (our choice: two
/// keep both cores busy); twice as many may be started and not yet handed on.
pub const CHUNKS_AHEAD: u64 = 2;

/// A chunk's start and its results (or its panic).
type Done<T> = (u64, std::thread::Result<Vec<T>>);

/// What the chunks of [`chunks_ahead`] share. A chunk that finishes starts the
/// next itself, on its own thread, while fewer than [`CHUNKS_AHEAD`] run and at
/// most `2 × CHUNKS_AHEAD` would wait for the sink; the calling thread starts
/// chunks as the sink takes them. (When only the calling thread started chunks,
/// one as the sink took one, both threads slept 2–8 ms about every second chunk:
/// the chunks in flight finished while the calling thread waited for a core to
/// take the first of them. docs/performance.md, "Session 10".) The counts live
/// under one lock, and every change to them is followed, under the same lock, by
/// the test of whether a chunk may start: so no change goes unseen (two atomics
/// did lose one: a worker gave back its place just after the calling thread had
/// found none free, and nobody started the next chunk).
struct Ahead<'w, T, W> {
    n: u64,
    chunk: u64,
    work: &'w W,
    results: std::sync::mpsc::Sender<Done<T>>,
    counts: std::sync::Mutex<Counts>,
}

/// What changed in [`Ahead`]'s counts.
enum Change {
    /// Nothing (the first chunks start).
    Start,
    /// A chunk finished.
    Finished,
    /// The sink took the chunk that ends here.
    Handed(u64),
    /// No chunk starts any more.
    Stop,
}

/// [`Ahead`]'s counts.
struct Counts {
    /// The next chunk's start.
    next: u64,
    /// Chunks started whose jobs have not yet counted themselves finished
    /// (queued, running, or sent and about to: each re-tests on finishing).
    running: u64,
    /// The end of the last chunk handed to the sink.
    handed: u64,
    /// No chunk starts any more: the calling thread left [`chunks_ahead`] (done,
    /// stopped by the sink, or by a panic: the sink's, or a case's once the
    /// calling thread reaches that case's chunk).
    stopped: bool,
}

impl<'w, T: Send, W: Fn(u64, u64) -> Vec<T> + Sync> Ahead<'w, T, W> {
    fn new(n: u64, chunk: u64, work: &'w W) -> (Self, std::sync::mpsc::Receiver<Done<T>>) {
        let (results, done) = std::sync::mpsc::channel();
        let counts = Counts {
            next: 0,
            running: 0,
            handed: 0,
            stopped: false,
        };
        let ahead = Ahead {
            n,
            chunk,
            work,
            results,
            counts: std::sync::Mutex::new(counts),
        };
        (ahead, done)
    }

    /// Changes the counts by `change`, then starts chunks on `scope` while fewer
    /// than [`CHUNKS_AHEAD`] run and the chunks not yet handed on stay within
    /// `2 × CHUNKS_AHEAD` of the sink.
    fn update<'s>(&'s self, scope: &rayon::Scope<'s>, change: Change)
    where
        T: 's,
    {
        let at_once = CHUNKS_AHEAD.max(1);
        let limit = (2 * at_once).saturating_mul(self.chunk);
        let mut c = self.counts.lock().unwrap_or_else(|e| e.into_inner());
        match change {
            Change::Start => {}
            Change::Finished => c.running -= 1,
            Change::Handed(end) => c.handed = end,
            Change::Stop => c.stopped = true,
        }
        while !c.stopped
            && c.running < at_once
            && c.next < self.n
            && c.next < c.handed.saturating_add(limit)
        {
            let (start, end) = (c.next, c.next.saturating_add(self.chunk).min(self.n));
            c.next = end;
            c.running += 1;
            scope.spawn(move |scope| {
                // A panic goes back to the calling thread, which would wait
                // forever for this chunk otherwise.
                let work = std::panic::AssertUnwindSafe(|| (self.work)(start, end));
                let out = std::panic::catch_unwind(work);
                let _ = self.results.send((start, out));
                self.update(scope, Change::Finished);
            });
        }
    }
}

/// Stops [`Ahead`] starting chunks when the calling thread leaves
/// [`chunks_ahead`], however it leaves (done, by a stop, or by a panic).
struct StopOnExit<'a, 's, T: Send, W: Fn(u64, u64) -> Vec<T> + Sync> {
    ahead: &'s Ahead<'s, T, W>,
    scope: &'a rayon::Scope<'s>,
}

impl<T: Send, W: Fn(u64, u64) -> Vec<T> + Sync> Drop for StopOnExit<'_, '_, T, W> {
    fn drop(&mut self) {
        self.ahead.update(self.scope, Change::Stop);
    }
}

/// [`each_chunk`] with the chunks started on `scope` ([`CHUNKS_AHEAD`] ahead, by
/// [`Ahead::update`]) and taken back in order on the calling thread, which is not
/// one of the pool's.
fn chunks_ahead<'s, T: Send + 's, W: Fn(u64, u64) -> Vec<T> + Sync>(
    scope: &rayon::Scope<'s>,
    ahead: &'s Ahead<'s, T, W>,
    done: &std::sync::mpsc::Receiver<Done<T>>,
    sink: &mut impl FnMut(u64, Vec<T>) -> bool,
) -> u64 {
    let (n, chunk) = (ahead.n, ahead.chunk);
    let _stop = StopOnExit { ahead, scope };
    ahead.update(scope, Change::Start);
    let mut ready = std::collections::BTreeMap::new();
    let mut start = 0u64;
    while start < n {
        let out = loop {
            if let Some(out) = ready.remove(&start) {
                break out;
            }
            let (k, out) = done.recv().expect("every started chunk sends its results");
            ready.insert(k, out);
        };
        let out = match out {
            Ok(out) => out,
            Err(panic) => std::panic::resume_unwind(panic),
        };
        let end = start.saturating_add(chunk).min(n);
        // The chunk leaves the count ahead when the sink takes it.
        ahead.update(scope, Change::Handed(end));
        let go_on = sink(start, out);
        start = end;
        if !go_on {
            break;
        }
    }
    start
}

/// Default chunk size: large enough to keep both cores busy between writes, small
/// enough that Ctrl-C stops within a fraction of a second and memory stays flat.
pub const CHUNK_CASES: u64 = 8192;
