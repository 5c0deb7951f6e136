//! Output files: written through exclusive temporary files, symlinks followed and
//! kept, every path checked before the first case, all replaced together or none;
//! numbers in shortest round-trip form.

use crate::{stderr_of, upright, upright_process};
use std::fs;
use std::os::unix::fs::PermissionsExt;
use std::path::Path;
use std::time::Instant;

/// The names in `dir`, sorted.
fn names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

#[test]
fn symlinked_output_replaces_the_file_it_points_to_and_keeps_the_link() {
    let dir = tempfile::tempdir().unwrap();
    let real = dir.path().join("real.csv");
    fs::write(&real, "old").unwrap();
    let link = dir.path().join("link.csv");
    std::os::unix::fs::symlink("real.csv", &link).unwrap();
    stderr_of(
        upright()
            .args(["sweep", "--vary", "profile.peak_mps2=-1:-2:3", "--output"])
            .arg(&link),
        0,
    );
    assert!(fs::symlink_metadata(&link)
        .unwrap()
        .file_type()
        .is_symlink());
    let rows = fs::read_to_string(&real).unwrap();
    assert!(
        rows.starts_with("case,") && rows.lines().count() == 4,
        "{rows}"
    );
    // link.meta.json: the sweep's sidecar (docs/sweeps.md).
    assert_eq!(
        names(dir.path()),
        ["link.csv", "link.meta.json", "real.csv"]
    );
}

/// A link to a file that does not exist yet creates that file.
#[test]
fn dangling_symlink_output_creates_its_target() {
    let dir = tempfile::tempdir().unwrap();
    let link = dir.path().join("t.csv");
    std::os::unix::fs::symlink("made.csv", &link).unwrap();
    stderr_of(upright().arg("simulate").arg("--trajectory").arg(&link), 0);
    assert!(fs::symlink_metadata(&link)
        .unwrap()
        .file_type()
        .is_symlink());
    assert!(fs::read_to_string(dir.path().join("made.csv"))
        .unwrap()
        .starts_with("time_s,"));
}

/// A new file gets the mode a plain create would give it (not the temporary
/// file's 0600); an existing one keeps its mode.
#[test]
fn outputs_get_the_targets_mode() {
    let dir = tempfile::tempdir().unwrap();
    let reference = dir.path().join("reference");
    fs::write(&reference, "").unwrap();
    let umasked = fs::metadata(&reference).unwrap().permissions().mode() & 0o777;
    let new = dir.path().join("new.csv");
    let kept = dir.path().join("kept.csv");
    fs::write(&kept, "old").unwrap();
    fs::set_permissions(&kept, fs::Permissions::from_mode(0o640)).unwrap();
    for p in [&new, &kept] {
        stderr_of(upright().arg("simulate").arg("--trajectory").arg(p), 0);
    }
    let mode = |p: &Path| fs::metadata(p).unwrap().permissions().mode() & 0o777;
    assert_eq!(mode(&new), umasked);
    assert_eq!(mode(&kept), 0o640);
}

/// `--plot` naming a file fails before the run, and the trajectory of the same
/// run is not replaced.
#[test]
fn a_bad_plot_path_replaces_no_other_output() {
    let dir = tempfile::tempdir().unwrap();
    let traj = dir.path().join("t.csv");
    fs::write(&traj, "precious").unwrap();
    let afile = dir.path().join("afile");
    fs::write(&afile, "a file").unwrap();
    let err = stderr_of(
        upright()
            .arg("simulate")
            .arg("--trajectory")
            .arg(&traj)
            .arg("--plot")
            .arg(&afile),
        1,
    );
    assert!(
        err.contains("--plot") && err.contains("not a directory"),
        "{err}"
    );
    assert!(err.contains("fix:"), "{err}");
    assert_eq!(fs::read_to_string(&traj).unwrap(), "precious");
    assert_eq!(fs::read_to_string(&afile).unwrap(), "a file");
    assert_eq!(names(dir.path()), ["afile", "t.csv"]);
}

/// A missing directory is named as such, not through a hidden temporary file.
#[test]
fn a_missing_directory_is_named() {
    let dir = tempfile::tempdir().unwrap();
    let target = dir.path().join("nodir/t.csv");
    let err = stderr_of(
        upright().arg("simulate").arg("--trajectory").arg(&target),
        1,
    );
    assert!(
        err.contains("--trajectory") && err.contains("nodir") && err.contains("does not exist"),
        "{err}"
    );
    assert!(!err.contains("upright-tmp"), "{err}");
}

