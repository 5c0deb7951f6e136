//! Scenario files, CSV profiles and `upright check`.

use crate::{stderr_of, stdout_of, upright};
use std::path::PathBuf;

fn example_scenarios() -> Vec<PathBuf> {
    let dir = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenarios"));
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    v.sort();
    assert!(v.len() >= 5);
    v
}

#[test]
fn every_example_scenario_checks_and_runs() {
    for path in example_scenarios() {
        stdout_of(upright().arg("check").arg(&path), 0);
        let out = stdout_of(upright().arg("simulate").arg("--json").arg(&path), 0);
        let v: serde_json::Value = serde_json::from_str(&out).unwrap();
        assert!(v["outcome"].is_string(), "{}", path.display());
    }
}

#[test]
fn profile_csv_with_bom_crlf_and_g_units_is_read() {
    let dir = tempfile::tempdir().unwrap();
    let in_mps2 = dir.path().join("a.csv");
    std::fs::write(
        &in_mps2,
        "\u{feff}time_s,accel_mps2\r\n0,0\r\n0.5,0\r\n1.0,-2.0\r\n4.0,-2.0\r\n",
    )
    .unwrap();
    let in_g = dir.path().join("g.csv");
    let g = 2.0 / 9.81;
    std::fs::write(
        &in_g,
        format!("time_s,accel_g\n0,0\n0.5,0\n1.0,-{g}\n4.0,-{g}\n"),
    )
    .unwrap();
    let a = stdout_of(
        upright()
            .args(["simulate", "--json", "--profile-csv"])
            .arg(&in_mps2),
        0,
    );
    let b = stdout_of(
        upright()
            .args(["simulate", "--json", "--profile-csv"])
            .arg(&in_g),
        0,
    );
    let (a, b): (serde_json::Value, serde_json::Value) = (
        serde_json::from_str(&a).unwrap(),
        serde_json::from_str(&b).unwrap(),
    );
    let (ta, tb) = (
        a["foot_off_s"].as_f64().unwrap(),
        b["foot_off_s"].as_f64().unwrap(),
    );
    assert!((ta - tb).abs() < 1e-9, "{ta} vs {tb}");
}

#[test]
fn profile_csv_that_looks_like_g_warns() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("maybe-g.csv");
    std::fs::write(&p, "time_s,accel_mps2\n0,0\n1,-0.25\n3,-0.25\n").unwrap();
    let err = stderr_of(upright().args(["simulate", "--profile-csv"]).arg(&p), 0);
    assert!(err.contains("warning") && err.contains("accel_g"), "{err}");
}

#[test]
fn check_reports_ok_and_the_model() {
    let out = stdout_of(
        upright().args(["check", "crates/upright/presets/default.toml"]),
        0,
    );
    assert!(out.contains("ok") && out.contains("delayed-pd"), "{out}");
}

/// `upright keys` lists every key of the registry, and one section on request; an
/// unknown section is bad input that names the sections.
#[test]
fn keys_lists_the_registry() {
    let all = stdout_of(upright().arg("keys"), 0);
    for k in upright::files::keys::KEYS {
        assert!(
            all.contains(k.name),
            "`upright keys` does not list {}",
            k.name
        );
    }
    let model = stdout_of(upright().args(["keys", "--section", "model"]), 0);
    assert!(model.contains("model.delay_s") && !model.contains("passenger.mass_kg"));
    let err = stderr_of(upright().args(["keys", "--section", "modle"]), 2);
    assert!(err.contains("modle") && err.contains("model"), "{err}");
}
