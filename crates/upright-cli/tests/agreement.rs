//! One scenario, one answer: `simulate`, `sweep` and `envelope` give the same result
//! for the same scenario (issue 8). The key-by-key agreement test is in the library
//! (crates/upright/tests/agreement.rs); these run the commands a user typed.

use crate::{stdout_of, upright};

fn temp_dir() -> tempfile::TempDir {
    tempfile::tempdir().unwrap()
}

/// `--set` on the default (preset) profile reached `simulate` but not `sweep`: the
/// sweep expanded the preset to its own trapezoid and dropped the override.
#[test]
fn sweep_keeps_a_set_override_of_the_preset_profile() {
    let sim: serde_json::Value = serde_json::from_str(&stdout_of(
        upright().args(["simulate", "--json", "--set", "profile.peak_mps2=-0.3"]),
        0,
    ))
    .unwrap();
    assert_eq!(sim["outcome"], "balanced", "{sim}");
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
    assert_eq!((row[2], row[3]), ("balanced", ""), "{out}");
}

/// A preset profile with an override and the identical explicit trapezoid have the
/// same envelope (the override was dropped: the preset's 2 s hold was used, and
/// braking facing forward at 9.3 m/s³ read 0.80 instead of 1.63 m/s²).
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
    let braking_forward: Vec<&str> = a.lines().nth(1).unwrap().split(',').collect();
    assert_eq!(&braking_forward[..3], ["9.3", "braking", "forward"], "{a}");
    let peak: f64 = braking_forward[3].parse().unwrap();
    assert!(
        peak > 1.5,
        "a 0.05 s hold is safe to a larger peak than 2 s: {a}"
    );
}
