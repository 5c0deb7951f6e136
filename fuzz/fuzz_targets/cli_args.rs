//! The command-line layer: arbitrary `--set KEY=VALUE`, `--vary KEY=VALUES`,
//! envelope `--jerk START:END:COUNT` and `--max-peak` values, parsed by clap into
//! the real argument types and taken through the same functions, in the same
//! order, as `upright sweep` and `upright envelope` before their first case: the
//! size guards, `Axis::parse`, `parse_range`, the `--set` overrides and the
//! resolver, `Sweep::new`, the envelope's checks.
//!
//! Must hold: `Ok` or an error whose message renders; never a panic; no absurd
//! allocation (libFuzzer's malloc limit turns one into a crash); a `--vary`
//! expression has the number of values `Axis::value_count` promised the size
//! guard; a grid's values are finite; a case's scenario by the fast path equals
//! the one from the full resolver.
//!
//! Input: lines `set VALUE`, `vary VALUE`, `jerk VALUE`, `peak VALUE` (others are
//! ignored; at most 8 of each).
#![no_main]

use clap::Parser;
use libfuzzer_sys::fuzz_target;
use upright::batch::{grid_value, parse_range, Axis, Sweep, CASE_OPTIONS};
use upright::Workspace;
use upright_cli::args::{Cli, Command, EnvelopeArgs, SweepArgs};
use upright_cli::error::CliResult;

/// Grids with more cases are counted by the guard but not built: each value is
/// resolved once (≈ 50 µs), and the CLI's own limit, 10⁶, would take a minute.
const MAX_BUILT_CASES: u128 = 1_000;
/// A case of more steps is not simulated.
const MAX_STEPS: f64 = 20_000.0;

/// The message the user would see must render.
fn shown<T>(r: CliResult<T>) -> Option<T> {
    match r {
        Ok(v) => Some(v),
        Err(e) => {
            let _ = e.to_string();
            None
        }
    }
}

/// `upright sweep` up to its first case (commands/sweep.rs), then case 0.
fn sweep(a: &SweepArgs) {
    if a.vary.is_empty() {
        return; // "nothing to sweep"
    }
    let planned: u128 = a
        .vary
        .iter()
        .map(|v| Axis::value_count(v).unwrap_or(1) as u128)
        .product();
    let guard = upright_cli::batch::limits::check_count(planned, a.yes, "the --vary grid has", "fewer");
    if shown(guard).is_none() || planned > MAX_BUILT_CASES {
        return;
    }
    let Some(axes) = shown(upright_cli::commands::sweep::parse_axes(&a.vary)) else {
        return;
    };
    for (axis, text) in axes.iter().zip(&a.vary) {
        assert_eq!(
            Axis::value_count(text),
            Some(axis.values.len() as u64),
            "the size guard counted {text:?} wrong"
        );
    }
    let Some(loaded) = shown(upright_cli::load::load(
        None,
        &a.scenario.overrides.set,
        None,
    )) else {
        return;
    };
    let Some(sweep) = shown(Sweep::new(&loaded, None, axes).map_err(Into::into)) else {
        return;
    };
    assert_eq!(sweep.len() as u128, planned);
    if sweep.is_empty() {
        return;
    }
    for case in [0, sweep.len() - 1] {
        let fast = sweep.scenario(case);
        let full = sweep.scenario_via_table(case);
        match (&fast, &full) {
            (Ok(f), Ok(t)) => assert_eq!(f, t, "case {case}: fast path ≠ resolver"),
            (_, Err(e)) | (Err(e), _) => {
                let _ = e.to_string();
            }
        }
    }
    if let Ok(s) = sweep.scenario(0) {
        if s.duration_s / s.time_step_s <= MAX_STEPS {
            let mut ws = Workspace::default();
            match upright::simulate_in(&mut ws, &s, &CASE_OPTIONS) {
                Ok(r) => assert!(r.end_s.is_finite()),
                Err(e) => {
                    let _ = e.to_string();
                }
            }
        }
    }
}

/// `upright envelope` up to its first bisection (commands/envelope.rs).
fn envelope(a: &EnvelopeArgs) {
    let Ok((start, end, count)) = parse_range(&a.jerk).map_err(|m| {
        let _ = format!("--jerk {}: {m}", a.jerk);
    }) else {
        return;
    };
    let guard =
        upright_cli::batch::limits::check_count(u128::from(count) * 4, a.yes, "the envelope has", "fewer");
    if shown(guard).is_none() {
        return;
    }
    let Some(mut jerks) = shown(upright_cli::batch::limits::vec_for::<f64>(count, "--jerk")) else {
        return;
    };
    jerks.extend((0..count).map(|i| grid_value(start, end, count, i)));
    let (lo, hi) = (start.min(end), start.max(end));
    for j in &jerks {
        assert!(
            j.is_finite() && *j >= lo && *j <= hi,
            "jerk {j} outside {lo}..{hi}"
        );
    }
    let Some(loaded) = shown(upright_cli::load::load(
        None,
        &a.scenario.overrides.set,
        None,
    )) else {
        return;
    };
    let spec = upright::batch::EnvelopeSpec::of(&loaded, jerks, a.max_peak);
    if let Err(m) = upright::batch::check(&spec) {
        let _ = m.to_string();
    }
}

fuzz_target!(|text: &str| {
    let mut set = Vec::new();
    let mut vary = Vec::new();
    let mut jerk = Vec::new();
    let mut peak = Vec::new();
    for line in text.lines() {
        match line.split_once(' ') {
            Some(("set", v)) if set.len() < 8 => set.push(format!("--set={v}")),
            Some(("vary", v)) if vary.len() < 8 => vary.push(format!("--vary={v}")),
            Some(("jerk", v)) if jerk.len() < 8 => jerk.push(format!("--jerk={v}")),
            Some(("peak", v)) if peak.len() < 8 => peak.push(format!("--max-peak={v}")),
            _ => {}
        }
    }
    let argv = |command: &str, flags: &[&Vec<String>]| {
        let mut v = vec!["upright".to_string(), command.to_string()];
        for f in flags {
            v.extend(f.iter().cloned());
        }
        v
    };
    match Cli::try_parse_from(argv("sweep", &[&vary, &set])) {
        Ok(Cli {
            command: Command::Sweep(a),
            ..
        }) => sweep(&a),
        Ok(_) => unreachable!("parsed as sweep"),
        Err(e) => {
            let _ = e.to_string();
        }
    }
    if !jerk.is_empty() {
        match Cli::try_parse_from(argv("envelope", &[&jerk, &peak, &set])) {
            Ok(Cli {
                command: Command::Envelope(a),
                ..
            }) => envelope(&a),
            Ok(_) => unreachable!("parsed as envelope"),
            Err(e) => {
                let _ = e.to_string();
            }
        }
    }
});
