//! `upright scan`: fleet logs in, one row per event out, ranked summaries and an
//! HTML report (docs/scan.md).
//!
//! The logs are streamed row by row through the library's scanner
//! (`upright::batch::Scanner`); closed events wait in a batch of at most
//! [`BATCH_EVENTS`] and are simulated together on the worker pool, then written
//! in order. Memory: one batch of event windows, the ranking's counters, and with
//! `--report` the report's data (a thinned trace per event and a bounded
//! timeline), never the log. Ctrl-C stops the cases in flight: the output keeps
//! every event before the batch that was cut (whole rows, a valid CSV), and the
//! command exits 130, as the other batch commands do.

use crate::args::ScanArgs;
use crate::batch::{pool, signals};
use crate::error::{CliError, CliResult};
use crate::load::{load, load_population};
use crate::output::atomic::{check_file, write_atomic, write_atomic_with};
use crate::output::csv::row;
use crate::output::numbers::num;
use crate::output::scan_report::Report;
use anyhow::Context;
use std::io::Write;
use std::path::Path;
use std::time::Instant;
use upright::batch::{
    evaluate_events, Event, EventOutcome, EventSubjects, RankLine, Ranking, ScanSettings, Scanner,
};
use upright::files::{read_fleet_log, ID_COLUMNS};

/// Events simulated together: our choice, 64 (at most 64 × 60 s × 100 Hz × 24 bytes
/// ≈ 9 MB of windows; enough cases to keep every core busy).
pub const BATCH_EVENTS: usize = 64;
/// Rows read between two looks at Ctrl-C.
const SIGNAL_CHECK_ROWS: u64 = 4096;
/// The passengers simulated at every event, with their facings.
pub const DEFAULT_PASSENGERS: [&str; 2] = ["male-50th", "female-50th"];

/// The columns of the events CSV, for these default passenger labels.
pub fn event_header(labels: &[String]) -> Vec<String> {
    let mut h: Vec<String> = ["event", "log"].map(String::from).to_vec();
    h.extend(ID_COLUMNS.iter().map(|c| c[0].to_string()));
    h.extend(
        [
            "kind",
            "start_s",
            "end_s",
            "duration_s",
            "baseline_mps2",
            "peak_long_mps2",
            "peak_lat_mps2",
            "peak_jerk_mps3",
            "speed_start_mps",
            "cut",
        ]
        .map(String::from),
    );
    h.extend(
        labels
            .iter()
            .map(|l| format!("foot_off_{}_s", l.replace('-', "_"))),
    );
    h.extend(
        [
            "population_n",
            "population_lost",
            "share_lost",
            "share_ci95_low",
            "share_ci95_high",
            "risk_score",
        ]
        .map(String::from),
    );
    h
}

/// The fields of one event's row.
pub fn event_fields(index: u64, e: &Event, o: &EventOutcome) -> Vec<String> {
    let opt = |x: Option<f64>| x.map(num).unwrap_or_default();
    let mut f = vec![index.to_string(), e.source.to_string()];
    f.extend(e.ids.iter().cloned());
    f.extend([
        e.kind.name().to_string(),
        num(e.start_s),
        num(e.end_s),
        num(e.end_s - e.start_s),
        num(e.baseline_mps2),
        num(e.peak_long_mps2),
        opt(e.peak_lat_mps2),
        num(e.peak_jerk_mps3),
        opt(e.speed_start_mps),
        e.cut.map(|c| c.name().to_string()).unwrap_or_default(),
    ]);
    f.extend(o.defaults.iter().map(|d| opt(d.foot_off_s)));
    match (o.population, o.population_share()) {
        (Some((n, lost, _)), Some((share, (lo, hi)))) => f.extend([
            n.to_string(),
            lost.to_string(),
            num(share),
            num(lo),
            num(hi),
        ]),
        _ => f.extend(std::iter::repeat_n(String::new(), 5)),
    }
    let risk = o.risk_score();
    f.push(if risk.is_finite() {
        num(risk)
    } else {
        String::new()
    });
    f
}

