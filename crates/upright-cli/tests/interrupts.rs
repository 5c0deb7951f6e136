//! Ctrl-C and SIGTERM: a sweep stops between cases with a valid truncated output
//! and exit 128 + the signal; a second signal stops at once; a single long
//! `simulate` stops inside the run within a second and writes nothing; an
//! `envelope` stops inside its cases within a second with a valid truncated output;
//! no temporary file is left behind.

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

/// The first signal stops the case in flight inside its run, within a second: the
/// file holds the header and whole rows numbered from 0, fewer than all (the cut
/// case has no row), and the status is 128 + signal.
fn stops_between_cases(name: &str, status: i32) {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("o.csv");
    let child = slow_sweep(&out);
    std::thread::sleep(Duration::from_millis(500));
    let sent = Instant::now();
    signal(&child, name);
    let (res, waited) = finish(child, sent);
    let err = String::from_utf8_lossy(&res.stderr);
    assert_eq!(res.status.code(), Some(status), "{err}");
    assert!(err.contains("interrupted"), "{err}");
    // The case in flight (about 2 s of computing) is stopped inside its run.
    assert!(waited < 1.0, "took {waited} s after the signal");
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

/// A second Ctrl-C never waits: the run ends within half a second of it with 130
/// and leaves no temporary file. Since the first Ctrl-C stops the case in flight
/// inside its run, the graceful stop may finish first (a valid truncated output
/// and its sidecar); otherwise nothing is written.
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
    let mut left = names(dir.path());
    left.sort();
    assert!(
        left.is_empty() || left == ["o.csv", "o.meta.json"],
        "{left:?}"
    );
}

/// Waits for `child` and returns its output and the time it took after `since`.
fn finish(child: Child, since: Instant) -> (std::process::Output, f64) {
    let out = child.wait_with_output().unwrap();
    (out, since.elapsed().as_secs_f64())
}

/// A balanced 10⁸-step run (the most a scenario may ask for: about 20 s of
/// computing), its trajectory streamed to `trajectory`.
fn long_simulate(trajectory: &Path) -> Child {
    upright_process()
        .args([
            "simulate",
            "--set",
            "duration_s=100000",
            "--set",
            "time_step_s=0.001",
            "--set",
            "profile.peak_mps2=-0.2",
            "--trajectory",
        ])
        .arg(trajectory)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("runs")
}

/// The first signal stops a single long run inside it, within a second: status
/// 128 + signal, nothing on stdout, the existing trajectory file left as it was,
/// and the temporary file it was streaming to removed.
fn simulate_stops_inside_the_run(name: &str, status: i32) {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("t.csv");
    fs::write(&out, "the previous run\n").unwrap();
    let child = long_simulate(&out);
    // The run has started once its temporary file is there.
    let started = Instant::now();
    while names(dir.path()).len() < 2 && started.elapsed() < Duration::from_secs(20) {
        std::thread::sleep(Duration::from_millis(20));
    }
    std::thread::sleep(Duration::from_millis(300));
    let sent = Instant::now();
    signal(&child, name);
    let (res, waited) = finish(child, sent);
    let err = String::from_utf8_lossy(&res.stderr);
    assert_eq!(res.status.code(), Some(status), "{err}");
    assert!(waited < 2.0, "took {waited} s after the signal");
    assert!(
        err.contains("interrupted") && err.contains("no output written"),
        "{err}"
    );
    assert!(
        res.stdout.is_empty(),
        "{}",
        String::from_utf8_lossy(&res.stdout)
    );
    assert_eq!(fs::read_to_string(&out).unwrap(), "the previous run\n");
    assert_eq!(names(dir.path()), ["t.csv"], "no temporary file");
}

#[test]
fn ctrl_c_stops_a_long_simulate_inside_the_run_with_exit_130() {
    simulate_stops_inside_the_run("-INT", 130);
}

#[test]
fn sigterm_stops_a_long_simulate_inside_the_run_with_exit_143() {
    simulate_stops_inside_the_run("-TERM", 143);
}