/// `sweep --output DIR` is refused before the first case runs.
#[test]
fn an_output_that_is_a_directory_fails_before_any_case() {
    let dir = tempfile::tempdir().unwrap();
    let started = Instant::now();
    let err = stderr_of(
        upright()
            .args([
                "sweep",
                "--vary",
                "profile.peak_mps2=-1:-3:200000",
                "--output",
            ])
            .arg(dir.path()),
        1,
    );
    assert!(
        err.contains("--output") && err.contains("is a directory"),
        "{err}"
    );
    assert!(!err.contains("cases ("), "no case may run: {err}");
    assert!(started.elapsed().as_secs_f64() < 2.0);
    assert!(names(dir.path()).is_empty());
}

/// A run that fails after its files were written (here: stdout is full) renames
/// none of them into place.
#[test]
fn a_run_that_fails_late_replaces_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let traj = dir.path().join("t.csv");
    fs::write(&traj, "precious").unwrap();
    let figs = dir.path().join("figs");
    let full = fs::OpenOptions::new()
        .write(true)
        .open("/dev/full")
        .unwrap();
    let out = upright_process()
        .arg("simulate")
        .arg("--trajectory")
        .arg(&traj)
        .arg("--plot")
        .arg(&figs)
        .stdout(full)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    assert_eq!(fs::read_to_string(&traj).unwrap(), "precious");
    assert_eq!(
        names(dir.path()),
        ["t.csv"],
        "no figure directory, no temporary file"
    );
}

/// A state that decays to 1e-300 is written as `9.99…e-301`, not as 300 digits.
#[test]
fn tiny_values_are_written_in_exponent_form() {
    let dir = tempfile::tempdir().unwrap();
    let traj = dir.path().join("t.csv");
    stderr_of(
        upright()
            .args(["simulate", "--set", "initial.theta_rad=1e-300"])
            .args([
                "--set",
                "profile.peak_mps2=-0.0001",
                "--set",
                "duration_s=2",
            ])
            .arg("--trajectory")
            .arg(&traj),
        0,
    );
    let csv = fs::read_to_string(&traj).unwrap();
    let longest = csv.split([',', '\n']).map(str::len).max().unwrap();
    // At most 26: a sign, "0.00000" and 17 significant digits just above 1e-6.
    assert!(longest <= 26, "a field of {longest} characters");
    assert!(csv.contains("e-30"), "{}", &csv[..400]);
}

/// Two outputs of one run naming the same file (here through a symlink): refused
/// before the run, instead of the second silently replacing the first.
#[test]
fn two_outputs_naming_one_file_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let rows = dir.path().join("x.csv");
    let link = dir.path().join("y.csv");
    std::os::unix::fs::symlink("x.csv", &link).unwrap();
    let err = stderr_of(
        upright()
            .args(["population", "--n", "3", "--output"])
            .arg(&rows)
            .arg("--summary")
            .arg(&link),
        2,
    );
    assert!(
        err.contains("--summary") && err.contains("the same file as --output"),
        "{err}"
    );
    assert!(!rows.exists());
}

/// A temporary file left by a killed run (its process is gone) is removed by the
/// next run writing the same target; one of a live process is kept.
#[test]
fn stale_temporary_files_of_killed_runs_are_removed() {
    let dir = tempfile::tempdir().unwrap();
    let mut gone = std::process::Command::new("true").spawn().unwrap();
    let dead_pid = gone.id();
    gone.wait().unwrap();
    let stale = dir.path().join(format!(
        ".t.csv.upright-tmp-{dead_pid}-0123456789abcdef.csv"
    ));
    let live = dir.path().join(format!(
        ".t.csv.upright-tmp-{}-0123456789abcdef.csv",
        std::process::id()
    ));
    let other = dir.path().join(".t.csv.upright-tmp-notes.txt");
    for p in [&stale, &live, &other] {
        fs::write(p, "x").unwrap();
    }
    let err = stderr_of(
        upright()
            .arg("simulate")
            .arg("--trajectory")
            .arg(dir.path().join("t.csv")),
        0,
    );
    assert!(!stale.exists(), "{err}");
    assert!(err.contains("left by a killed run"), "{err}");
    assert!(live.exists() && other.exists());
}
