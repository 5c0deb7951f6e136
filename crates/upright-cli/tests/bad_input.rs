//! Every class of bad input, as a user meets it (issue 5): exit status 2 and exactly
//! one `error:` message that names the place (file and line, or key), the value and
//! a fix; nothing on stdout; never a panic or a backtrace. Legal but suspicious
//! input runs (exit 0) with a `warning:`.
//!
//! Scenario files, acceleration CSVs (through `--profile-csv` and through `csv =` in
//! a scenario file), the command line, and a run that blows up numerically.

use crate::upright;
use std::path::{Path, PathBuf};
use std::process::Command;

/// A temporary directory holding one file.
struct Fixture {
    _dir: tempfile::TempDir,
    path: PathBuf,
}

fn file(name: &str, bytes: impl AsRef<[u8]>) -> Fixture {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join(name);
    std::fs::write(&path, bytes).unwrap();
    Fixture { _dir: dir, path }
}

/// (exit status, stdout, stderr).
fn run(c: &mut Command) -> (i32, String, String) {
    let out = c.output().expect("runs");
    (
        out.status.code().expect("exits, not killed by a signal"),
        String::from_utf8(out.stdout).expect("UTF-8 stdout"),
        String::from_utf8(out.stderr).expect("UTF-8 stderr"),
    )
}

fn assert_no_panic(err: &str) {
    for bad in [
        "panicked",
        "RUST_BACKTRACE",
        "internal error",
        "stack backtrace",
    ] {
        assert!(!err.contains(bad), "`{bad}` reached the user:\n{err}");
    }
}

/// Lines that start an error message (a TOML message may itself say "syntax error:").
fn error_lines(err: &str) -> usize {
    err.lines().filter(|l| l.starts_with("error:")).count()
}

/// Exit 2, nothing on stdout, one `error:` that contains every one of `parts`.
fn refused(c: &mut Command, parts: &[&str]) -> String {
    let (code, out, err) = run(c);
    assert_eq!(code, 2, "exit status; stderr:\n{err}");
    assert!(out.is_empty(), "stdout on a refused run:\n{out}");
    assert_no_panic(&err);
    assert_eq!(error_lines(&err), 1, "one error message:\n{err}");
    assert!(err.starts_with("error:"), "{err}");
    for p in parts {
        assert!(err.contains(p), "`{p}` missing from:\n{err}");
    }
    err
}

/// Exit 0 with no error; returns stderr (warnings).
fn accepted(c: &mut Command) -> (String, String) {
    let (code, out, err) = run(c);
    assert_eq!(code, 0, "exit status; stderr:\n{err}");
    assert_no_panic(&err);
    assert_eq!(error_lines(&err), 0, "{err}");
    (out, err)
}

/// `upright simulate FILE` and `upright check FILE` both refuse a scenario text
/// with a message naming `s.toml`, and every one of `parts`; the message has a fix.
fn scenario_refused(text: &str, parts: &[&str]) {
    let f = file("s.toml", text);
    for cmd in ["simulate", "check"] {
        let err = refused(upright().arg(cmd).arg(&f.path), parts);
        assert!(err.contains("s.toml"), "the file is named:\n{err}");
        assert!(err.contains("fix:"), "a fix is given:\n{err}");
    }
}

// ---------------------------------------------------------------- scenario files

#[test]
fn toml_syntax_errors_name_the_line() {
    scenario_refused(
        "duration_s = 5\n[passenger\n",
        &["s.toml:2", "TOML syntax error", "expected `]`"],
    );
    scenario_refused(
        "[passenger]\nfacing = backward\n",
        &["s.toml:2", "TOML syntax error", "quote"],
    );
    scenario_refused(
        "duration_s = 5\nduration_s = 6\n",
        &["s.toml:2", "duplicate"],
    );
    scenario_refused("duration_s = 99999999999999999999\n", &["s.toml:1"]);
}

