//! `upright sweep`, and the machinery the sweep commands share: the thread pool,
//! streaming rows in case order, the progress bar and Ctrl-C.
//!
//! Output: with `--output FILE` the rows are written to a temporary file beside it
//! and renamed over it at the end (crate::atomic), so FILE is never half-written:
//! after Ctrl-C the run stops after the chunk in flight and FILE holds a valid CSV
//! with every row up to there (a prefix of the full output); on an error an
//! existing FILE is left untouched. On stdout, rows are written a chunk at a time
//! and only whole lines are written. Memory stays flat: one chunk of formatted rows
//! at a time, no trajectories.

use crate::args::{RunArgs, SweepArgs};
use crate::atomic::write_atomic_with;
use crate::commands::simulate::{load, parse_overrides};
use crate::error::{CliError, CliResult};
use crate::plot_sweep;
use crate::signals;
use anyhow::Context;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::io::{IsTerminal, Write};
use std::path::Path;
use std::time::Instant;
use toml::Value;
use upright::sweep::{
    read_peer_cases, run_case, run_chunked_in, Axis, CaseError, CaseResult, Sweep, CHUNK_CASES,
};
use upright::Workspace;

/// The rayon pool for `--threads` (all cores by default).
pub(crate) fn pool(threads: Option<u16>) -> CliResult<rayon::ThreadPool> {
    crate::limits::check_threads(threads)?;
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads.map_or(0, usize::from))
        .build()
        .map_err(|e| CliError::Other(anyhow::anyhow!("cannot start the worker threads: {e}")))
}

