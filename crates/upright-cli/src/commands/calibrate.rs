//! `upright calibrate`: fit scenario keys to a calibration dataset.

use crate::args::CalibrateArgs;
use crate::error::{CliError, CliResult};
use crate::output::atomic::write_atomic;
use upright::batch::{cross_validate, fit, FreeKey, Prediction, Role};
use upright::files::{load_dataset, parse_free_key};

fn table(predictions: &[Prediction]) -> String {
    let mut out = format!(
        "{:<36} {:<30} {:>10} {:>8} {:>10} {:>7}  role\n",
        "case", "observed", "value", "sd", "predicted", "z"
    );
    for p in predictions {
        out.push_str(&format!(
            "{:<36} {:<30} {:>10.4} {:>8.4} {:>10.4} {:>7.2}  {}\n",
            p.name,
            p.observable,
            p.observed,
            p.sd,
            p.predicted,
            p.z,
            match p.role {
                Role::Fit => "fit",
                Role::Check => "check",
            }
        ));
    }
    out
}

/// The fitted keys as a scenario overlay: `[section] key = value`.
///
/// The fit cases' own `[model]` table (the base model and any fixed keys) comes first,
/// so the overlay rebuilds the fitted model; `base_model` is that table.
pub fn overlay_toml(
    values: &[(String, f64)],
    base_model: Option<&toml::Table>,
    dataset: &std::path::Path,
) -> String {
    let mut t = toml::Table::new();
    if let Some(m) = base_model {
        t.insert("model".into(), toml::Value::Table(m.clone()));
    }
    for (key, v) in values {
        let mut parts: Vec<&str> = key.split('.').collect();
        let leaf = parts.pop().expect("a key");
        let mut cur = &mut t;
        for p in parts {
            cur = cur
                .entry(p.to_string())
                .or_insert_with(|| toml::Value::Table(toml::Table::new()))
                .as_table_mut()
                .expect("a section");
        }
        cur.insert(leaf.to_string(), toml::Value::Float(*v));
    }
    format!(
        "# Written by `upright calibrate {}` (upright {}).\n# Use it as the scenario file of any command (it lays the fitted keys over the\n# built-in default scenario), or copy its tables into yours.\npreset = \"default\"\n{}",
        dataset.display(),
        env!("CARGO_PKG_VERSION"),
        toml::to_string(&t).expect("a table serialises")
    )
}

/// Runs the command.
pub fn run(args: &CalibrateArgs) -> CliResult {
    let data = load_dataset(&args.dataset)?;
    let keys: Vec<FreeKey> = if args.fit.is_empty() {
        data.fit.clone()
    } else {
        args.fit
            .iter()
            .map(|f| parse_free_key(f).map_err(|e| CliError::Input(format!("--fit: {e}"))))
            .collect::<CliResult<_>>()?
    };
    if keys.is_empty() {
        return Err(CliError::Input(format!(
            "{}: no free keys: fix: give --fit KEY=LO:HI, or a [fit] table in the dataset",
            args.dataset.display()
        )));
    }
    // The overlay can only rebuild the fitted model if every fit case shares one
    // `[model]` table (base model and fixed keys).
    let models: Vec<Option<&toml::Table>> = data
        .cases
        .iter()
        .filter(|c| c.role == Role::Fit)
        .map(|c| c.scenario.get("model").and_then(toml::Value::as_table))
        .collect();
    let base_model = models.first().copied().flatten().cloned();
    if let Some(out) = &args.output {
        crate::output::atomic::check_file("--output", out)?;
        if models.iter().any(|m| *m != base_model.as_ref()) {
            return Err(CliError::Input(format!(
                "--output {}: the fit cases use different [model] tables, so no one overlay rebuilds the fitted model\n  fix: give every fit case the same [model] table, or run without --output",
                out.display()
            )));
        }
    }
    let show = !args.json;
    let f = fit(&data, &data.cases, &keys, |i, n| {
        if show && i < n {
            err!("\rcalibrate: start {}/{n}", i + 1);
        } else if show {
            errln!("\rcalibrate: {n} starts done   ");
        }
    })
    .map_err(|e| CliError::Input(e.to_string()))?;
    let cv = if args.cross_validate {
        Some(
            cross_validate(&data, &keys, |i, n| {
                if show && i < n {
                    err!("\rcross-validate: {}/{n}", i + 1);
                } else if show {
                    err!("\n");
                }
            })
            .map_err(|e| CliError::Input(e.to_string()))?,
        )
    } else {
        None
    };
    if let Some(out) = &args.output {
        write_atomic(
            out,
            overlay_toml(&f.values, base_model.as_ref(), &args.dataset).as_bytes(),
        )?;
    }
    if args.json {
        let v = serde_json::json!({
            "dataset": args.dataset.display().to_string(),
            "values": f.values.iter().map(|(k, v)| (k.clone(), serde_json::json!(v))).collect::<serde_json::Map<_, _>>(),
            "objective": f.objective,
            "score": f.score,
            "evaluations": f.evaluations,
            "cases": f.predictions,
            "cross_validation": cv,
        });
        outln!("{}", serde_json::to_string_pretty(&v).expect("json"))?;
        return Ok(());
    }
    outln!(
        "fitted ({} evaluations, objective {:.4}):",
        f.evaluations,
        f.objective
    )?;
    for (k, v) in &f.values {
        outln!("  {k} = {v:.6}")?;
    }
    outln!()?;
    out!("{}", table(&f.predictions))?;
    outln!()?;
    outln!(
        "fit score (RMS z, fit cases): {:.3}; check score (RMS z, check cases): {:.3}; prior: {:.3}",
        f.score.fit_rms_z, f.score.check_rms_z, f.score.prior
    )?;
    if let Some(cv) = cv {
        outln!("\nleave-one-out (each fit case predicted by a fit without it):")?;
        out!("{}", table(&cv))?;
        let rms = (cv.iter().map(|p| p.z * p.z).sum::<f64>() / cv.len().max(1) as f64).sqrt();
        outln!("leave-one-out RMS z: {rms:.3}")?;
    }
    Ok(())
}
