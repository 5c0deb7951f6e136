//! `upright envelope`: for each jerk, the largest peak braking and acceleration,
//! facing forward and backward, that keeps the passenger (or a share of a fixed
//! population sample) balanced, by bisection to 0.01 m/s² (upright::envelope).
//!
//! Ctrl-C or SIGTERM stops it within a fraction of a second, inside a case as
//! between cases (the runs in flight are cancelled, no new one starts): the output
//! then holds the points finished before the first unfinished one, in order (whole
//! rows, a valid CSV, as `sweep` and `population` leave theirs), no figures are
//! drawn, and the exit status is 130 (143 for SIGTERM). A second signal stops at
//! once and writes nothing.

use crate::args::EnvelopeArgs;
use crate::batch::{load_base, pool};
use crate::error::{CliError, CliResult};
use crate::load::load_population;
use crate::output::atomic::write_atomic;
use crate::output::csv::row;
use crate::output::numbers::num;
use crate::plot;
use anyhow::Context;
use std::time::Instant;
use upright::batch::{check, envelope_with, EnvelopePoint, EnvelopeSpec, Subjects};
use upright::batch::{grid_value, parse_range};

/// The envelope as CSV. `error` holds the message of a case that could not be
/// simulated (the point is then incomplete); `unsafe_peak_mps2 = 0` means balance is
/// lost even without a pulse.
pub fn envelope_csv(points: &[EnvelopePoint]) -> String {
    let mut out = row([
        "jerk_mps3",
        "motion",
        "facing",
        "max_peak_mps2",
        "unsafe_peak_mps2",
        "share_balanced",
        "simulations",
        "error",
    ]);
    for p in points {
        out.push_str(&row([
            num(p.jerk_mps3),
            p.motion.name().to_string(),
            p.facing.name().to_string(),
            num(p.max_peak_mps2),
            p.unsafe_peak_mps2.map(num).unwrap_or_default(),
            if p.share_balanced.is_finite() {
                num(p.share_balanced)
            } else {
                String::new()
            },
            p.simulations.to_string(),
            p.error.clone().unwrap_or_default(),
        ]));
    }
    out
}

