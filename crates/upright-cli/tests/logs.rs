//! Big acceleration logs (issue 10): peak memory of a load, a log outside the run,
//! sweeps over a log. (That a command parses a log once is tested in the library:
//! `crates/upright/tests/logs.rs`, which can count parses.)

use crate::{stderr_of, stdout_of, upright};
use std::fs;
use std::path::Path;

/// A 10 kHz log of `rows` samples with a braking pulse from 1 s to 3 s.
fn write_log(path: &Path, rows: usize) {
    let mut text = String::with_capacity(rows * 20);
    text.push_str("# logger\ntime_s,accel_mps2\n");
    for i in 0..rows {
        let t = i as f64 * 1e-4;
        let a = if (1.0..3.0).contains(&t) { -2.5 } else { 0.0 };
        text.push_str(&format!("{t:.4},{a:.5}\n"));
    }
    fs::write(path, text).unwrap();
}

/// Peak resident memory of the command \[bytes\] and its exit status (Linux:
/// `wait4`'s rusage of that child alone).
#[cfg(target_os = "linux")]
#[allow(clippy::zombie_processes)] // reaped by wait4, which std does not know of
fn peak_rss(c: &mut std::process::Command) -> (u64, i32) {
    let child = c
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let pid = child.id() as libc::pid_t;
    let mut status = 0;
    // SAFETY: plain system call on our own child; the structs are written by it.
    let mut usage: libc::rusage = unsafe { std::mem::zeroed() };
    let r = unsafe { libc::wait4(pid, &mut status, 0, &mut usage) };
    assert_eq!(r, pid, "wait4");
    (usage.ru_maxrss as u64 * 1024, libc::WEXITSTATUS(status))
}

/// Loading a 2·10⁶-sample log (38 MB) keeps the process within about 2 × the
/// samples × 16 bytes (+ the binary's own few MB). Before: the file, a copy of it,
/// a line table and doubling arrays, about 5× the samples.
#[cfg(target_os = "linux")]
#[test]
fn loading_a_big_log_stays_near_its_samples() {
    let dir = tempfile::tempdir().unwrap();
    let rows = 2_000_000;
    write_log(&dir.path().join("big.csv"), rows);
    let s = dir.path().join("s.toml");
    fs::write(
        &s,
        "duration_s = 5\n[profile]\nkind = \"samples\"\ncsv = \"big.csv\"\n",
    )
    .unwrap();
    let (rss, status) = peak_rss(upright().arg("check").arg(&s));
    assert_eq!(status, 0);
    let samples = rows as u64 * 16;
    eprintln!(
        "peak RSS {:.1} MB for {:.1} MB of samples",
        rss as f64 / 1e6,
        samples as f64 / 1e6
    );
    assert!(
        rss < 2 * samples + (16 << 20),
        "peak RSS {} MB for {} MB of samples",
        rss >> 20,
        samples >> 20
    );
}

/// A log entirely before t = 0 would be its last value held from the start (a
/// step the log never had): refused, as a log that starts after the end is
/// (`misleading.rs`).
#[test]
fn a_log_that_ends_before_the_run_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("neg.csv");
    fs::write(&csv, "time_s,accel_mps2\n-5,0\n-4,-3\n").unwrap();
    let err = stderr_of(upright().arg("simulate").arg("--profile-csv").arg(&csv), 2);
    assert!(
        err.contains("profile.time_s")
            && err.contains("-4 s is the last sample's time, before the run starts")
            && err.contains("fix:"),
        "{err}"
    );
    assert_eq!(err.lines().filter(|l| l.starts_with("error:")).count(), 1);
}

/// `sweep --vary duration_s` with a value that ends before the log starts is
/// refused before any case runs.
#[test]
fn a_sweep_value_outside_the_log_is_refused_up_front() {
    let dir = tempfile::tempdir().unwrap();
    fs::write(
        dir.path().join("late.csv"),
        "time_s,accel_mps2\n2,0\n2.5,-2\n4,-2\n",
    )
    .unwrap();
    let s = dir.path().join("s.toml");
    fs::write(&s, "[profile]\nkind = \"samples\"\ncsv = \"late.csv\"\n").unwrap();
    let err = stderr_of(
        upright()
            .arg("sweep")
            .arg(&s)
            .args(["--vary", "duration_s=1,5"]),
        2,
    );
    assert!(
        err.contains("--vary duration_s: value 1") && err.contains("first sample"),
        "{err}"
    );
}

/// A sweep over a log (every case through the full resolver: the mass rescales
/// the ankle and controller) gives each case the foot-off time `simulate` gives
/// it: the shared samples are the log's.
#[test]
fn a_sweep_over_a_log_agrees_with_simulate() {
    let dir = tempfile::tempdir().unwrap();
    write_log(&dir.path().join("log.csv"), 40_000);
    let s = dir.path().join("s.toml");
    fs::write(
        &s,
        "duration_s = 4\n[profile]\nkind = \"samples\"\ncsv = \"log.csv\"\n",
    )
    .unwrap();
    let rows = stdout_of(
        upright()
            .arg("sweep")
            .arg(&s)
            .args(["--vary", "passenger.mass_kg=60,95"]),
        0,
    );
    let mut lines = rows.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = header.iter().position(|h| *h == "foot_off_s").unwrap();
    for (line, mass) in lines.zip(["60", "95"]) {
        let swept = line.split(',').nth(col).unwrap().to_string();
        let json = stdout_of(
            upright().arg("simulate").arg(&s).args([
                "--json",
                "--set",
                &format!("passenger.mass_kg={mass}"),
            ]),
            0,
        );
        let v: serde_json::Value = serde_json::from_str(&json).unwrap();
        let single = v["foot_off_s"].as_f64().expect("loses balance");
        assert_eq!(swept.parse::<f64>().unwrap(), single, "mass {mass}");
    }
}
