//! Output streams: a closed stdout pipe ends the run quietly, a full stdout is an
//! error (exit 1, one line), a full stderr changes nothing; never a panic.

use crate::upright_process as upright;
use std::process::{Output, Stdio};

/// Every command that writes to stdout, with small sizes.
const COMMANDS: &[&[&str]] = &[
    &["simulate"],
    &["simulate", "--json"],
    &["check", "crates/upright/presets/default.toml"],
    &["presets"],
    &["reproduce", "report-2021", "--no-plot"],
    &["reproduce", "report-2021", "--no-plot", "--json"],
    &["envelope", "--jerk", "1:2:2"],
    &["population", "--n", "20"],
    &["sweep", "--vary", "profile.peak_mps2=-1:-2:3"],
    &["release"],
    &[
        "calibrate",
        "data/calibration/default.toml",
        "--fit",
        "model.gain_per_mgl=1:2",
    ],
    &["--help"],
];

fn no_panic(out: &Output, what: &str) {
    let err = String::from_utf8_lossy(&out.stderr);
    for bad in [
        "panicked",
        "internal error",
        "RUST_BACKTRACE",
        "stack backtrace",
    ] {
        assert!(!err.contains(bad), "{what}: {err}");
    }
}

fn dev_full() -> std::fs::File {
    std::fs::OpenOptions::new()
        .write(true)
        .open("/dev/full")
        .expect("/dev/full opens for writing")
}

/// The reader of stdout is gone before the command writes anything.
fn with_closed_stdout(args: &[&str]) -> Output {
    let mut child = upright()
        .args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("runs");
    drop(child.stdout.take());
    child.wait_with_output().expect("runs")
}

#[test]
fn closed_stdout_exits_quietly() {
    for args in COMMANDS {
        let out = with_closed_stdout(args);
        no_panic(&out, &args.join(" "));
        assert_eq!(out.status.code(), Some(0), "{args:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!err.contains("error"), "{args:?}: {err}");
    }
}

#[test]
fn full_stdout_is_one_error_line_and_exit_1() {
    for args in COMMANDS {
        let out = upright()
            .args(*args)
            .stdout(dev_full())
            .stderr(Stdio::piped())
            .output()
            .unwrap();
        no_panic(&out, &args.join(" "));
        assert_eq!(out.status.code(), Some(1), "{args:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        let errors: Vec<&str> = err.lines().filter(|l| l.starts_with("error:")).collect();
        assert_eq!(errors.len(), 1, "{args:?}: {err}");
        assert!(
            errors[0].contains("stdout") && errors[0].contains("No space"),
            "{err}"
        );
    }
}

/// stderr full: warnings and errors are lost, but the exit status is the run's own.
#[test]
fn full_stderr_keeps_the_exit_status() {
    let ok = upright()
        .arg("simulate")
        .stderr(dev_full())
        .stdout(Stdio::piped())
        .output()
        .unwrap();
    assert_eq!(ok.status.code(), Some(0));
    assert!(String::from_utf8_lossy(&ok.stdout).contains("Lost balance"));
    let bad = upright()
        .args(["simulate", "--set", "passenger.mass_kg=0"])
        .stderr(dev_full())
        .stdout(Stdio::piped())
        .output()
        .unwrap();
    assert_eq!(bad.status.code(), Some(2));
    let sweep = upright()
        .args(["population", "--n", "20"])
        .stderr(dev_full())
        .stdout(Stdio::piped())
        .output()
        .unwrap();
    assert_eq!(sweep.status.code(), Some(0));
}
