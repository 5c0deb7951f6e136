//! Calibration dataset files (TOML): the format is in docs/calibration.md.
//!
//! ```toml
//! [settings]                       # optional
//! starts = 4                       # Nelder–Mead starts
//! seed = 1
//! max_iters = 400
//!
//! [fit]                            # the free keys when no --fit is given
//! "model.gain_per_mgl" = { lo = 1.0, hi = 5.0, prior_mean = 1.44, prior_sd = 0.5 }
//!
//! [[case]]
//! name = "robinovitch-2002-largest-lean"
//! role = "fit"                     # or "check"
//! weight = 1.0
//! citation = "Robinovitch et al. 2002, J Neurophysiol 88:613"
//! observe = "largest_recoverable_lean_deg"
//! value = 5.9
//! sd = 1.1
//! scenario = { preset = "lean-release" }
//! ```

use crate::batch::calibration::{Case, Dataset, FreeKey, Role, OBSERVABLES, OUTCOME_MARGIN_SD};
use crate::files::scenario_file::{load_str, FileError};
use std::path::Path;
use toml::{Table, Value};

fn err(file: &Path, key: &str, message: String, fix: &str) -> FileError {
    FileError {
        file: Some(file.display().to_string()),
        line: None,
        key: Some(key.to_string()),
        message,
        fix: fix.to_string(),
    }
}

fn number(v: Option<&Value>) -> Option<f64> {
    v.and_then(|v| v.as_float().or(v.as_integer().map(|i| i as f64)))
}

/// Parses a `--fit KEY=LO:HI` argument (no prior).
pub fn parse_free_key(text: &str) -> Result<FreeKey, String> {
    let (key, range) = text
        .split_once('=')
        .ok_or_else(|| format!("`{text}` is not KEY=LO:HI; write e.g. model.gain_per_mgl=1:5"))?;
    let (lo, hi) = range
        .split_once(':')
        .ok_or_else(|| format!("`{range}` is not LO:HI; write e.g. model.gain_per_mgl=1:5"))?;
    let parse = |s: &str| s.trim().parse::<f64>().ok().filter(|v| v.is_finite());
    match (parse(lo), parse(hi)) {
        (Some(lo), Some(hi)) if lo < hi => Ok(FreeKey {
            key: key.trim().to_string(),
            lo,
            hi,
            prior: None,
        }),
        _ => Err(format!(
            "`{range}` is not a range LO:HI with LO < HI; write e.g. {key}=1:5"
        )),
    }
}

/// Reads a dataset file.
pub fn load_dataset(path: &Path) -> Result<Dataset, FileError> {
    let text = std::fs::read_to_string(path).map_err(|e| FileError {
        file: Some(path.display().to_string()),
        line: None,
        key: None,
        message: format!("cannot read: {e}"),
        fix: "check the path".into(),
    })?;
    parse_dataset(&text, path)
}