/// The ranked summary as CSV.
pub fn summary_csv(lines: &[RankLine]) -> String {
    let mut out = row([
        "by",
        "id",
        "hours",
        "events",
        "events_over_threshold",
        "events_per_hour",
        "events_over_threshold_per_hour",
        "mean_risk_score",
    ]);
    for l in lines {
        out.push_str(&row([
            l.by.to_string(),
            l.id.clone(),
            num(l.hours),
            l.events.to_string(),
            l.events_over.to_string(),
            num(l.events_per_hour),
            num(l.over_per_hour),
            num(l.mean_risk),
        ]));
    }
    out
}

/// The ranked summary for people: the first `top` lines of each ID kind.
pub fn summary_text(lines: &[RankLine], threshold_share: f64, top: usize) -> String {
    let mut out = String::new();
    let mut last = "";
    let mut shown = 0;
    for l in lines {
        if l.by != last {
            out.push_str(&format!(
                "\n{:<16} {:>8} {:>7} {:>9} {:>16} {:>6}\n",
                l.by,
                "hours",
                "events",
                "events/h",
                format!("over {:.0}%/h", 100.0 * threshold_share),
                "risk"
            ));
            (last, shown) = (l.by, 0);
        }
        shown += 1;
        if shown > top {
            continue;
        }
        out.push_str(&format!(
            "{:<16} {:>8.2} {:>7} {:>9.1} {:>16.1} {:>6.1}\n",
            l.id, l.hours, l.events, l.events_per_hour, l.over_per_hour, l.mean_risk
        ));
    }
    out
}

/// The scan's settings from the flags.
fn settings(args: &ScanArgs) -> CliResult<ScanSettings> {
    if !(args.max_gap.is_finite() && args.max_gap > 0.0) {
        return Err(CliError::Input(format!(
            "--max-gap {}: must be a time in s > 0\n  fix: give the longest step between samples that does not cut the log, e.g. --max-gap 1.5 for a 1 Hz log",
            args.max_gap
        )));
    }
    let s = ScanSettings {
        threshold_mps2: args.threshold,
        end_threshold_mps2: 0.5 * args.threshold,
        max_gap_s: args.max_gap,
        ..ScanSettings::default()
    };
    s.validate().map_err(|m| {
        CliError::Input(format!(
            "--threshold {}: {m}\n  fix: give a departure in m/s² > 0, e.g. --threshold 0.5",
            args.threshold
        ))
    })?;
    if !(args.threshold_share.is_finite() && (0.0..1.0).contains(&args.threshold_share)) {
        return Err(CliError::Input(format!(
            "--threshold-share {}: must be a share from 0 to below 1\n  fix: give e.g. --threshold-share 0.1 for 10 %",
            args.threshold_share
        )));
    }
    Ok(s)
}

/// The passengers simulated at every event.
fn subjects(args: &ScanArgs) -> CliResult<(EventSubjects, upright::files::LoadedScenario)> {
    let base = load(args.scenario.as_deref(), &args.overrides.set, None)?;
    for w in &base.warnings {
        errln!("warning: {w}");
    }
    let mut defaults = Vec::new();
    let mut facings = args.facing.clone();
    facings.dedup();
    for preset in DEFAULT_PASSENGERS {
        for facing in &facings {
            let mut set = args.overrides.set.clone();
            set.push(format!("passenger.preset={preset}"));
            if facing.parse::<f64>().is_ok() {
                set.push(format!("passenger.facing_deg={facing}"));
            } else {
                set.push(format!("passenger.facing={facing}"));
            }
            let loaded = load(args.scenario.as_deref(), &set, None)?;
            defaults.push((format!("{preset}-{facing}"), loaded.scenario));
        }
    }
    let population = if args.population > 0 {
        crate::batch::limits::check_count(
            args.population.into(),
            false,
            &format!("--population {}: the population has", args.population),
            "give a smaller --population",
        )?;
        let p = load_population(&base, &args.group)?;
        Some((base.scenario.clone(), p, args.population, args.seed))
    } else {
        if !args.group.is_empty() {
            return Err(CliError::Input(
                "--group: has no effect without --population\n  fix: add --population N, e.g. --population 1000".into(),
            ));
        }
        None
    };
    Ok((
        EventSubjects {
            defaults,
            population,
        },
        base,
    ))
}

