//! Runs that used to complete with exit 0 and a misleading answer: now an error
//! naming the field, the value and the fix, or an honest result.

use crate::{stderr_of, stdout_of, upright};
use std::fs;

/// Epoch-millisecond timestamps with a short `duration_s`: the run would see no
/// acceleration and "keep balance"; now refused.
#[test]
fn a_log_that_starts_after_the_run_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    fs::write(
        dir.path().join("epoch.csv"),
        "time_ms,accel_mps2\n1700000000000,0\n1700000001000,-3\n1700000005000,-3\n",
    )
    .unwrap();
    let s = dir.path().join("s.toml");
    fs::write(
        &s,
        "duration_s = 5\n[profile]\nkind = \"samples\"\ncsv = \"epoch.csv\"\n",
    )
    .unwrap();
    let err = stderr_of(upright().arg("simulate").arg(&s), 2);
    assert!(
        err.contains("1.7e9 s") && err.contains("duration_s = 5") && err.contains("fix:"),
        "{err}"
    );
    assert_eq!(err.lines().filter(|l| l.starts_with("error:")).count(), 1);
}

/// `--profile-csv` replaces the whole profile: a `--set profile.…` beside it used
/// to be dropped silently.
#[test]
fn profile_csv_with_a_profile_set_is_refused() {
    let err = stderr_of(
        upright().args([
            "simulate",
            "--profile-csv",
            "scenarios/bus-log.csv",
            "--set",
            "profile.peak_mps2=-2",
        ]),
        2,
    );
    assert!(
        err.contains("--set profile.peak_mps2=-2") && err.contains("--profile-csv"),
        "{err}"
    );
    // Other keys still combine with the log.
    stdout_of(
        upright().args([
            "simulate",
            "--profile-csv",
            "scenarios/bus-log.csv",
            "--set",
            "passenger.facing=backward",
        ]),
        0,
    );
}

/// `[population] delay_s = 0` printed "NaN%" for every group (every case invalid).
#[test]
fn a_population_without_delay_has_real_shares() {
    let dir = tempfile::tempdir().unwrap();
    let s = dir.path().join("p.toml");
    fs::write(&s, "[population]\ndelay_s = 0\n").unwrap();
    let err = stderr_of(upright().arg("population").arg(&s).args(["--n", "20"]), 0);
    assert!(!err.contains("NaN"), "{err}");
    assert!(err.contains("0 invalid"), "{err}");
}

/// A huge bad CSV field is not echoed whole to stderr.
#[test]
fn a_huge_bad_csv_field_is_truncated_in_the_message() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("big.csv");
    fs::write(
        &p,
        format!("time_s,accel_mps2\n0,0\n1,{}\n", "y".repeat(1 << 20)),
    )
    .unwrap();
    let err = stderr_of(upright().args(["simulate", "--profile-csv"]).arg(&p), 2);
    assert!(err.len() < 1000, "{} bytes of stderr", err.len());
    assert!(err.contains("big.csv:3"), "{err}");
}
