//! `upright release`: the lean-and-release test (Robinovitch et al. 2002).

use crate::args::ReleaseArgs;
use crate::error::CliResult;
use crate::output::summary::describe_model;
use upright::batch::lean_release;
use upright::files::load_str;

/// Runs the command.
pub fn run(args: &ReleaseArgs) -> CliResult {
    let lean_release_with = |overrides: &[upright::files::Override]| {
        load_str("preset = \"lean-release\"\n", None, overrides)
    };
    let mut overrides = crate::load::parse_overrides(&args.scenario.overrides.set)?;
    let loaded = match &args.scenario.file {
        Some(path) => {
            let file = crate::load::load(Some(path), &args.scenario.overrides.set, None)?;
            if file.scenario.initial.ankle_torque_nm.is_some() {
                file
            } else {
                // A scenario that is no release test (e.g. a `calibrate --output`
                // overlay): its human model, in the lean-release preset.
                let model = file
                    .table
                    .get("model")
                    .cloned()
                    .unwrap_or_else(|| toml::Value::Table(toml::Table::new()));
                overrides.insert(
                    0,
                    upright::files::Override {
                        key: "model".into(),
                        value: model,
                    },
                );
                let mut l = lean_release_with(&overrides)?;
                l.name = format!("lean-release with the [model] of {}", path.display());
                l
            }
        }
        None => lean_release_with(&overrides)?,
    };
    let s = &loaded.scenario;
    let r = lean_release(s).map_err(|e| crate::error::CliError::Input(e.to_string()))?;
    if args.json {
        let v = serde_json::json!({
            "scenario": loaded.name,
            "model": loaded.model.name,
            "largest_recoverable_lean_deg": r.largest_recoverable_lean_rad.to_degrees(),
            "static_lean_limit_deg": r.static_lean_limit_rad.to_degrees(),
            "torque_onset_s": r.torque_onset_s,
            "peak_torque_nm": r.peak_torque_nm,
            "peak_torque_rate_nmps": r.peak_torque_rate_nmps,
        });
        outln!("{}", serde_json::to_string_pretty(&v).expect("json"))?;
        return Ok(());
    }
    outln!("scenario   {} ({})", loaded.name, loaded.passenger_label)?;
    outln!("model      {}: {}", loaded.model.name, describe_model(s))?;
    outln!(
        "largest recoverable lean  {:.2}° (static limit {:.2}°; Robinovitch et al. 2002: 5.9 ± 1.1°, static 14.9 ± 1.4°)",
        r.largest_recoverable_lean_rad.to_degrees(),
        r.static_lean_limit_rad.to_degrees()
    )?;
    outln!(
        "at that lean: torque onset {:.3} s after release (99 ± 13 ms), peak torque {:.1} N·m (116 ± 32), peak rate {:.0} N·m/s (372 ± 267)",
        r.torque_onset_s, r.peak_torque_nm, r.peak_torque_rate_nmps
    )?;
    Ok(())
}
