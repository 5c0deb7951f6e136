//! Results carry their provenance: `--json` has the upright version and the resolved
//! scenario, `upright simulate RUN.json` reruns it to the same bits, and sweep and
//! population CSVs get a `NAME.meta.json` sidecar.

use crate::{stderr_of, stdout_of, upright};
use serde_json::Value;

fn json(text: &str) -> Value {
    serde_json::from_str(text).unwrap_or_else(|e| panic!("{e}: {text}"))
}

/// The summary without the display labels (a rerun's passenger and profile are
/// explicit keys, so their labels say "custom" and "samples").
fn numbers(mut v: Value) -> Value {
    let o = v.as_object_mut().unwrap();
    o.remove("profile");
    o["passenger"].as_object_mut().unwrap().remove("label");
    v
}

#[test]
fn a_json_result_reruns_to_the_same_bits() {
    let dir = tempfile::tempdir().unwrap();
    let runs: [&[&str]; 4] = [
        &["simulate", "--json"],
        &[
            "simulate",
            "scenarios/from-csv.toml",
            "--json",
            "--set",
            "passenger.facing=backward",
        ],
        &["simulate", "scenarios/report-controller.toml", "--json"],
        &[
            "simulate",
            "--json",
            "--set",
            "model.name=quiet-stance",
            "--set",
            "profile.hold_s=0.3",
            "--set",
            "criteria.use=[\"cop\",\"angle\",\"xcom\"]",
        ],
    ];
    for (i, args) in runs.iter().enumerate() {
        let first = stdout_of(upright().args(*args), 0);
        let v = json(&first);
        assert_eq!(v["upright_version"], env!("CARGO_PKG_VERSION"), "{args:?}");
        let s = &v["resolved_scenario"];
        assert!(s["profile"]["kind"].is_string(), "{args:?}: {s}");
        assert!(s["controller"]["kind"].is_string(), "{args:?}: {s}");
        assert!(s["passenger"]["mass_kg"].is_f64(), "{args:?}: {s}");
        let file = dir.path().join(format!("run{i}.json"));
        std::fs::write(&file, &first).unwrap();
        let again = json(&stdout_of(
            upright().arg("simulate").arg(&file).arg("--json"),
            0,
        ));
        // serde_json compares f64 by value: equal numbers are equal bits here.
        assert_eq!(numbers(again), numbers(v), "{args:?}");
    }
}

#[test]
fn a_file_that_is_not_a_result_is_refused_with_the_fix() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("other.json");
    std::fs::write(&file, "{\"outcome\": \"balanced\"}").unwrap();
    let e = stderr_of(upright().arg("simulate").arg(&file), 2);
    assert!(e.contains("has no `resolved_scenario`"), "{e}");
    assert!(e.contains("upright simulate --json"), "{e}");
    std::fs::write(&file, "not json").unwrap();
    let e = stderr_of(upright().arg("simulate").arg(&file), 2);
    assert!(e.contains("is not JSON"), "{e}");
}

#[test]
fn sweep_and_population_csvs_get_a_meta_sidecar() {
    let dir = tempfile::tempdir().unwrap();
    let set = ["--set", "profile.peak_mps2=-1.5"];
    let sim = json(&stdout_of(
        upright().args(["simulate", "--json"]).args(set),
        0,
    ));
    let csv = dir.path().join("grid.csv");
    stdout_of(
        upright()
            .args(["sweep", "--vary", "profile.jerk_mps3=2,4", "--output"])
            .arg(&csv)
            .args(set),
        0,
    );
    let meta = json(&std::fs::read_to_string(dir.path().join("grid.meta.json")).unwrap());
    assert_eq!(meta["upright_version"], env!("CARGO_PKG_VERSION"));
    assert_eq!(meta["command"], "sweep");
    assert_eq!(meta["cases"], 2);
    assert_eq!(meta["cases_written"], 2);
    assert_eq!(
        meta["varied"],
        serde_json::json!([{ "key": "profile.jerk_mps3", "values": [2, 4] }])
    );
    assert_eq!(meta["base_scenario"], sim["resolved_scenario"]);

    let csv = dir.path().join("people.csv");
    stdout_of(
        upright()
            .args([
                "population",
                "--n",
                "3",
                "--seed",
                "7",
                "--group",
                "female-60+",
                "--output",
            ])
            .arg(&csv)
            .args(set),
        0,
    );
    let meta = json(&std::fs::read_to_string(dir.path().join("people.meta.json")).unwrap());
    assert_eq!(meta["command"], "population");
    assert_eq!(
        (&meta["seed"], &meta["n"]),
        (&serde_json::json!(7), &serde_json::json!(3))
    );
    assert_eq!(meta["groups"], serde_json::json!(["female-60+"]));
    assert_eq!(meta["base_scenario"], sim["resolved_scenario"]);

    let csv = dir.path().join("safe.csv");
    stdout_of(
        upright()
            .args(["envelope", "--jerk", "2:4:2", "--output"])
            .arg(&csv)
            .args(set),
        0,
    );
    let meta = json(&std::fs::read_to_string(dir.path().join("safe.meta.json")).unwrap());
    assert_eq!(meta["command"], "envelope");
    assert_eq!(
        (&meta["jerk"], &meta["cases"]),
        (&serde_json::json!("2:4:2"), &serde_json::json!(8))
    );
    assert_eq!(meta["base_scenario"], sim["resolved_scenario"]);
}