#[test]
fn unknown_keys_suggest_the_right_one() {
    scenario_refused(
        "duraton_s = 5\n",
        &[
            "s.toml:1",
            "unknown key `duraton_s`",
            "did you mean `duration_s`",
        ],
    );
    scenario_refused(
        "[ankle]\ntoe = 0.2\n",
        &["s.toml:2", "`ankle.toe`", "did you mean `ankle.toe_m`"],
    );
    scenario_refused(
        "[profile]\nkind = \"trapezoid\"\njerk_mps3 = 1\npeak_mps2 = -2\nhold_s = 1\nhold = 1\n",
        &[
            "s.toml:6",
            "`profile.hold`",
            "did you mean `profile.hold_s`",
        ],
    );
    // A key of another section points there.
    scenario_refused("[ankle]\ndelay_s = 0.1\n", &["controller.delay_s"]);
    // Far from every key: no guess, but the list of keys.
    scenario_refused(
        "[passenger]\nzzzzzzzz = 1\n",
        &["unknown key `passenger.zzzzzzzz`", "mass_kg, com_height_m"],
    );
    scenario_refused(
        "[profile]\nkind = \"trapzoid\"\n",
        &[
            "s.toml:2",
            "`trapzoid` is not a profile kind",
            "did you mean \"trapezoid\"",
        ],
    );
    scenario_refused(
        "[criteria]\nuse = [\"angel\"]\n",
        &["criteria.use[0]", "`angel`", "did you mean \"angle\""],
    );
}

#[test]
fn wrong_types_say_what_was_found() {
    scenario_refused(
        "duration_s = \"5\"\n",
        &[
            "s.toml:1",
            "duration_s",
            "expected a number, found the string \"5\"",
        ],
    );
    scenario_refused(
        "[passenger]\nfacing = 1\n",
        &[
            "s.toml:2",
            "passenger.facing",
            "expected a string, found the integer 1",
        ],
    );
    scenario_refused(
        "[criteria]\nuse = \"cop\"\n",
        &[
            "criteria.use",
            "expected an array",
            "use = [\"cop\", \"angle\"]",
        ],
    );
    scenario_refused(
        "passenger = 5\n",
        &["s.toml:1", "expected a table", "[passenger]"],
    );
    scenario_refused(
        "[profile]\nkind = \"samples\"\ntime_s = [0, 1]\naccel_mps2 = [0, \"x\"]\n",
        &["profile.accel_mps2[1]", "found the string \"x\""],
    );
    scenario_refused(
        "[ankle]\nmax_torque_nm = \"lots\"\n",
        &["ankle.max_torque_nm", "\"lots\"", "\"none\""],
    );
    scenario_refused(
        "[passenger]\nfacing = \"sideways\"\n",
        &["`sideways`", "\"forward\" or \"backward\""],
    );
    scenario_refused(
        "[controller]\nkind = \"pid\"\n",
        &["controller.kind", "`pid`", "\"delayed-pd\""],
    );
}

#[test]
fn missing_required_values_are_named() {
    scenario_refused(
        "[profile]\nkind = \"trapezoid\"\npeak_mps2 = -2\nhold_s = 1\n",
        &[
            "profile.jerk_mps3",
            "is missing",
            "add jerk_mps3 = <number> to [profile]",
        ],
    );
    scenario_refused(
        "[profile]\nkind = \"step\"\n",
        &["profile.accel_mps2", "is missing"],
    );
    scenario_refused(
        "[profile]\npeak_mps2 = -2\n",
        &[
            "profile.kind",
            "is missing",
            "trapezoid, samples, step, preset",
        ],
    );
    scenario_refused(
        "[profile]\nkind = \"samples\"\n",
        &["profile.time_s", "csv = \"log.csv\""],
    );
    scenario_refused(
        "[profile]\nkind = \"preset\"\n",
        &["profile.name", "is missing", "bus-brake-2.5"],
    );
    scenario_refused(
        "[criteria]\nuse = []\n",
        &["criteria.use", "is empty", "angle, cop, xcom, torque"],
    );
}

