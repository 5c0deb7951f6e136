//! Ctrl-C and SIGTERM: a sweep stops between cases with a valid truncated output
//! and exit 128 + the signal; a second signal stops at once; no temporary file is
//! left behind.

use crate::upright_process;
use std::fs;
use std::path::Path;
use std::process::{Child, Stdio};
use std::time::{Duration, Instant};

/// Four balanced cases of 50,000 s (10⁷ steps, about 2 s each) on one thread.
fn slow_sweep(output: &Path) -> Child {
    upright_process()
        .args([
            "sweep",
            "--threads",
            "1",
            "--vary",
            "profile.peak_mps2=-0.1:-0.2:4",
            "--set",
            "duration_s=50000",
            "--output",
        ])
        .arg(output)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("runs")
}

fn signal(child: &Child, name: &str) {
    let ok = std::process::Command::new("kill")
        .args([name, &child.id().to_string()])
        .status()
        .unwrap();
    assert!(ok.success());
}

fn names(dir: &Path) -> Vec<String> {
    fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect()
}

/// The first signal stops after the case in flight: the file holds the header and
/// whole rows numbered from 0, fewer than all, and the status is 128 + signal.
fn stops_between_cases(name: &str, status: i32) {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("o.csv");
    let child = slow_sweep(&out);
    std::thread::sleep(Duration::from_millis(500));
    signal(&child, name);
    let res = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&res.stderr);
    assert_eq!(res.status.code(), Some(status), "{err}");
    assert!(err.contains("interrupted"), "{err}");
    let csv = fs::read_to_string(&out).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert!(
        lines[0].starts_with("case,profile.peak_mps2,outcome"),
        "{csv}"
    );
    assert!(
        lines.len() < 5,
        "stopped between cases, not after all four: {csv}"
    );
    for (i, l) in lines[1..].iter().enumerate() {
        assert!(l.starts_with(&format!("{i},")), "{csv}");
        assert_eq!(l.split(',').count(), lines[0].split(',').count(), "{csv}");
    }
    // o.meta.json: the sweep's sidecar, committed with the rows (docs/sweeps.md).
    assert_eq!(
        names(dir.path()),
        ["o.csv", "o.meta.json"],
        "no temporary file"
    );
}

#[test]
fn ctrl_c_stops_between_cases_with_exit_130() {
    stops_between_cases("-INT", 130);
}

#[test]
fn sigterm_stops_between_cases_with_exit_143() {
    stops_between_cases("-TERM", 143);
}

/// A second Ctrl-C does not wait for the case in flight: the run ends at once,
/// writes nothing and leaves no temporary file.
#[test]
fn a_second_ctrl_c_stops_at_once() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("o.csv");
    let child = slow_sweep(&out);
    std::thread::sleep(Duration::from_millis(400));
    signal(&child, "-INT");
    std::thread::sleep(Duration::from_millis(100));
    let second = Instant::now();
    signal(&child, "-INT");
    let res = child.wait_with_output().unwrap();
    let waited = second.elapsed().as_secs_f64();
    assert_eq!(res.status.code(), Some(130));
    assert!(waited < 0.5, "took {waited} s after the second Ctrl-C");
    assert!(names(dir.path()).is_empty(), "{:?}", names(dir.path()));
}
