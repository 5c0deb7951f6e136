//! `upright reproduce report-2021` and `upright presets`.

use crate::{stdout_of, upright};

#[test]
fn reproduce_prints_the_four_cases_and_says_pulses_are_reconstructed() {
    let out = stdout_of(upright().args(["reproduce", "report-2021", "--no-plot"]), 0);
    assert!(out.contains("RECONSTRUCTED"), "{out}");
    for needle in [
        "low profile  front",
        "low profile  back",
        "high profile front",
        "high profile back",
        "3.360s",
        "0.520s",
    ] {
        assert!(out.contains(needle), "{needle} in {out}");
    }
}

#[test]
fn reproduce_json_carries_all_columns() {
    let out = stdout_of(
        upright().args(["reproduce", "report-2021", "--no-plot", "--json"]),
        0,
    );
    let rows: Vec<serde_json::Value> = serde_json::from_str(&out).unwrap();
    assert_eq!(rows.len(), 4);
    for r in &rows {
        for k in [
            "upright_report_model",
            "upright_report_model_with_cop",
            "upright_default_model",
            "report_model_s",
            "volunteer_s",
        ] {
            assert!(!r[k].is_null(), "{k}");
        }
    }
}

#[test]
fn reproduce_writes_figures_for_each_case() {
    let dir = tempfile::tempdir().unwrap();
    stdout_of(
        upright()
            .args(["reproduce", "report-2021", "--plot"])
            .arg(dir.path()),
        0,
    );
    let n = std::fs::read_dir(dir.path()).unwrap().count();
    assert_eq!(n, 4 * 2 * 10, "4 cases × 2 models × 5 figures × 2 formats");
}

#[test]
fn presets_lists_every_builtin() {
    let out = stdout_of(upright().arg("presets"), 0);
    for name in [
        "male-50th",
        "female-50th",
        "report-2021",
        "report-low",
        "report-high",
        "bus-brake-2.5",
        "report-2021-high-back",
        "default",
    ] {
        assert!(out.contains(name), "{name}");
    }
}