/// `nan` and `inf` are valid TOML; upright refuses them with the field named.
#[test]
fn non_finite_numbers_are_refused() {
    for (text, key, value) in [
        ("[passenger]\nmass_kg = nan\n", "passenger.mass_kg", "NaN"),
        (
            "[passenger]\ncom_height_m = inf\n",
            "passenger.com_height_m",
            "inf",
        ),
        (
            "[ankle]\npassive_stiffness_nm_per_rad = -inf\n",
            "ankle.passive_stiffness_nm_per_rad",
            "-inf",
        ),
        ("duration_s = nan\n", "duration_s", "NaN"),
        ("[initial]\ntheta_rad = nan\n", "initial.theta_rad", "NaN"),
        (
            "[profile]\nkind = \"step\"\naccel_mps2 = inf\n",
            "profile.accel_mps2",
            "inf",
        ),
        (
            "[profile]\nkind = \"samples\"\ntime_s = [0, 1]\naccel_mps2 = [0, nan]\n",
            "profile.accel_mps2[1]",
            "NaN",
        ),
        ("measured_foot_off_s = nan\n", "measured_foot_off_s", "NaN"),
    ] {
        scenario_refused(text, &[key, value]);
    }
    // The line is the key's own.
    scenario_refused(
        "# a comment\n[passenger]\nmass_kg = nan\n",
        &["s.toml:3", "NaN is not a finite number", "e.g. 77.3"],
    );
}

#[test]
fn out_of_range_numbers_name_field_value_and_fix() {
    let trapezoid = |jerk: &str| {
        format!("[profile]\nkind = \"trapezoid\"\njerk_mps3 = {jerk}\npeak_mps2 = -2\nhold_s = 1\n")
    };
    let cases: Vec<(String, &[&str])> = vec![
        (
            "[passenger]\nmass_kg = 0\n".into(),
            &[
                "s.toml:2",
                "passenger.mass_kg",
                "0 must be greater than 0",
                "e.g. 77.3",
            ],
        ),
        (
            "[passenger]\nmass_kg = -70\n".into(),
            &["passenger.mass_kg", "-70 must be greater than 0"],
        ),
        (
            "[passenger]\ncom_height_m = 0\n".into(),
            &["passenger.com_height_m", "0 must be greater than 0"],
        ),
        (
            "[passenger]\ncom_height_m = -1.0\n".into(),
            &["passenger.com_height_m", "-1"],
        ),
        (
            "[ankle]\npassive_stiffness_nm_per_rad = -5\n".into(),
            &[
                "ankle.passive_stiffness_nm_per_rad",
                "-5 must not be negative",
            ],
        ),
        (
            "[ankle]\npassive_damping_nms_per_rad = -1\n".into(),
            &["ankle.passive_damping_nms_per_rad", "must not be negative"],
        ),
        (
            "[controller]\ngain_nm_per_rad = -1\n".into(),
            &["controller.gain_nm_per_rad", "must not be negative"],
        ),
        (
            "time_step_s = 0\n".into(),
            &[
                "s.toml:1",
                "time_step_s",
                "0 must be greater than 0",
                "e.g. 0.001",
            ],
        ),
        (
            "time_step_s = -0.001\n".into(),
            &["time_step_s", "-0.001 must be greater than 0"],
        ),
        (
            "time_step_s = 0.2\n[model]\nname = \"quiet-stance\"\n".into(),
            &[
                "time_step_s",
                "0.2 is longer than the feedback delay",
                "time_step_s ≤ 0.1",
            ],
        ),
        (
            "duration_s = 0\n".into(),
            &["duration_s", "0 must be greater than 0", "e.g. 5"],
        ),
        (
            "duration_s = -1\n".into(),
            &["duration_s", "-1 must be greater than 0"],
        ),
        (
            "duration_s = 1e9\ntime_step_s = 0.001\n".into(),
            &[
                "duration_s",
                "1e9 needs more than 1e8 steps",
                "shorten duration_s",
            ],
        ),
        (
            trapezoid("0"),
            &[
                "s.toml:3",
                "profile.jerk_mps3",
                "0 must be greater than 0",
                "m/s³",
            ],
        ),
        (
            trapezoid("-1"),
            &["profile.jerk_mps3", "-1 must be greater than 0"],
        ),
        (
            "[criteria]\nforward_limit_deg = 90\n".into(),
            &[
                "criteria.forward_limit_deg",
                "90 must lie strictly between 0° and 90°",
            ],
        ),
        (
            "[criteria]\nforward_limit_deg = 120\n".into(),
            &["criteria.forward_limit_deg", "120 must lie strictly"],
        ),
        (
            "[criteria]\nbackward_limit_deg = 0\n".into(),
            &["criteria.backward_limit_deg", "0 must lie strictly"],
        ),
        (
            "[criteria]\nbackward_limit_deg = -8\n".into(),
            &["criteria.backward_limit_deg", "-8 must lie strictly"],
        ),
        (
            "[ankle]\ntoe_m = 0\n".into(),
            &[
                "s.toml:2",
                "ankle.toe_m",
                "0 must be greater than 0",
                "e.g. 0.20",
            ],
        ),
        (
            "[ankle]\nheel_m = -0.05\n".into(),
            &["ankle.heel_m", "-0.05 must be greater than 0", "e.g. 0.05"],
        ),
        (
            "[ankle]\nmax_torque_nm = 0\n".into(),
            &[
                "ankle.max_torque_nm",
                "0 must be greater than 0",
                "\"none\"",
            ],
        ),
        (
            "[profile]\nkind = \"samples\"\ntime_s = [0, 1, 1]\naccel_mps2 = [0, -1, -1]\n".into(),
            &["profile.time_s[2]", "is not after the previous time 1"],
        ),
        (
            "[profile]\nkind = \"samples\"\ntime_s = [0]\naccel_mps2 = [-1]\n".into(),
            &["profile.time_s", "needs at least two samples"],
        ),
        (
            "[profile]\nkind = \"samples\"\ntime_s = [0, 1]\naccel_mps2 = [-1]\n".into(),
            &["profile.accel_mps2", "does not match the 2 values"],
        ),
        // Finite values whose product overflows are refused at the cause.
        (
            "[passenger]\nmass_kg = 1e308\n".into(),
            &["passenger.mass_kg", "1e308", "overflow"],
        ),
    ];
    for (text, parts) in cases {
        scenario_refused(&text, parts);
    }
}