/// Parses a dataset's text (`path` names it in errors and anchors relative files).
pub fn parse_dataset(text: &str, path: &Path) -> Result<Dataset, FileError> {
    let top: Table = toml::from_str(text).map_err(|e| {
        err(
            path,
            "",
            format!("TOML syntax error: {}", e.message().trim()),
            "see docs/calibration.md for the format",
        )
    })?;
    for k in top.keys() {
        if !["settings", "fit", "case"].contains(&k.as_str()) {
            return Err(err(
                path,
                k,
                format!("unknown key `{k}`"),
                "the keys are: settings, fit, case",
            ));
        }
    }
    let settings = top
        .get("settings")
        .and_then(Value::as_table)
        .cloned()
        .unwrap_or_default();
    let int = |k: &str, default: u64| -> Result<u64, FileError> {
        match settings.get(k) {
            None => Ok(default),
            Some(v) => v
                .as_integer()
                .filter(|i| *i >= 0)
                .map(|i| i as u64)
                .ok_or_else(|| {
                    err(
                        path,
                        &format!("settings.{k}"),
                        format!("{v} is not a count"),
                        "give a whole number ≥ 0",
                    )
                }),
        }
    };
    let starts = int("starts", 4)? as usize;
    let seed = int("seed", 1)?;
    let max_iters = int("max_iters", 400)?;

    let mut fit = Vec::new();
    if let Some(f) = top.get("fit").and_then(Value::as_table) {
        for (key, spec) in f {
            let place = format!("fit.\"{key}\"");
            let t = spec.as_table().ok_or_else(|| {
                err(
                    path,
                    &place,
                    "is not a table".into(),
                    "write { lo = 1.0, hi = 5.0 }",
                )
            })?;
            let (lo, hi) = (number(t.get("lo")), number(t.get("hi")));
            let (Some(lo), Some(hi)) = (lo, hi) else {
                return Err(err(
                    path,
                    &place,
                    "needs lo and hi".into(),
                    "write { lo = 1.0, hi = 5.0 }",
                ));
            };
            if lo >= hi || lo.is_nan() || hi.is_nan() {
                return Err(err(
                    path,
                    &place,
                    format!("lo = {lo} is not below hi = {hi}"),
                    "give lo < hi",
                ));
            }
            let prior = match (number(t.get("prior_mean")), number(t.get("prior_sd"))) {
                (Some(m), Some(s)) if s > 0.0 => Some((m, s)),
                (None, None) => None,
                _ => {
                    return Err(err(
                        path,
                        &place,
                        "a prior needs prior_mean and a prior_sd > 0".into(),
                        "give both, or neither",
                    ))
                }
            };
            fit.push(FreeKey {
                key: key.clone(),
                lo,
                hi,
                prior,
            });
        }
    }

    let mut cases = Vec::new();
    let list = top
        .get("case")
        .and_then(Value::as_array)
        .cloned()
        .unwrap_or_default();
    if list.is_empty() {
        return Err(err(
            path,
            "case",
            "the dataset has no cases".into(),
            "add [[case]] tables",
        ));
    }
    for (i, c) in list.iter().enumerate() {
        let place = format!("case[{i}]");
        let c = c
            .as_table()
            .ok_or_else(|| err(path, &place, "is not a table".into(), "write [[case]]"))?;
        let s = |k: &str| c.get(k).and_then(Value::as_str).map(str::to_string);
        let name = s("name").unwrap_or_else(|| place.clone());
        let place = format!("case \"{name}\"");
        let observe = s("observe").unwrap_or_default();
        let Some(&(_, observable)) = OBSERVABLES.iter().find(|(n, _)| *n == observe) else {
            return Err(err(
                path,
                &format!("{place}.observe"),
                format!("`{observe}` is not an observable"),
                &format!(
                    "use one of: {}",
                    OBSERVABLES
                        .iter()
                        .map(|(n, _)| *n)
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            ));
        };
        let (value, sd) = if observable == crate::batch::calibration::Observable::Outcome {
            let v = match s("value").as_deref() {
                Some("lost-balance") => 1.0,
                Some("balanced") => 0.0,
                _ => {
                    return Err(err(
                        path,
                        &format!("{place}.value"),
                        "an outcome is \"balanced\" or \"lost-balance\"".into(),
                        "write value = \"balanced\"",
                    ))
                }
            };
            let sd = number(c.get("sd")).unwrap_or(OUTCOME_MARGIN_SD);
            if !(sd > 0.0 && sd.is_finite()) {
                return Err(err(
                    path,
                    &format!("{place}.sd"),
                    format!("{sd} is not an SD"),
                    "give an sd > 0 (a share of the limit, e.g. 0.1), or omit it",
                ));
            }
            (v, sd)
        } else {
            let v = number(c.get("value"));
            let sd = number(c.get("sd"));
            match (v, sd) {
                (Some(v), Some(sd)) if v.is_finite() && sd > 0.0 => (v, sd),
                _ => {
                    return Err(err(
                        path,
                        &place,
                        "needs a value and an sd > 0".into(),
                        "write value = 5.9 and sd = 1.1",
                    ))
                }
            }
        };
        let role = match s("role").as_deref() {
            Some("fit") | None => Role::Fit,
            Some("check") => Role::Check,
            Some(other) => {
                return Err(err(
                    path,
                    &format!("{place}.role"),
                    format!("`{other}` is not a role"),
                    "use \"fit\" or \"check\"",
                ))
            }
        };
        let weight = number(c.get("weight")).unwrap_or(1.0);
        if !(weight >= 0.0 && weight.is_finite()) {
            return Err(err(
                path,
                &format!("{place}.weight"),
                format!("{weight} is not a weight"),
                "give a number ≥ 0",
            ));
        }
        let citation = s("citation").ok_or_else(|| {
            err(
                path,
                &format!("{place}.citation"),
                "is missing".into(),
                "cite the source of the observation",
            )
        })?;
        let scenario = c
            .get("scenario")
            .and_then(Value::as_table)
            .cloned()
            .unwrap_or_default();
        let text = toml::to_string(&scenario).expect("a table serialises");
        let loaded = load_str(&text, Some(path), &[]).map_err(|mut e| {
            e.message = format!("in {place}.scenario: {}", e.message);
            e.line = None;
            e
        })?;
        cases.push(Case {
            name,
            scenario: loaded.table,
            observable,
            value,
            sd,
            weight,
            role,
            citation,
        });
    }
    Ok(Dataset {
        cases,
        fit,
        starts,
        seed,
        max_iters,
    })
}
