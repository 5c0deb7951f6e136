//! The machinery the batch commands (sweep, population, envelope) share: the thread
//! pool, streaming rows in case order, the progress bar, Ctrl-C, the outcome columns,
//! the closing tally, and loading a batch's base scenario with its outputs checked.
//!
//! Output: with `--output FILE` the rows are written to a temporary file beside it
//! and renamed over it at the end (crate::output::atomic), so FILE is never half-written:
//! after Ctrl-C the cases in flight stop inside their runs and FILE holds a valid CSV
//! with every row up to there (a prefix of the full output); on an error an
//! existing FILE is left untouched. On stdout, rows are written a block of cases
//! at a time and only whole lines are written. Memory stays flat: at most
//! `2 × CHUNKS_AHEAD + 1` chunks of formatted rows at a time, no trajectories.

pub mod limits;
pub mod signals;

use crate::args::{RunArgs, ScenarioArgs};
use crate::error::{CliError, CliResult};
use crate::load::{load, parse_overrides};
use crate::output::atomic::write_atomic_with;
use crate::output::csv::field;
use crate::output::numbers::push_num;
use anyhow::Context;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::io::{IsTerminal, Write};
use std::path::Path;
use std::time::Instant;
use upright::batch::{
    run_rows, CaseError, CaseResult, Engine, RowBlock, CHUNK_CASES, INVALID_OUTCOME,
};
use upright::{Lanes, Scenario};

/// The engine batches run on: the lane engine on the widest instruction set this
/// machine has, unless `UPRIGHT_LANES` (`avx512`, `avx2`, `portable`, `off`) says
/// otherwise. The output is the same on every path, to the byte.
pub(crate) fn engine() -> CliResult<Engine> {
    let lanes = Lanes::from_env().map_err(|e| {
        CliError::Input(format!(
            "{e}\n  fix: unset it, or give one this machine supports (off: the scalar engine)"
        ))
    })?;
    Ok(Engine::new(lanes))
}

/// The rayon pool for `--threads` (all cores by default).
pub(crate) fn pool(threads: Option<u16>) -> CliResult<rayon::ThreadPool> {
    crate::batch::limits::check_threads(threads)?;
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
/// case (in case order) to `output` or stdout. `prepare(i, out)` pushes case
/// `i`'s scenario onto `out`, or pushes nothing and says why it has none, and
/// gives what `row` needs; the cases run on the lane
/// engine ([`upright::batch::run_rows`], the path from [`engine`]), and
/// `row(i, c, r, line)` appends case `i`'s line (with its newline) to `line` on the
/// worker thread that ran it and returns a value handed to `on_row`, in order, for
/// summaries and figures. The lines go to the output a block of cases at a time,
/// while the next chunks run.
///
/// Ctrl-C and SIGTERM raise the stop flag ([`signals::stop_flag`]) every run reads:
/// the cases in flight stop within a few hundred µs, the cases not started stop
/// before their first step, no row is made after the signal, and the output holds
/// every row before the first case that did not finish.
#[allow(clippy::too_many_arguments)] // (what to run, where to write, what to show)
pub(crate) fn stream_rows<C: Send, T: Send>(
    pool: &rayon::ThreadPool,
    n: u64,
    output: Option<&Path>,
    header: &str,
    what: &str,
    prepare: impl Fn(u64, &mut Vec<Scenario>) -> (Result<(), CaseError>, C) + Sync + Send,
    row: impl Fn(u64, C, Result<CaseResult, CaseError>, &mut String) -> T + Sync + Send,
    mut on_row: impl FnMut(u64, T),
) -> CliResult<Streamed> {
    let engine = engine()?;
    let _graceful = signals::Graceful::enter("stopping the cases in flight");
    let bar = progress(n, what);
    let started = Instant::now();
    let mut interrupted = None;
    let finish = |i: u64, c: C, r: Result<CaseResult, CaseError>, line: &mut String| {
        if signals::received().is_some() {
            return None;
        }
        Some(row(i, c, r, line))
    };
    let mut write_all = |w: &mut dyn Write| -> anyhow::Result<u64> {
        w.write_all(header.as_bytes())?;
        let mut io_error = None;
        let mut done = 0;
        let cancel = Some(signals::stop_flag());
        let sink = |block: &mut RowBlock<T>| {
            if let Err(e) = w.write_all(block.text.as_bytes()) {
                io_error = Some(e);
                return false;
            }
            for (_, value) in block.rows.drain(..) {
                on_row(done, value);
                done += 1;
            }
            bar.set_position(done);
            if block.stopped || signals::received().is_some() {
                interrupted = signals::received();
                return false;
            }
            true
        };
        run_rows(
            Some(pool),
            engine,
            n,
            CHUNK_CASES,
            cancel,
            &prepare,
            finish,
            sink,
        );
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
                // (crate::output::streams); anything else (a full disk) is.
                Err(e) => match e.downcast::<std::io::Error>() {
                    Ok(io) => {
                        crate::output::streams::stdout_error(io)?;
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
        crate::output::atomic::commit()?;
        let place = output.map_or("stdout".to_string(), |p| p.display().to_string());
        errln!(
            "interrupted: {place} holds the first {} of {n} cases (whole rows, a valid CSV)",
            s.done
        );
        std::process::exit(128 + signal);
    }
    Ok(())
}

/// The outcome columns of one case appended to `line` (no leading comma, no
/// newline).
pub(crate) fn push_outcome_fields(line: &mut String, r: &Result<CaseResult, CaseError>) {
    match r {
        Err(e) => {
            line.push_str(INVALID_OUTCOME);
            line.push_str(",,,,,,,,,,,,,,,");
            line.push_str(&field(e));
        }
        Ok(c) => {
            // A fall no enabled criterion caught is a loss with an empty criterion.
            let (time_s, crit, dir) = c.outcome.parts();
            line.push_str(c.outcome_name());
            line.push(',');
            if let Some(t) = time_s {
                push_num(line, t);
            }
            line.push(',');
            line.push_str(crit.unwrap_or(""));
            line.push(',');
            line.push_str(dir.unwrap_or(""));
            line.push(',');
            line.push_str(c.end_reason.name());
            for v in c.peak_values() {
                line.push(',');
                push_num(line, v);
            }
            line.push(',');
        }
    }
}

/// A case number appended to `line`.
pub(crate) fn push_case(line: &mut String, i: u64) {
    line.push_str(itoa::Buffer::new().format(i));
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

/// Prints a batch's closing summary: on stdout when the rows went to a file, on
/// stderr when they went to stdout (so a piped CSV stays a CSV).
pub(crate) fn show_summary(text: &str, rows_in_a_file: bool) -> CliResult {
    if rows_in_a_file {
        out!("{text}")?;
    } else {
        err!("{text}");
    }
    Ok(())
}

/// Checks `--output` and `--plot` before any case runs (crate::output::atomic).
pub(crate) fn check_outputs(run: &RunArgs) -> CliResult {
    if let Some(path) = &run.output {
        crate::output::atomic::check_file("--output", path)?;
    }
    if let Some(dir) = &run.plot {
        crate::output::atomic::check_dir("--plot", dir)?;
    }
    Ok(())
}

/// Loads the base scenario of a sweep-like command.
pub(crate) fn load_base(
    scenario: &ScenarioArgs,
    run: &RunArgs,
) -> CliResult<upright::files::LoadedScenario> {
    let set = &scenario.overrides.set;
    parse_overrides(set)?;
    let loaded = load(scenario.file.as_deref(), set, None)?;
    for w in &loaded.warnings {
        errln!("warning: {w}");
    }
    check_outputs(run)?;
    Ok(loaded)
}