#[test]
fn unknown_presets_list_the_existing_ones() {
    scenario_refused(
        "preset = \"nope\"\n",
        &[
            "s.toml:1",
            "no scenario preset `nope`",
            "default, report-2021-low-front",
        ],
    );
    scenario_refused(
        "[passenger]\npreset = \"giant\"\n",
        &[
            "s.toml:2",
            "no passenger preset `giant`",
            "male-50th, female-50th, report-2021",
        ],
    );
    scenario_refused(
        "[profile]\nkind = \"preset\"\nname = \"emergency\"\n",
        &[
            "s.toml:3",
            "no profile preset `emergency`",
            "bus-brake-2.5",
            "report-high",
        ],
    );
}

#[test]
fn unreadable_scenario_files_are_bad_input() {
    refused(
        upright().args(["simulate", "no/such/file.toml"]),
        &["no/such/file.toml", "cannot read", "fix:"],
    );
    // A directory, and bytes that are not UTF-8.
    let dir = tempfile::tempdir().unwrap();
    refused(upright().arg("simulate").arg(dir.path()), &["cannot read"]);
    let f = file("s.toml", b"\xff\xfe[passenger]\x00\x80\n");
    refused(
        upright().arg("check").arg(&f.path),
        &["s.toml", "cannot read", "fix:"],
    );
}

// ---------------------------------------------------------------- acceleration CSV

/// `upright simulate --profile-csv FILE` on these bytes.
fn csv_refused(bytes: impl AsRef<[u8]>, parts: &[&str]) -> String {
    let f = file("log.csv", bytes);
    let err = refused(
        upright().args(["simulate", "--profile-csv"]).arg(&f.path),
        parts,
    );
    assert!(err.contains("log.csv"), "the CSV is named:\n{err}");
    assert!(err.contains("fix:"), "{err}");
    assert!(
        !err.starts_with("error: line "),
        "no line of the hidden built-in scenario:\n{err}"
    );
    err
}

fn csv_accepted(bytes: impl AsRef<[u8]>) -> (serde_json::Value, String) {
    let f = file("log.csv", bytes);
    let (out, err) = accepted(
        upright()
            .args(["simulate", "--json", "--profile-csv"])
            .arg(&f.path),
    );
    (serde_json::from_str(&out).expect("JSON summary"), err)
}