/// What the scan loop hands back.
struct Scanned {
    events: u64,
    interrupted: Option<i32>,
    scanner: Scanner,
    ranking: Ranking,
    report: Option<Report>,
}

/// Scans every log and writes the events' rows to `w`. A bad log is `Err(Input)`.
fn scan_all(
    args: &ScanArgs,
    subjects: &EventSubjects,
    settings: ScanSettings,
    pool: &rayon::ThreadPool,
    report: Option<Report>,
    w: &mut dyn Write,
) -> CliResult<Scanned> {
    let labels: Vec<String> = subjects.defaults.iter().map(|d| d.0.clone()).collect();
    w.write_all(row(event_header(&labels)).as_bytes())
        .context("writing the events")?;
    let mut out = Scanned {
        events: 0,
        interrupted: None,
        scanner: Scanner::new(settings),
        ranking: Ranking::new(args.threshold_share),
        report,
    };
    let mut pending: Vec<Event> = Vec::new();
    // Simulates the pending events and writes their rows; false when Ctrl-C cut it.
    let flush =
        |pending: &mut Vec<Event>, out: &mut Scanned, w: &mut dyn Write| -> CliResult<bool> {
            if pending.is_empty() {
                return Ok(true);
            }
            let Some(outcomes) = evaluate_events(
                Some(pool),
                pending,
                subjects,
                &settings,
                Some(signals::stop_flag()),
            ) else {
                return Ok(false);
            };
            let mut buf = String::new();
            for (e, o) in pending.iter().zip(&outcomes) {
                let fields = event_fields(out.events, e, o);
                buf.push_str(&row(&fields));
                out.ranking.add(e, o);
                if let Some(r) = &mut out.report {
                    r.add_event(e, fields.clone());
                }
                out.events += 1;
            }
            w.write_all(buf.as_bytes()).context("writing the events")?;
            pending.clear();
            Ok(signals::received().is_none())
        };
    'logs: for (source, path) in args.logs.iter().enumerate() {
        let mut bad: Option<CliError> = None;
        let mut stopped = false;
        let name = path.display().to_string();
        let mut header = None;
        let before = (out.scanner.stats.rows, out.scanner.stats.gaps);
        let read = read_fleet_log(
            path,
            |h| header = Some(h.clone()),
            |r| {
                if r.line % SIGNAL_CHECK_ROWS == 0 && signals::received().is_some() {
                    stopped = true;
                    return Ok(false);
                }
                if let Some(rep) = &mut out.report {
                    rep.add_sample(source, r.ids[0], r.time_s, r.long_mps2);
                }
                if let Some(e) = out.scanner.push(source, r) {
                    pending.push(e);
                    if pending.len() >= BATCH_EVENTS {
                        match flush(&mut pending, &mut out, w) {
                            Ok(true) => {}
                            Ok(false) => {
                                stopped = true;
                                return Ok(false);
                            }
                            Err(e) => {
                                bad = Some(e);
                                return Ok(false);
                            }
                        }
                    }
                }
                Ok(true)
            },
        );
        if let (Some(r), Some(h)) = (&mut out.report, &header) {
            r.add_log(&name, h);
        }
        if let Some(e) = bad {
            return Err(e);
        }
        let stats = read.map_err(|e| CliError::Input(e.to_string()))?;
        if stats.skipped_rows > 0 {
            errln!(
                "warning: {name}: {} row(s) with an empty longitudinal acceleration were skipped",
                stats.skipped_rows
            );
        }
        // A log sampled more slowly than the gap allowance is cut at every sample:
        // no event can form in it, and the summary would not say why.
        let (rows, gaps) = (
            out.scanner.stats.rows - before.0,
            out.scanner.stats.gaps - before.1,
        );
        if gaps > 0 && 2 * gaps > rows {
            errln!(
                "warning: {name}: {gaps} of its {rows} rows came after a gap longer than --max-gap {} s, so it was cut at most samples and hardly scanned\n  fix: give --max-gap above the log's sample interval, e.g. --max-gap 1.5 for a 1 Hz log",
                settings.max_gap_s
            );
        }
        if stopped {
            out.interrupted = signals::received();
            break 'logs;
        }
        pending.extend(out.scanner.finish());
    }
    if out.interrupted.is_none() && !flush(&mut pending, &mut out, w)? {
        out.interrupted = signals::received();
    }
    w.flush().context("writing the events")?;
    Ok(out)
}

