//! One scenario, one answer: `simulate`, `sweep` and `envelope` give the same result
//! for the same scenario (issue 8). The key-by-key agreement test is in the library
//! (crates/upright/tests/agreement.rs); these run the commands a user typed.

use crate::{stdout_of, upright};

fn temp_dir() -> tempfile::TempDir {
    tempfile::tempdir().unwrap()
}

/// `--set` on the default (preset) profile reached `simulate` but not `sweep`: the
/// sweep expanded the preset to its own trapezoid and dropped the override (it
/// reported the unmodified −2.5 m/s² pulse's foot-off at 0.842 s).
#[test]
fn sweep_keeps_a_set_override_of_the_preset_profile() {
    let sim: serde_json::Value = serde_json::from_str(&stdout_of(
        upright().args(["simulate", "--json", "--set", "profile.peak_mps2=-0.3"]),
        0,
    ))
    .unwrap();
    let out = stdout_of(
        upright().args([
            "sweep",
            "--set",
            "profile.peak_mps2=-0.3",
            "--vary",
            "profile.jerk_mps3=9.3",
        ]),
        0,
    );
    let row: Vec<&str> = out.lines().nth(1).unwrap().split(',').collect();
    // case, profile.jerk_mps3, outcome, foot_off_s, …
    assert_eq!(row[2], sim["outcome"].as_str().unwrap(), "{out}\n{sim}");
    let foot_off = |v: &str| v.parse::<f64>().ok().map(f64::to_bits);
    assert_eq!(
        foot_off(row[3]),
        sim["foot_off_s"].as_f64().map(f64::to_bits),
        "{out}\n{sim}"
    );
}

/// A preset profile with an override and the identical explicit trapezoid have the
/// same envelope (the override was dropped: the preset's 2 s hold was used).
#[test]
fn envelope_of_a_modified_preset_equals_that_of_its_trapezoid() {
    let dir = temp_dir();
    let preset = dir.path().join("preset.toml");
    let trapezoid = dir.path().join("trapezoid.toml");
    std::fs::write(
        &preset,
        "[profile]\nkind = \"preset\"\nname = \"bus-brake-2.5\"\nhold_s = 0.05\n",
    )
    .unwrap();
    std::fs::write(
        &trapezoid,
        "[profile]\nkind = \"trapezoid\"\nonset_s = 0.5\njerk_mps3 = 9.3\npeak_mps2 = -2.5\nhold_s = 0.05\n",
    )
    .unwrap();
    let run = |file: &std::path::Path| {
        stdout_of(
            upright()
                .arg("envelope")
                .arg(file)
                .args(["--jerk", "9.3:9.3:1"]),
            0,
        )
    };
    let (a, b) = (run(&preset), run(&trapezoid));
    assert_eq!(a, b);
    assert_eq!(a.lines().count(), 5, "{a}");
}

/// A `[population]` table that `population` refuses is refused by `check` and
/// `simulate` too (they said "ok" and ran).
#[test]
fn a_bad_population_table_is_refused_by_every_command() {
    let dir = temp_dir();
    let file = dir.path().join("pop.toml");
    std::fs::write(&file, "[population]\nfacing_backward_shar = 0.3\n").unwrap();
    for command in ["check", "simulate", "population"] {
        let e = crate::stderr_of(upright().arg(command).arg(&file), 2);
        assert!(
            e.contains("population.facing_backward_shar"),
            "{command}: {e}"
        );
        assert!(e.contains("pop.toml:2"), "{command}: the line: {e}");
        assert!(
            e.contains("facing_backward_share"),
            "{command}: the fix: {e}"
        );
    }
}