#[test]
fn missing_and_empty_csv_files() {
    let dir = tempfile::tempdir().unwrap();
    refused(
        upright()
            .args(["simulate", "--profile-csv"])
            .arg(dir.path().join("missing.csv")),
        &["missing.csv", "cannot read the file", "fix:"],
    );
    csv_refused("", &["is empty", "time_s,accel_mps2"]);
    csv_refused("\n \n\r\n", &["is empty"]);
    csv_refused("\u{feff}", &["is empty"]);
    csv_refused(
        b"time_s,accel_mps2\n0,0\n1,-1\xe9\n",
        &["is not UTF-8", "UTF-8 CSV"],
    );
}

#[test]
fn csv_header_missing_or_unrecognised() {
    csv_refused(
        "0,0\n1,-1\n2,-1\n",
        &[
            "log.csv:",
            "`0,0` looks like data, not a header",
            "time_s,accel_mps2",
        ],
    );
    csv_refused(
        "time,acc\n0,0\n1,-1\n",
        &["no time column", "\"time\"", "time_s, t_s, time_ms"],
    );
    csv_refused(
        "time_s,acceleration\n0,0\n1,-1\n",
        &[
            "no acceleration column",
            "accel_mps2, accel_g, accel_kmh_per_s",
        ],
    );
    csv_refused(
        "time_s;accel_mps2\n0;0\n1;-1\n",
        &["separated by `;`", "commas"],
    );
    csv_refused("time_s\taccel_mps2\n0\t0\n1\t-1\n", &["separated by tabs"]);
}

#[test]
fn csv_rows_with_bad_fields_name_the_line() {
    csv_refused(
        "time_s,accel_mps2\n0,0\n1\n2,-1\n",
        &[
            "log.csv:3",
            "has 1 field(s), the header has 2",
            "`accel_mps2`",
        ],
    );
    csv_refused(
        "time_s,accel_mps2\n0,0\n1,abc\n",
        &[
            "log.csv:3",
            "`accel_mps2` = `abc` is not a number",
            "with a dot",
        ],
    );
    csv_refused(
        "time_s,accel_mps2\n0,0\n1,\"-1,5\"\n",
        &["log.csv:3", "`-1,5` is not a number"],
    );
    csv_refused(
        "time_s,accel_mps2\n0,0\nnan,-1\n",
        &["log.csv:3", "`time_s` = nan is not finite"],
    );
    csv_refused(
        "time_s,accel_mps2\n0,0\n1,inf\n",
        &[
            "log.csv:3",
            "`accel_mps2` = inf is not finite",
            "fill the missing sample",
        ],
    );
    csv_refused(
        "time_s,accel_mps2\n0,0\n1,-Infinity\n",
        &["log.csv:3", "not finite"],
    );
    // Finite in g, infinite in m/s²: found by fuzzing (fuzz/README.md).
    csv_refused(
        "time_ms,accel_g\n0,0\n100,-0.25e308\n",
        &["log.csv:3", "`accel_g` = -0.25e308 is too large to convert"],
    );
}

#[test]
fn csv_times_must_increase_strictly() {
    csv_refused(
        "time_s,accel_mps2\n0,0\n2,-1\n1,-1\n",
        &[
            "log.csv:4",
            "time 1 s goes back from the previous row's 2 s (line 3)",
            "sort",
        ],
    );
    csv_refused(
        "time_s,accel_mps2\n0,0\n1,-1\n1,-2\n",
        &[
            "log.csv:4",
            "time 1 s repeats the previous row's 1 s",
            "duplicated",
        ],
    );
}