/// Runs the command.
pub fn run(args: &ScanArgs) -> CliResult {
    let mut settings = settings(args)?;
    for (flag, path) in [
        ("--output", &args.output),
        ("--summary", &args.summary),
        ("--report", &args.report),
    ] {
        if let Some(p) = path {
            check_file(flag, p)?;
        }
    }
    let pool = pool(args.threads)?;
    let (subjects, base) = subjects(args)?;
    // A step the scenario gives (in its file or by --set) is kept; otherwise the
    // scan's own (ScanSettings::time_step_s).
    if base.table.contains_key("time_step_s") {
        settings.time_step_s = None;
    }
    let report = args
        .report
        .as_ref()
        .map(|_| Report::new(&base, &subjects, args, &settings));
    let started = Instant::now();
    let _graceful = signals::Graceful::enter("stopping the events in flight");
    let mut result: Option<CliResult<Scanned>> = None;
    match &args.output {
        Some(path) => {
            let written = write_atomic_with(path, |f| {
                let mut w = std::io::BufWriter::with_capacity(1 << 16, f);
                let r = scan_all(args, &subjects, settings, &pool, report, &mut w);
                let failed = r.is_err();
                result = Some(r);
                if failed {
                    anyhow::bail!("the scan failed");
                }
                Ok(())
            });
            let r = result.take().expect("the scan ran");
            let scanned = r?;
            written.with_context(|| format!("writing {}", path.display()))?;
            finish(args, scanned, &settings, started, Some(path))
        }
        None => {
            let stdout = std::io::stdout();
            let mut w = std::io::BufWriter::with_capacity(1 << 16, stdout.lock());
            match scan_all(args, &subjects, settings, &pool, report, &mut w) {
                Ok(scanned) => finish(args, scanned, &settings, started, None),
                // A closed pipe (`| head`) is the reader's choice (crate::output::streams).
                Err(CliError::Other(e)) => match e.downcast_ref::<std::io::Error>() {
                    Some(io) => crate::output::streams::stdout_error(std::io::Error::new(
                        io.kind(),
                        io.to_string(),
                    )),
                    None => Err(CliError::Other(e)),
                },
                Err(e) => Err(e),
            }
        }
    }
}

fn finish(
    args: &ScanArgs,
    s: Scanned,
    settings: &ScanSettings,
    started: Instant,
    output: Option<&Path>,
) -> CliResult {
    let st = s.scanner.stats;
    let lines = s.ranking.lines(&s.scanner.exposure);
    errln!(
        "scan: {} rows, {:.2} h in {} segment(s) ({} gap(s) over {} s, {} clock jump(s)), {} events in {:.1} s",
        st.rows,
        s.scanner.exposure.total_s / 3600.0,
        st.segments,
        st.gaps,
        settings.max_gap_s,
        st.clock_jumps,
        s.events,
        started.elapsed().as_secs_f64()
    );
    let text = summary_text(&lines, args.threshold_share, 10);
    crate::batch::show_summary(&text, output.is_some())?;
    if let Some(path) = &args.summary {
        write_atomic(path, summary_csv(&lines).as_bytes())
            .with_context(|| format!("writing {}", path.display()))?;
    }
    if let (Some(path), Some(report)) = (&args.report, s.report) {
        let html = report.html(&lines, s.interrupted.is_some());
        write_atomic(path, html.as_bytes())
            .with_context(|| format!("writing {}", path.display()))?;
    }
    if let Some(signal) = s.interrupted {
        crate::output::atomic::commit()?;
        let place = output.map_or("stdout".to_string(), |p| p.display().to_string());
        errln!(
            "interrupted: {place} holds the first {} events (whole rows, a valid CSV)",
            s.events
        );
        std::process::exit(128 + signal);
    }
    Ok(())
}
