//! `upright sweep`: a full grid over scenario keys, one CSV row per case (the shared
//! batch machinery is in crate::batch).
//!
//! Output: with `--output FILE` the rows are written to a temporary file beside it
//! and renamed over it at the end (crate::output::atomic), so FILE is never half-written:
//! after Ctrl-C the cases in flight stop inside their runs and FILE holds a valid CSV
//! with every row up to there (a prefix of the full output); on an error an
//! existing FILE is left untouched. On stdout, rows are written a block of cases
//! at a time and only whole lines are written. Memory stays flat: at most
//! `2 × CHUNKS_AHEAD + 1` chunks of formatted rows at a time, no trajectories.

use crate::args::SweepArgs;
use crate::batch::{
    check_outputs, exit_if_interrupted, load_base, pool, push_case, push_outcome_fields,
    stream_rows, Tally,
};
use crate::error::{CliError, CliResult};
use crate::output::csv::field;
use crate::output::numbers::num;
use crate::plot;
use anyhow::Context;
use std::path::Path;
use toml::Value;
use upright::batch::{Axis, Sweep};
use upright::files::read_peer_cases;

/// A `--vary` value as CSV text.
fn value_text(v: &Value) -> String {
    match v {
        Value::Float(f) => num(*f),
        Value::Integer(i) => i.to_string(),
        Value::String(s) => s.clone(),
        other => other.to_string(),
    }
}

/// Refuses more than 10⁶ cases unless `--yes` was given (crate::batch::limits).
fn check_case_count(n: u128, yes: bool) -> CliResult {
    crate::batch::limits::check_count(n, yes, "the --vary grid has", "use fewer values")
}

/// Parses the `--vary` flags.
pub fn parse_axes(vary: &[String]) -> CliResult<Vec<Axis>> {
    vary.iter()
        .map(|v| Axis::parse(v).map_err(CliError::from))
        .collect()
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
    let loaded = load_base(&args.scenario, &args.run)?;
    let sweep = Sweep::new(&loaded, args.scenario.file.as_deref(), axes)?;
    let n = sweep.len();
    check_case_count(n as u128, args.yes)?;
    let mut header = String::from("case");
    for a in sweep.axes() {
        header.push(',');
        header.push_str(&a.key);
    }
    header.push(',');
    header.push_str(&upright::batch::outcome_header());
    header.push('\n');
    // Each axis value's CSV field, formatted once.
    let value_fields: Vec<Vec<String>> = sweep
        .axes()
        .iter()
        .map(|a| a.values.iter().map(|v| field(&value_text(v))).collect())
        .collect();
    let want_plot = args.run.plot.is_some();
    let mut foot_off: Vec<Option<f64>> = Vec::new();
    let mut tally = Tally::default();
    let streamed = stream_rows(
        &pool,
        n,
        args.run.output.as_deref(),
        &header,
        "sweep",
        |i, out| (sweep.scenario(i).map(|s| out.push(s)), ()),
        |i, (), r, line| {
            push_case(line, i);
            for (texts, k) in value_fields.iter().zip(sweep.indices(i)) {
                line.push(',');
                line.push_str(&texts[k]);
            }
            line.push(',');
            push_outcome_fields(line, &r);
            line.push('\n');
            r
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
    // Built only when written (not for a pipe or /dev/stdout, which get no sidecar):
    // it holds the resolved scenario, every sample of a log.
    let sidecar = args.run.output.as_deref();
    if sidecar.is_some_and(|p| !crate::output::atomic::is_special(p)) {
        crate::output::provenance::write_meta(
            args.run.output.as_deref(),
            &crate::output::provenance::meta(
                "sweep",
                &loaded,
                n,
                streamed.done,
                serde_json::json!({ "varied": varied }),
            ),
        )?;
    }
    exit_if_interrupted(&streamed, n, args.run.output.as_deref())?;
    if let Some(dir) = &args.run.plot {
        let mut written = plot::sweep::write_heat_map(dir, &loaded.name, &sweep, &foot_off)
            .with_context(|| format!("writing figures to {}", dir.display()))?;
        written.extend(
            plot::sweep::write_rose(dir, &loaded.name, &sweep, &foot_off)
                .with_context(|| format!("writing figures to {}", dir.display()))?,
        );
        if written.is_empty() {
            errln!("note: a heat map needs exactly two numeric --vary keys, a facing rose one --vary passenger.facing_deg; no figure written");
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
        |i, out| {
            out.push(scenarios[i as usize].clone());
            (Ok(()), ())
        },
        |i, (), r, line| {
            use std::fmt::Write;
            let written = match &r {
                Ok(c) => match c.outcome.parts() {
                    (Some(time_s), crit, dir) => writeln!(
                        line,
                        "{i},{time_s:.12},{},{}",
                        crit.unwrap_or(""),
                        dir.unwrap_or("")
                    ),
                    (None, ..) => writeln!(line, "{i},,,"),
                },
                Err(_) => writeln!(line, "{i},,,"),
            };
            written.expect("writing to a String cannot fail");
            r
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