/// Runs the command.
pub fn run(args: &EnvelopeArgs) -> CliResult {
    let (start, end, count) = parse_range(&args.jerk).map_err(|m| {
        CliError::Input(format!(
            "--jerk {}: {m}\n  fix: write --jerk START:END:COUNT in m/s³, e.g. --jerk 1:12:12",
            args.jerk
        ))
    })?;
    // Count before allocating: COUNT jerks × 4 curves × the passengers.
    let passengers = if args.population.is_some() { args.n } else { 1 };
    crate::batch::limits::check_count(
        u128::from(count) * 4 * u128::from(passengers),
        args.yes,
        &format!(
            "--jerk {} (4 curves per jerk) × {passengers} passenger(s): the envelope has",
            args.jerk
        ),
        "use fewer jerks or a smaller --n",
    )?;
    let mut jerks = crate::batch::limits::vec_for(count, &format!("--jerk {}", args.jerk))?;
    jerks.extend((0..count).map(|i| grid_value(start, end, count, i)));
    let pool = pool(args.run.threads)?;
    let loaded = load_base(&args.scenario, &args.run)?;
    let mut spec = EnvelopeSpec::of(&loaded, jerks, args.max_peak);
    if args.lateral {
        spec.channel = upright::model::Channel::Lateral;
    }
    check(&spec).map_err(CliError::Input)?;
    let (subjects, who) = match args.population {
        None => (
            Subjects::One,
            format!("one passenger ({})", loaded.passenger_label),
        ),
        Some(share) => {
            if !(share > 0.0 && share <= 1.0) {
                return Err(CliError::Input(format!(
                    "--population {}: not a share\n  fix: give the share that must keep balance, 0 < SHARE ≤ 1, e.g. --population 0.95",
                    crate::output::numbers::shown(share)
                )));
            }
            if args.n == 0 {
                return Err(CliError::Input(
                    "--n 0: an empty sample\n  fix: give --n 1 or more".into(),
                ));
            }
            // A sample of n resolves shares of 1/n: below that, "share" would mean
            // one passenger, and a single robust passenger makes the cap look safe.
            if share * (args.n as f64) < 1.0 - 1e-9 {
                return Err(CliError::Input(format!(
                    "--population {} with --n {}: a sample of {} passengers cannot resolve a share below 1/{} = {}\n  fix: give --population {} or more, or a larger --n (at least {})",
                    num(share),
                    args.n,
                    args.n,
                    args.n,
                    num(1.0 / args.n as f64),
                    num(1.0 / args.n as f64),
                    num((1.0 / share).ceil())
                )));
            }
            let population = load_population(&loaded, &args.group)?;
            let groups = population.group_names().join(", ");
            (
                Subjects::sample(&population, args.seed, args.n, share),
                format!(
                    "{:.0}% of {} passengers ({groups}; seed {})",
                    100.0 * share,
                    args.n,
                    args.seed
                ),
            )
        }
    };
    let engine = crate::batch::engine()?;
    let started = Instant::now();
    let points = {
        let _graceful = crate::batch::signals::Graceful::enter("stopping the cases in flight");
        let stop = Some(crate::batch::signals::stop_flag());
        pool.install(|| envelope_with(&spec, &subjects, engine, stop))
    };
    let planned = points.len() as u64;
    let interrupted = crate::batch::signals::received();
    // After a signal: the points before the first unfinished one.
    let points: Vec<EnvelopePoint> = points.into_iter().map_while(|p| p).collect();
    let sims: u64 = points.iter().map(|p| p.simulations).sum();
    errln!(
        "envelope: {} points, {sims} simulations in {:.2} s on {} threads",
        points.len(),
        started.elapsed().as_secs_f64(),
        pool.current_num_threads()
    );
    for p in &points {
        let what = format!(
            "jerk {} m/s³, {}, facing {}",
            num(p.jerk_mps3),
            p.motion.name(),
            p.facing.name()
        );
        if let Some(e) = &p.error {
            errln!("warning: {what}: a case could not be simulated, the point is incomplete: {e}");
        } else if p.unsafe_peak_mps2.is_none() {
            errln!(
                "warning: {what}: balanced up to the searched cap of {} m/s²; the limit lies above it (raise --max-peak to find it)",
                num(spec.max_peak_mps2)
            );
        } else if p.unsafe_peak_mps2 == Some(0.0) {
            errln!(
                "warning: {what}: balance is lost even without a pulse (check the initial state)"
            );
        }
    }
    let csv = envelope_csv(&points);
    match &args.run.output {
        Some(path) => write_atomic(path, csv.as_bytes())
            .with_context(|| format!("writing {}", path.display()))?,
        None => out!("{csv}")?,
    }
    let subjects = match args.population {
        None => serde_json::json!(null),
        Some(share) => serde_json::json!({
            "share": share, "n": args.n, "seed": args.seed, "groups": args.group,
        }),
    };
    crate::output::provenance::write_meta(
        args.run.output.as_deref(),
        &crate::output::provenance::meta(
            "envelope",
            &loaded,
            planned,
            points.len() as u64,
            serde_json::json!({
                "jerk": args.jerk, "max_peak_mps2": args.max_peak, "population": subjects,
            }),
        ),
    )?;
    if let Some(signal) = interrupted {
        crate::output::atomic::commit()?;
        let place = args
            .run
            .output
            .as_ref()
            .map_or("stdout".to_string(), |p| p.display().to_string());
        errln!(
            "interrupted: {place} holds the first {} of {planned} points (whole rows, a valid CSV); no figures drawn",
            points.len()
        );
        std::process::exit(128 + signal);
    }
    if let Some(dir) = &args.run.plot {
        let subtitle = format!("largest peak that keeps {who} balanced (bisection to 0.01 m/s²)");
        let written = plot::sweep::write_envelope(dir, &loaded.name, &subtitle, &points)
            .with_context(|| format!("writing figures to {}", dir.display()))?;
        errln!("wrote {} figures to {}", written.len(), dir.display());
    }
    Ok(())
}