/// An envelope whose balanced cases are 10⁸ steps each (about 20 s), on one thread.
fn long_envelope(output: &Path) -> Child {
    upright_process()
        .args([
            "envelope",
            "--jerk",
            "1:2:2",
            "--threads",
            "1",
            "--set",
            "duration_s=100000",
            "--set",
            "time_step_s=0.001",
            "--output",
        ])
        .arg(output)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("runs")
}

/// The first signal stops the envelope inside its cases within a second: status
/// 128 + signal, the output a valid CSV of whole rows (the points finished
/// before the first unfinished one: none here) with its sidecar, no temporary file.
fn envelope_stops_inside_a_case(name: &str, status: i32) {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("e.csv");
    let child = long_envelope(&out);
    std::thread::sleep(Duration::from_millis(1500));
    let sent = Instant::now();
    signal(&child, name);
    let (res, waited) = finish(child, sent);
    let err = String::from_utf8_lossy(&res.stderr);
    assert_eq!(res.status.code(), Some(status), "{err}");
    assert!(waited < 2.0, "took {waited} s after the signal");
    assert!(
        err.contains("interrupted") && err.contains("holds the first"),
        "{err}"
    );
    let csv = fs::read_to_string(&out).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert!(lines[0].starts_with("jerk_mps3,motion,facing"), "{csv}");
    assert!(lines.len() < 9, "stopped before all 8 points: {csv}");
    for l in &lines[1..] {
        assert_eq!(l.split(',').count(), lines[0].split(',').count(), "{csv}");
    }
    assert_eq!(
        names_sorted(dir.path()),
        ["e.csv", "e.meta.json"],
        "no temporary file"
    );
}

fn names_sorted(dir: &Path) -> Vec<String> {
    let mut n = names(dir);
    n.sort();
    n
}

#[test]
fn ctrl_c_stops_a_long_envelope_inside_a_case_with_exit_130() {
    envelope_stops_inside_a_case("-INT", 130);
}

#[test]
fn sigterm_stops_a_long_envelope_inside_a_case_with_exit_143() {
    envelope_stops_inside_a_case("-TERM", 143);
}

/// Two Ctrl-C in a row stop the envelope at once, whichever one it acts on: exit
/// 130 and no temporary file.
#[test]
fn two_ctrl_c_stop_a_long_envelope_at_once() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("e.csv");
    let child = long_envelope(&out);
    std::thread::sleep(Duration::from_millis(1000));
    let sent = Instant::now();
    signal(&child, "-INT");
    signal(&child, "-INT");
    let (res, waited) = finish(child, sent);
    assert_eq!(res.status.code(), Some(130));
    assert!(waited < 2.0, "took {waited} s after the signals");
    assert!(
        names(dir.path()).iter().all(|n| !n.contains("upright-tmp")),
        "{:?}",
        names(dir.path())
    );
}

/// A population of long cases stops inside the case in flight too, with a valid
/// prefix of its rows and no temporary file.
#[test]
fn ctrl_c_stops_a_population_inside_a_case() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("p.csv");
    let child = upright_process()
        .args([
            "population",
            "--threads",
            "1",
            "--n",
            "4",
            "--set",
            "duration_s=50000",
            "--set",
            "profile.peak_mps2=-0.1",
            "--output",
        ])
        .arg(&out)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("runs");
    std::thread::sleep(Duration::from_millis(500));
    let sent = Instant::now();
    signal(&child, "-INT");
    let (res, waited) = finish(child, sent);
    let err = String::from_utf8_lossy(&res.stderr);
    assert_eq!(res.status.code(), Some(130), "{err}");
    assert!(waited < 1.0, "took {waited} s after the signal");
    let csv = fs::read_to_string(&out).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert!(lines[0].starts_with("case,group,"), "{csv}");
    assert!(lines.len() < 5, "{csv}");
    for (i, l) in lines[1..].iter().enumerate() {
        assert!(l.starts_with(&format!("{i},")), "{csv}");
        // A case the signal cut has no row: never an `invalid` one.
        assert!(!l.contains(",invalid,"), "{csv}");
    }
    assert!(
        names(dir.path()).iter().all(|n| !n.contains("upright-tmp")),
        "no temporary file: {:?}",
        names(dir.path())
    );
}