/// A progress bar on stderr when it is a terminal; hidden otherwise.
pub(crate) fn progress(n: u64, what: &str) -> ProgressBar {
    if !std::io::stderr().is_terminal() {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::with_draw_target(Some(n), ProgressDrawTarget::stderr());
    bar.set_style(
        ProgressStyle::with_template(&format!(
            "{what} {{bar:40}} {{human_pos}}/{{human_len}} {{per_sec}} ETA {{eta}}"
        ))
        .expect("valid template"),
    );
    bar
}

/// How a streamed run ended.
pub(crate) struct Streamed {
    /// Cases written.
    pub done: u64,
    /// Stopped early by this signal (Ctrl-C or SIGTERM).
    pub interrupted: Option<i32>,
    /// Wall time of the run \[s\].
    pub seconds: f64,
}

/// Evaluates cases `0..n` on `pool` and streams `header` and one CSV line per
/// case (in case order) to `output` or stdout. `eval` returns the line (with its
/// newline) and a value handed to `on_row`, in order, for summaries and figures.
///
/// Ctrl-C and SIGTERM are checked before every case (crate::signals): the cases in
/// flight finish, no new one starts, and the output holds every row before the
/// first case that did not run.
pub(crate) fn stream_rows<T: Send>(
    pool: &rayon::ThreadPool,
    n: u64,
    output: Option<&Path>,
    header: &str,
    what: &str,
    eval: impl Fn(&mut Workspace, u64) -> (String, T) + Sync + Send,
    mut on_row: impl FnMut(u64, T),
) -> CliResult<Streamed> {
    let _graceful = signals::Graceful::enter();
    let bar = progress(n, what);
    let started = Instant::now();
    let mut interrupted = None;
    let eval_or_stop = |ws: &mut Workspace, i: u64| {
        if signals::received().is_some() {
            None
        } else {
            Some(eval(ws, i))
        }
    };
    let mut write_all = |w: &mut dyn Write| -> anyhow::Result<u64> {
        w.write_all(header.as_bytes())?;
        let mut io_error = None;
        let mut done = 0;
        run_chunked_in(Some(pool), n, CHUNK_CASES, eval_or_stop, |_start, rows| {
            let mut buf = String::with_capacity(rows.len() * 96);
            let mut stopped = false;
            for (line, value) in rows.into_iter().map_while(|row| {
                row.or_else(|| {
                    stopped = true;
                    None
                })
            }) {
                buf.push_str(&line);
                on_row(done, value);
                done += 1;
            }
            if let Err(e) = w.write_all(buf.as_bytes()) {
                io_error = Some(e);
                return false;
            }
            bar.set_position(done);
            if stopped || signals::received().is_some() {
                interrupted = signals::received();
                return false;
            }
            true
        });
        if let Some(e) = io_error {
            return Err(e.into());
        }
        w.flush()?;
        Ok(done)
    };
    let done = match output {
        Some(path) => {
            let mut done = 0;
            write_atomic_with(path, |f| {
                let mut w = std::io::BufWriter::with_capacity(1 << 16, f);
                done = write_all(&mut w)?;
                Ok(())
            })
            .with_context(|| format!("writing {}", path.display()))?;
            done
        }
        None => {
            let stdout = std::io::stdout();
            let mut w = std::io::BufWriter::with_capacity(1 << 16, stdout.lock());
            match write_all(&mut w) {
                Ok(d) => d,
                // A closed pipe (`| head`) is the reader's choice, not a failure
                // (crate::out); anything else (a full disk) is.
                Err(e) => match e.downcast::<std::io::Error>() {
                    Ok(io) => {
                        crate::out::stdout_error(io)?;
                        0
                    }
                    Err(e) => return Err(e.context("writing to stdout").into()),
                },
            }
        }
    };
    bar.finish_and_clear();
    Ok(Streamed {
        done,
        interrupted,
        seconds: started.elapsed().as_secs_f64(),
    })
}

/// After Ctrl-C or SIGTERM: put the truncated outputs in place, say what was kept,
/// and exit with status 128 + the signal (130 for Ctrl-C, 143 for SIGTERM).
pub(crate) fn exit_if_interrupted(s: &Streamed, n: u64, output: Option<&Path>) -> CliResult {
    if let Some(signal) = s.interrupted {
        crate::atomic::commit()?;
        let place = output.map_or("stdout".to_string(), |p| p.display().to_string());
        errln!(
            "interrupted: {place} holds the first {} of {n} cases (whole rows, a valid CSV)",
            s.done
        );
        std::process::exit(128 + signal);
    }
    Ok(())
}

pub(crate) use crate::numbers::num;

/// A `--vary` value as CSV text.
fn value_text(v: &Value) -> String {
    match v {
        Value::Float(f) => num(*f),
        Value::Integer(i) => i.to_string(),
        Value::String(s) => s.clone(),
        other => other.to_string(),
    }
}

/// Quotes a CSV field when it needs it.
pub(crate) fn field(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// The outcome columns of every sweep-like row.
pub(crate) const OUTCOME_COLUMNS: &str = "outcome,foot_off_s,criterion,direction,end_reason,\
theta_min_rad,theta_max_rad,ankle_torque_min_nm,ankle_torque_max_nm,\
torque_demand_min_nm,torque_demand_max_nm,cop_min_m,cop_max_m,xcom_min_m,xcom_max_m,error";

/// The outcome columns of one case (no leading comma, no newline).
pub(crate) fn outcome_fields(r: &Result<CaseResult, CaseError>) -> String {
    match r {
        Err(e) => format!("invalid,,,,,,,,,,,,,,,{}", field(e)),
        Ok(c) => {
            // A fall no enabled criterion caught is a loss with an empty criterion.
            let (time_s, crit, dir) = c.outcome.parts();
            let outcome = if time_s.is_some() {
                "lost-balance"
            } else {
                "balanced"
            };
            let (t, crit, dir) = (
                time_s.map(num).unwrap_or_default(),
                crit.unwrap_or(""),
                dir.unwrap_or(""),
            );
            let p = &c.peaks;
            let end = serde_json::to_value(c.end_reason)
                .ok()
                .and_then(|v| v.as_str().map(str::to_string))
                .unwrap_or_default();
            format!(
                "{outcome},{t},{crit},{dir},{end},{},{},{},{},{},{},{},{},{},{},",
                num(p.theta_rad.min.value),
                num(p.theta_rad.max.value),
                num(p.ankle_torque_nm.min.value),
                num(p.ankle_torque_nm.max.value),
                num(p.torque_demand_nm.min.value),
                num(p.torque_demand_nm.max.value),
                num(p.cop_m.min.value),
                num(p.cop_m.max.value),
                num(p.xcom_m.min.value),
                num(p.xcom_m.max.value),
            )
        }
    }
}

/// Counts of a run, for the closing line on stderr.
#[derive(Default)]
pub(crate) struct Tally {
    pub lost: u64,
    pub balanced: u64,
    pub invalid: u64,
    pub first_invalid: Option<(u64, String)>,
}

impl Tally {
    pub fn add(&mut self, case: u64, r: &Result<CaseResult, CaseError>) {
        match r {
            Ok(c) if c.foot_off_s().is_some() => self.lost += 1,
            Ok(_) => self.balanced += 1,
            Err(e) => {
                self.invalid += 1;
                self.first_invalid.get_or_insert((case, e.clone()));
            }
        }
    }

    pub fn report(&self, what: &str, s: &Streamed, threads: usize) {
        let rate = s.done as f64 / s.seconds.max(1e-9);
        errln!(
            "{what}: {} cases ({} lost balance, {} balanced, {} invalid) in {:.3} s, {:.0} cases/s on {threads} threads",
            s.done, self.lost, self.balanced, self.invalid, s.seconds, rate
        );
        if let Some((case, e)) = &self.first_invalid {
            errln!(
                "warning: case {case} (and {} more) could not be simulated: {e}",
                self.invalid - 1
            );
        }
    }
}

/// Refuses more than 10⁶ cases unless `--yes` was given (crate::limits).
fn check_case_count(n: u128, yes: bool) -> CliResult {
    crate::limits::check_count(n, yes, "the --vary grid has", "use fewer values")
}

/// Parses the `--vary` flags.
pub fn parse_axes(vary: &[String]) -> CliResult<Vec<Axis>> {
    vary.iter()
        .map(|v| Axis::parse(v).map_err(CliError::from))
        .collect()
}

/// Loads the base scenario of a sweep-like command.
pub(crate) fn load_base(
    scenario: Option<&Path>,
    run: &RunArgs,
) -> CliResult<upright::scenario_file::LoadedScenario> {
    parse_overrides(&run.set)?;
    let loaded = load(scenario, &run.set, None)?;
    for w in &loaded.warnings {
        errln!("warning: {w}");
    }
    check_outputs(run)?;
    Ok(loaded)
}

/// Checks `--output` and `--plot` before any case runs (crate::atomic).
pub(crate) fn check_outputs(run: &RunArgs) -> CliResult {
    if let Some(path) = &run.output {
        crate::atomic::check_file("--output", path)?;
    }
    if let Some(dir) = &run.plot {
        crate::atomic::check_dir("--plot", dir)?;
    }
    Ok(())
}

/// Runs the command.
pub fn run(args: &SweepArgs) -> CliResult {
    let pool = pool(args.run.threads)?;
    if let Some(cases) = &args.cases {
        return run_peer_cases(args, cases, &pool);
    }
    if args.vary.is_empty() {
        return Err(CliError::Input(
            "nothing to sweep\n  fix: add at least one --vary KEY=START:END:COUNT or --vary KEY=v1,v2 (e.g. --vary profile.peak_mps2=-1:-3:21)".into(),
        ));
    }
    // Count before building anything: a typo like `:100000000` is refused at once.
    let planned = args
        .vary
        .iter()
        .map(|v| Axis::value_count(v).unwrap_or(1) as u128)
        .product::<u128>();
    check_case_count(planned, args.yes)?;
    let axes = parse_axes(&args.vary)?;
    let loaded = load_base(args.scenario.as_deref(), &args.run)?;
    let sweep = Sweep::new(&loaded, args.scenario.as_deref(), axes)?;
    let n = sweep.len();
    check_case_count(n as u128, args.yes)?;
    let mut header = String::from("case");
    for a in sweep.axes() {
        header.push(',');
        header.push_str(&a.key);
    }
    header.push(',');
    header.push_str(OUTCOME_COLUMNS);
    header.push('\n');
    let want_plot = args.run.plot.is_some();
    let mut foot_off: Vec<Option<f64>> = Vec::new();
    let mut tally = Tally::default();
    let streamed = stream_rows(
        &pool,
        n,
        args.run.output.as_deref(),
        &header,
        "sweep",
        |ws, i| {
            let r = sweep.evaluate(ws, i);
            let mut line = i.to_string();
            for v in sweep.values(i) {
                line.push(',');
                line.push_str(&field(&value_text(v)));
            }
            line.push(',');
            line.push_str(&outcome_fields(&r));
            line.push('\n');
            (line, r)
        },
        |i, r| {
            tally.add(i, &r);
            if want_plot {
                foot_off.push(r.ok().and_then(|c| c.foot_off_s()));
            }
        },
    )?;
    tally.report("sweep", &streamed, pool.current_num_threads());
    let varied: Vec<serde_json::Value> = sweep
        .axes()
        .iter()
        .map(|a| serde_json::json!({ "key": a.key, "values": a.values }))
        .collect();
    crate::provenance::write_meta(
        args.run.output.as_deref(),
        &crate::provenance::meta(
            "sweep",
            &loaded,
            n,
            streamed.done,
            serde_json::json!({ "varied": varied }),
        ),
    )?;
    exit_if_interrupted(&streamed, n, args.run.output.as_deref())?;
    if let Some(dir) = &args.run.plot {
        let written = plot_sweep::write_heat_map(dir, &loaded.name, &sweep, &foot_off)
            .with_context(|| format!("writing figures to {}", dir.display()))?;
        if written.is_empty() {
            errln!("note: a heat map needs exactly two numeric --vary keys; no figure written");
        } else {
            errln!("wrote {} figures to {}", written.len(), dir.display());
        }
    }
    Ok(())
}

/// `--cases FILE`: the Python peers' cases, in the peers' result format.
fn run_peer_cases(args: &SweepArgs, cases: &Path, pool: &rayon::ThreadPool) -> CliResult {
    let mut scenarios = read_peer_cases(cases)?;
    check_outputs(&args.run)?;
    if let Some(dt) = args.time_step {
        for s in &mut scenarios {
            s.time_step_s = dt.min(s.controller.delay_s());
        }
    }
    let n = scenarios.len() as u64;
    let mut tally = Tally::default();
    let streamed = stream_rows(
        pool,
        n,
        args.run.output.as_deref(),
        "case,foot_off_s,criterion,direction\n",
        "cases",
        |ws: &mut Workspace, i| {
            let r = run_case(ws, &scenarios[i as usize]);
            let line = match &r {
                Ok(c) => match c.outcome.parts() {
                    (Some(time_s), crit, dir) => format!(
                        "{i},{time_s:.12},{},{}\n",
                        crit.unwrap_or(""),
                        dir.unwrap_or("")
                    ),
                    (None, ..) => format!("{i},,,\n"),
                },
                Err(_) => format!("{i},,,\n"),
            };
            (line, r)
        },
        |i, r| tally.add(i, &r),
    )?;
    tally.report("cases", &streamed, pool.current_num_threads());
    exit_if_interrupted(&streamed, n, args.run.output.as_deref())?;
    if tally.invalid > 0 {
        return Err(CliError::Input(format!(
            "{} of the cases could not be simulated; the first: {}",
            tally.invalid,
            tally.first_invalid.map(|(_, e)| e).unwrap_or_default()
        )));
    }
    Ok(())
}