/// Line numbers are the file's own, across comment lines, blank lines and CRLF (the
/// csv reader's count skips blank and comment lines; upright counts itself).
#[test]
fn csv_line_numbers_count_every_line() {
    csv_refused(
        "# export\ntime_s,accel_mps2\n0,0\n# pause\n0,-1\n",
        &["log.csv:5", "repeats", "(line 3)"],
    );
    csv_refused(
        "time_s,accel_mps2\n\n\n0,0\n\n1,x\n",
        &["log.csv:6", "`x` is not a number"],
    );
    csv_refused(
        "time_s,accel_mps2\r\n0,0\r\n# x\r\n\r\n1,abc\r\n",
        &["log.csv:5", "`abc` is not a number"],
    );
    csv_refused("# a\n\n# b\n0,0\n1,1\n", &["log.csv:4", "looks like data"]);
    csv_refused("# only a comment\n", &["is empty (or only comments)"]);
}

#[test]
fn csv_with_too_few_rows() {
    csv_refused(
        "time_s,accel_mps2\n0,-1\n",
        &["has 1 data row(s)", "at least two rows", "`step` profile"],
    );
    csv_refused("time_s,accel_mps2\n", &["has 0 data row(s)"]);
}

/// A CSV named in a scenario file is read relative to that file, and its errors
/// name the CSV's line, not the scenario's.
#[test]
fn csv_named_in_a_scenario_file() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("s.toml"),
        "[profile]\nkind = \"samples\"\ncsv = \"log.csv\"\n",
    )
    .unwrap();
    let s = dir.path().join("s.toml");
    refused(
        upright().arg("simulate").arg(&s),
        &["log.csv", "cannot read"],
    );
    std::fs::write(dir.path().join("log.csv"), "time_s,accel_mps2\n0,0\n1,x\n").unwrap();
    let err = refused(
        upright().arg("check").arg(&s),
        &["log.csv:3", "`x` is not a number"],
    );
    assert!(!err.contains("s.toml:"), "{err}");
    std::fs::write(
        dir.path().join("log.csv"),
        "time_s,accel_mps2\n0,0\n1,-2\n3,-2\n",
    )
    .unwrap();
    accepted(upright().arg("simulate").arg(&s));
}

#[test]
fn csv_bom_crlf_comments_and_units_are_accepted() {
    let reference = "time_s,accel_mps2\n0,0\n0.5,0\n1.0,-2.0\n4.0,-2.0\n";
    let (base, warn) = csv_accepted(reference);
    assert!(warn.is_empty(), "{warn}");
    let t0 = base["foot_off_s"]
        .as_f64()
        .expect("braking at 2 m/s² tips over");
    let g = 2.0 / 9.81;
    for (what, text) in [
        (
            "BOM and CRLF",
            "\u{feff}time_s,accel_mps2\r\n0,0\r\n0.5,0\r\n1.0,-2.0\r\n4.0,-2.0\r\n".to_string(),
        ),
        (
            "comments, spaces, upper case, extra column",
            "# logger 7\nTime_s , Accel_mps2, speed_kmh\n0, 0, 30\n0.5, 0, 30\n1.0, -2.0, 29\n\n4.0, -2.0, 22\n"
                .to_string(),
        ),
        (
            "time in ms",
            "time_ms,accel_mps2\n0,0\n500,0\n1000,-2.0\n4000,-2.0\n".to_string(),
        ),
        (
            "g",
            format!("time_s,accel_g\n0,0\n0.5,0\n1.0,-{g}\n4.0,-{g}\n"),
        ),
        (
            "km/h/s",
            "time_s,accel_kmh_per_s\n0,0\n0.5,0\n1.0,-7.2\n4.0,-7.2\n".to_string(),
        ),
    ] {
        let (v, warn) = csv_accepted(&text);
        assert!(warn.is_empty(), "{what}: {warn}");
        let t = v["foot_off_s"].as_f64().unwrap();
        assert!((t - t0).abs() < 1e-6, "{what}: foot-off {t} vs {t0}");
    }
}

#[test]
fn csv_that_looks_like_g_or_has_gaps_warns() {
    let (_, warn) = csv_accepted("time_s,accel_mps2\n0,0\n1,-0.25\n3,-0.25\n");
    assert!(
        warn.starts_with("warning:") && warn.contains("0.25 m/s²") && warn.contains("accel_g"),
        "{warn}"
    );
    let (_, warn) = csv_accepted("time_s,accel_mps2\n0,0\n0.1,-1\n0.2,-2\n0.3,-2\n5,-2\n");
    assert!(
        warn.starts_with("warning:")
            && warn.contains("log.csv:6")
            && warn.contains("a gap of 4.7 s")
            && warn.contains("interpolates"),
        "{warn}"
    );
    // In g by its header: no warning, however small.
    let (_, warn) = csv_accepted("time_s,accel_g\n0,0\n1,-0.25\n3,-0.25\n");
    assert!(warn.is_empty(), "{warn}");
}

