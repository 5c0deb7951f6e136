//! `upright release` and `upright calibrate`.

use crate::{stdout_of, upright};
use std::fs;

fn json(args: &[&str]) -> serde_json::Value {
    serde_json::from_str(&stdout_of(upright().args(args), 0)).unwrap()
}

/// The issue's own example: a lean-and-release run is balanced or lost.
#[test]
fn a_lean_release_scenario_runs_with_simulate() {
    let small = json(&[
        "simulate",
        "--set",
        "preset=lean-release",
        "--set",
        "initial.theta_rad=0.08",
        "--json",
    ]);
    assert_eq!(small["outcome"], "balanced", "{small}");
    let large = json(&[
        "simulate",
        "--set",
        "preset=lean-release",
        "--set",
        "initial.theta_rad=0.15",
        "--json",
    ]);
    assert_eq!(large["outcome"], "lost-balance", "{large}");
}

/// `upright release` reports the limit the library computes, within the published
/// range for the default man, and the quiet-stance model's instant torque rise.
#[test]
fn release_reports_the_limit_and_the_torque() {
    let v = json(&["release", "--json"]);
    let deg = v["largest_recoverable_lean_deg"].as_f64().unwrap();
    assert!((4.8..=7.0).contains(&deg), "{v}");
    assert!(v["torque_onset_s"].as_f64().unwrap() > 0.05, "{v}");
    let q = json(&["release", "--json", "--set", "model.name=quiet-stance"]);
    assert!(q["peak_torque_rate_nmps"].as_f64().unwrap() > 5000.0, "{q}");
}

/// The fitted overlay is a scenario file every command takes, and it reproduces the
/// fitted model: the default dataset's fit is the shipped default, so the overlay's
/// run equals the default run.
#[test]
fn the_calibration_overlay_is_a_scenario_file() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("model.toml");
    let v: serde_json::Value = serde_json::from_str(&stdout_of(
        upright()
            .args([
                "calibrate",
                "data/calibration/default.toml",
                "--json",
                "--output",
            ])
            .arg(&out),
        0,
    ))
    .unwrap();
    assert!(v["score"]["fit_rms_z"].as_f64().unwrap().is_finite(), "{v}");
    assert_eq!(v["cases"].as_array().unwrap().len(), 9);
    let text = fs::read_to_string(&out).unwrap();
    assert!(
        text.contains("[model]") && text.contains("gain_per_mgl"),
        "{text}"
    );
    let with = json(&["simulate", out.to_str().unwrap(), "--json"]);
    let default = json(&["simulate", "--json"]);
    assert_eq!(with["foot_off_s"], default["foot_off_s"]);
}

/// A bad --fit names the flag, the value and the fix, exit 2.
#[test]
fn a_bad_fit_range_is_refused() {
    let out = upright()
        .args([
            "calibrate",
            "data/calibration/default.toml",
            "--fit",
            "model.gain_per_mgl=5:1",
        ])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("--fit") && err.contains("LO < HI"), "{err}");
}
