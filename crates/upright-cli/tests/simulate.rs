//! `upright simulate`: the summary, the JSON contract, the CSV header, figures.

use crate::{stdout_of, upright};
use serde_json::Value;

#[test]
fn default_run_needs_no_input_and_says_what_happened() {
    let out = stdout_of(upright().arg("simulate"), 0);
    assert!(out.contains("male-50th"), "{out}");
    assert!(out.contains("Lost balance forward at"), "{out}");
    assert!(out.contains("by cop"), "{out}");
}

fn json(args: &[&str]) -> Value {
    let out = stdout_of(upright().args(args), 0);
    serde_json::from_str(&out)
        .unwrap_or_else(|e| panic!("stdout is not one JSON object ({e}): {out}"))
}

#[test]
fn json_summary_has_the_contracted_shape() {
    let v = json(&["simulate", "--json"]);
    assert_eq!(v["outcome"], "lost-balance");
    assert!(v["foot_off_s"].as_f64().unwrap() > 0.5);
    assert_eq!(v["direction"], "forward");
    assert_eq!(v["criterion"], "cop");
    let criteria = v["criteria"].as_object().unwrap();
    assert_eq!(criteria.len(), 2);
    assert!(criteria["angle"].is_f64() && criteria["cop"].is_f64());
    for k in ["peak_theta_deg", "peak_ankle_torque_nm", "peak_cop_m"] {
        assert!(v[k].is_f64(), "{k}");
    }
}

#[test]
fn balanced_json_has_nulls() {
    let v = json(&[
        "simulate",
        "--json",
        "--set",
        "profile.name=bus-brake-1.0",
        "--set",
        "criteria.use=[\"angle\"]",
        "--set",
        "model.name=quiet-stance",
    ]);
    assert_eq!(v["outcome"], "balanced");
    assert!(v["foot_off_s"].is_null() && v["direction"].is_null() && v["criterion"].is_null());
    assert!(v["criteria"]["angle"].is_null());
}

#[test]
fn set_overrides_facing() {
    let v = json(&["simulate", "--json", "--set", "passenger.facing=backward"]);
    assert_eq!(v["direction"], "backward");
    assert_eq!(v["passenger"]["facing"], "backward");
}

#[test]
fn trajectory_csv_has_the_contracted_header() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("run.csv");
    stdout_of(upright().args(["simulate", "--trajectory"]).arg(&path), 0);
    let text = std::fs::read_to_string(&path).unwrap();
    let mut lines = text.lines();
    assert_eq!(
        lines.next().unwrap(),
        "time_s,accel_mps2,theta_rad,omega_radps,ankle_torque_nm,passive_torque_nm,active_torque_nm,stiffness_nm_per_rad,cop_m,xcom_m"
    );
    let rows: Vec<&str> = lines.collect();
    assert!(rows.len() > 100);
    for row in &rows {
        let cells: Vec<&str> = row.split(',').collect();
        assert_eq!(cells.len(), 10);
        for (i, c) in cells.iter().enumerate() {
            assert!(
                c.parse::<f64>().is_ok() || (i == 7 && c.is_empty()),
                "cell {i} `{c}` in `{row}`"
            );
        }
    }
}

#[test]
fn plot_writes_ten_figures() {
    let dir = tempfile::tempdir().unwrap();
    stdout_of(upright().args(["simulate", "--plot"]).arg(dir.path()), 0);
    let mut names: Vec<String> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(names.len(), 10, "{names:?}");
    for fig in ["accel", "theta", "stiffness", "motion", "foot"] {
        for ext in ["svg", "png"] {
            assert!(
                names.contains(&format!("default-{fig}.{ext}")),
                "{fig}.{ext} in {names:?}"
            );
        }
    }
}

/// A profile preset takes trapezoid keys as overrides (the help text's own example):
/// the same answer as writing the modified trapezoid out in full.
#[test]
fn preset_profile_values_can_be_overridden() {
    let a = json(&["simulate", "--json", "--set", "profile.peak_mps2=-2.0"]);
    let b = json(&[
        "simulate",
        "--json",
        "--set",
        "profile={kind=\"trapezoid\", onset_s=0.5, jerk_mps3=9.3, peak_mps2=-2.0, hold_s=2.0}",
    ]);
    assert_eq!(a["foot_off_s"], b["foot_off_s"]);
    assert!(
        a["profile"].as_str().unwrap().contains("modified"),
        "{}",
        a["profile"]
    );
}

/// `--set preset=NAME` without a file runs that preset, exactly as the preset's file.
#[test]
fn set_preset_without_a_file_runs_that_preset() {
    let a = json(&["simulate", "--json", "--set", "preset=report-2021-low-back"]);
    let b = json(&[
        "simulate",
        "--json",
        "crates/upright/presets/report-2021-low-back.toml",
    ]);
    assert_eq!(a["peak_theta_deg"], b["peak_theta_deg"]);
    assert_eq!(a["passenger"]["facing"], "backward");
    assert_eq!(a["scenario"], "report-2021-low-back");
}