// ---------------------------------------------------------------- command line

#[test]
fn unknown_flags_and_commands() {
    let err = refused(
        upright().args(["simulate", "--bogus"]),
        &["unexpected argument '--bogus'", "Usage:"],
    );
    assert!(err.contains("--help"), "{err}");
    refused(
        upright().arg("simulat"),
        &["unrecognized subcommand", "simulate"],
    );
    refused(
        upright().args(["simulate", "--set"]),
        &["--set", "KEY=VALUE"],
    );
    // No command at all: clap prints the help (no `error:` line), still exit 2.
    let (code, _, err) = run(&mut upright());
    assert_eq!(code, 2);
    assert_no_panic(&err);
    assert!(err.contains("Usage: upright <COMMAND>"), "{err}");
}

#[test]
fn malformed_set_expressions() {
    let set = |expr: &str| {
        let mut c = upright();
        c.args(["simulate", "--set", expr]);
        c
    };
    refused(
        &mut set("passenger.facing"),
        &["--set passenger.facing", "has no `=`", "KEY=VALUE", "fix:"],
    );
    refused(&mut set("=5"), &["is not a dotted key", "fix:"]);
    refused(
        &mut set("passenger..mass_kg=1"),
        &["`passenger..mass_kg` is not a dotted key"],
    );
    refused(&mut set("passenger mass=1"), &["is not a dotted key"]);
    refused(&mut set("passenger.mass_kg="), &["has no value"]);
    refused(
        &mut set("passenger.mas_kg=70"),
        &[
            "unknown key `passenger.mas_kg`",
            "did you mean `passenger.mass_kg`",
        ],
    );
    refused(
        &mut set("passenger.mass_kg=[1,"),
        &[
            "passenger.mass_kg",
            "expected a number",
            "set by a command-line override",
        ],
    );
    refused(
        &mut set("passenger=5"),
        &["passenger", "expected a table", "command-line override"],
    );
    refused(
        &mut set("duration_s.x=1"),
        &["duration_s", "expected a number, found a table"],
    );
    refused(
        &mut set("passenger.facing=sideways"),
        &["`sideways`", "\"forward\" or \"backward\""],
    );
}

/// A bad value given with `--set` is reported as such: the file's line for the key
/// would point at a value that was not used.
#[test]
fn set_values_are_checked_and_attributed_to_the_override() {
    let f = file("s.toml", "[passenger]\nmass_kg = 70.0\n");
    let err = refused(
        upright()
            .arg("simulate")
            .arg(&f.path)
            .args(["--set", "passenger.mass_kg=-5"]),
        &[
            "passenger.mass_kg",
            "-5 must be greater than 0",
            "command-line override",
            "fix:",
        ],
    );
    assert!(!err.contains("s.toml:2"), "{err}");
    refused(
        upright().args(["simulate", "--set", "passenger.mass_kg=nan"]),
        &["passenger.mass_kg", "NaN is not a finite number"],
    );
    refused(
        upright().args([
            "check",
            "crates/upright/presets/default.toml",
            "--set",
            "time_step_s=0",
        ]),
        &["time_step_s", "0 must be greater than 0"],
    );
}

// ---------------------------------------------------------------- numerical blow-up

