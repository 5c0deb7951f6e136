//! Where a result came from: the upright version and the scenario as resolved (every
//! key with the value the run used, the profile as its own keys:
//! `upright::scenario_dump`), in `simulate --json` and in the `NAME.meta.json`
//! sidecar of a sweep's, population's or envelope's CSV; and a `--json` result read
//! back as its scenario, so `upright simulate RUN.json` reruns it to the same bits.

use crate::error::{CliError, CliResult};
use anyhow::Context;
use serde_json::{json, Value};
use std::path::{Path, PathBuf};
use upright::files::LoadedScenario;

/// The version of upright that wrote a result.
pub const VERSION: &str = env!("CARGO_PKG_VERSION");

/// The field of a `--json` result that holds its scenario.
pub const SCENARIO_FIELD: &str = "resolved_scenario";

/// The scenario as resolved, with its name, measured foot-off and `[population]`.
pub use upright::files::resolved_scenario;

/// Whether a scenario argument names a `--json` result rather than a TOML file.
pub fn is_run_file(path: &Path) -> bool {
    path.extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("json"))
}

/// The scenario (as TOML text) of a `--json` result file.
pub fn scenario_of_run_file(path: &Path) -> CliResult<String> {
    let bad = |what: String| {
        CliError::Input(format!(
            "{}: {what}\n  fix: give a file written by `upright simulate --json` (its `{SCENARIO_FIELD}` is rerun), or a .toml scenario",
            path.display()
        ))
    };
    let text = std::fs::read_to_string(path)
        .map_err(|e| bad(format!("cannot read the result file ({e})")))?;
    let v: Value = serde_json::from_str(&text).map_err(|e| bad(format!("is not JSON ({e})")))?;
    let scenario = v
        .get(SCENARIO_FIELD)
        .ok_or_else(|| bad(format!("has no `{SCENARIO_FIELD}`")))?;
    let table: toml::Table = serde_json::from_value(scenario.clone())
        .map_err(|e| bad(format!("`{SCENARIO_FIELD}` is not a scenario table ({e})")))?;
    toml::to_string(&table).map_err(|e| bad(format!("`{SCENARIO_FIELD}`: {e}")))
}

/// `NAME.meta.json` beside `NAME.csv` (or beside `NAME` without an extension).
pub fn meta_path(csv: &Path) -> PathBuf {
    csv.with_extension("meta.json")
}

/// What a sweep-like CSV was made from. `what` holds the command's own fields
/// (varied keys, seed, …).
pub fn meta(
    command: &str,
    loaded: &LoadedScenario,
    cases: u64,
    written: u64,
    what: Value,
) -> Value {
    let mut m = json!({
        "upright_version": VERSION,
        "command": command,
        "cases": cases,
        "cases_written": written,
        "base_scenario": resolved_scenario(loaded),
    });
    if let (Some(m), Value::Object(extra)) = (m.as_object_mut(), what) {
        m.extend(extra);
    }
    m
}

/// Stages `NAME.meta.json` beside the `--output` CSV (nothing for stdout); it is
/// committed with the CSV.
pub fn write_meta(output: Option<&Path>, meta: &Value) -> CliResult {
    let Some(csv) = output else { return Ok(()) };
    if crate::output::atomic::is_special(csv) {
        return Ok(());
    }
    let path = meta_path(csv);
    let text = serde_json::to_string_pretty(meta).context("serialising the metadata")?;
    crate::output::atomic::write_atomic(&path, format!("{text}\n").as_bytes())
        .with_context(|| format!("writing {}", path.display()))?;
    Ok(())
}