/// Valid but absurd parameters (10³⁰⁰ N·m/rad, 10 ms explicit step): the library's
/// per-step check turns the overflow into an error; the user sees exit 2, where and
/// what, and a fix, never NaN in a summary.
#[test]
fn numerical_blow_up_is_bad_input_with_a_fix() {
    refused(
        upright().args([
            "simulate",
            "--set",
            "controller.gain_nm_per_rad=1e300",
            "--set",
            "controller.delay_s=0",
            "--set",
            "ankle.max_torque_nm=none",
            "--set",
            "initial.theta_rad=0.01",
            "--set",
            "criteria.use=[\"angle\"]",
            "--set",
            "time_step_s=0.01",
        ]),
        &["unstable", "t = 0.01 s", "Fix:", "time_step_s"],
    );
    let (code, out, err) = run(upright().args([
        "simulate",
        "--json",
        "--set",
        "controller.gain_nm_per_rad=1e300",
        "--set",
        "controller.delay_s=0",
        "--set",
        "ankle.max_torque_nm=none",
    ]));
    assert_no_panic(&err);
    assert!(
        code == 2 || (code == 0 && !out.contains("NaN") && !out.contains("inf")),
        "{code}: {out}{err}"
    );
}

/// Arbitrary garbage never panics: a handful of mangled versions of every example
/// scenario (truncated at each tenth of its length) end in 0 or 2, never a crash.
#[test]
fn mangled_example_scenarios_never_panic() {
    let dir = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenarios"));
    let tmp = tempfile::tempdir().unwrap();
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_none_or(|e| e != "toml") {
            continue;
        }
        let text = std::fs::read_to_string(&path).unwrap();
        for k in 1..10 {
            let mut cut = text.len() * k / 10;
            while !text.is_char_boundary(cut) {
                cut -= 1;
            }
            let p = tmp.path().join("cut.toml");
            std::fs::write(&p, &text[..cut]).unwrap();
            let (code, _, err) = run(upright().arg("check").arg(&p));
            assert_no_panic(&err);
            assert!(code == 0 || code == 2, "{}: {code}\n{err}", path.display());
            if code == 2 {
                assert_eq!(error_lines(&err), 1, "{err}");
            }
        }
    }
}

#[test]
fn malformed_vary_expressions() {
    let vary = |expr: &str| {
        let mut c = upright();
        c.args(["sweep", "--vary", expr]);
        c
    };
    refused(
        &mut vary("profile.peak_mps2"),
        &[
            "--vary profile.peak_mps2",
            "has no `=`",
            "KEY=START:END:COUNT",
        ],
    );
    refused(
        &mut vary("profile.peak_mps2=-1:-3"),
        &["`-1:-3` is not START:END:COUNT", "fix:"],
    );
    refused(
        &mut vary("profile.peak_mps2=a:-3:5"),
        &["START `a` is not a number"],
    );
    refused(
        &mut vary("profile.peak_mps2=nan:-3:5"),
        &["START `nan` is not a number"],
    );
    refused(
        &mut vary("profile.peak_mps2=-1:-3:0"),
        &["COUNT `0` is not a whole number ≥ 1"],
    );
    refused(&mut vary("profile.peak_mps2=-1:-3:1.5"), &["COUNT `1.5`"]);
    refused(
        &mut vary("profile.peak_mps=-1:-3:5"),
        &["`profile.peak_mps`", "did you mean `profile.peak_mps2`"],
    );
    refused(
        &mut vary("passenger.mass_kg=70,-5"),
        &[
            "passenger.mass_kg",
            "-5 must be greater than 0",
            "e.g. 77.3",
        ],
    );
}

/// A grid of more than 10⁶ cases needs `--yes`; the refusal is immediate.
#[test]
fn absurd_vary_grid_needs_yes() {
    let started = std::time::Instant::now();
    refused(
        upright().args([
            "sweep",
            "--vary",
            "profile.peak_mps2=-1:-3:1001",
            "--vary",
            "controller.delay_s=0.05:0.2:1001",
        ]),
        &["1002001 cases", "--yes"],
    );
    assert!(started.elapsed().as_secs() < 10, "{:?}", started.elapsed());
}

/// One `--vary` with a huge COUNT is refused before any value is built, so a typo
/// such as `:100000000` is refused at once instead of taking minutes and gigabytes.
#[test]
fn huge_vary_count_is_refused_at_once() {
    let started = std::time::Instant::now();
    refused(
        upright().args(["sweep", "--vary", "profile.peak_mps2=-1:-3:100000000"]),
        &["100000000 cases", "--yes"],
    );
    assert!(started.elapsed().as_secs() < 2, "{:?}", started.elapsed());
}
