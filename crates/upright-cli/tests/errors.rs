//! Bad input: exit status 2 and a message naming the place and the fix; other
//! failures exit 1; an existing output file survives a failing run.

use crate::{stderr_of, upright};

fn scenario(text: &str) -> (tempfile::TempDir, std::path::PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("s.toml");
    std::fs::write(&p, text).unwrap();
    (dir, p)
}

#[test]
fn unknown_key_suggests_the_right_one() {
    let (_d, p) = scenario("[passenger]\nmas_kg = 70.0\n");
    let err = stderr_of(upright().arg("simulate").arg(&p), 2);
    assert!(
        err.contains("s.toml:2") && err.contains("did you mean `passenger.mass_kg`"),
        "{err}"
    );
}

#[test]
fn key_in_the_wrong_section_points_to_the_right_one() {
    let (_d, p) = scenario("[ankle]\ndelay_s = 0.1\n");
    let err = stderr_of(upright().arg("simulate").arg(&p), 2);
    assert!(err.contains("controller.delay_s"), "{err}");
}

#[test]
fn out_of_range_value_names_field_value_and_fix() {
    let (_d, p) = scenario("[passenger]\nmass_kg = -70.0\n");
    let err = stderr_of(upright().arg("simulate").arg(&p), 2);
    assert!(
        err.contains("passenger.mass_kg") && err.contains("-70") && err.contains("fix:"),
        "{err}"
    );
}

#[test]
fn wrong_type_says_what_was_found() {
    let (_d, p) = scenario("[passenger]\nmass_kg = \"heavy\"\n");
    let err = stderr_of(upright().arg("simulate").arg(&p), 2);
    assert!(
        err.contains("expected a number") && err.contains("heavy"),
        "{err}"
    );
}

#[test]
fn toml_syntax_error_has_a_line() {
    let (_d, p) = scenario("duration_s = 5\n[passenger\n");
    let err = stderr_of(upright().arg("simulate").arg(&p), 2);
    assert!(err.contains("s.toml:2") && err.contains("syntax"), "{err}");
}

#[test]
fn unknown_preset_lists_the_known_ones() {
    let (_d, p) = scenario("[profile]\nkind = \"preset\"\nname = \"emergency\"\n");
    let err = stderr_of(upright().arg("simulate").arg(&p), 2);
    assert!(
        err.contains("bus-brake-2.5") && err.contains("report-high"),
        "{err}"
    );
}

#[test]
fn missing_file_is_bad_input() {
    let err = stderr_of(upright().args(["simulate", "no/such/file.toml"]), 2);
    assert!(err.contains("no/such/file.toml"), "{err}");
}

#[test]
fn bad_flags_and_set_expressions_exit_2() {
    stderr_of(upright().args(["simulate", "--bogus"]), 2);
    let err = stderr_of(upright().args(["simulate", "--set", "passenger.facing"]), 2);
    assert!(err.contains("KEY=VALUE"), "{err}");
    let err = stderr_of(
        upright().args(["simulate", "--set", "passenger.facing=sideways"]),
        2,
    );
    assert!(err.contains("forward") && err.contains("backward"), "{err}");
}

#[test]
fn unwritable_output_is_exit_1() {
    let err = stderr_of(
        upright().args(["simulate", "--trajectory", "/nonexistent-dir/x.csv"]),
        1,
    );
    assert!(err.contains("/nonexistent-dir/x.csv"), "{err}");
}

#[test]
fn failing_run_leaves_an_existing_output_untouched() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("keep.csv");
    std::fs::write(&out, "precious").unwrap();
    stderr_of(
        upright()
            .args(["simulate", "--set", "passenger.mass_kg=0", "--trajectory"])
            .arg(&out),
        2,
    );
    assert_eq!(std::fs::read_to_string(&out).unwrap(), "precious");
    assert_eq!(
        std::fs::read_dir(dir.path()).unwrap().count(),
        1,
        "no temporary file is left behind"
    );
}

/// A real key of another kind (a report-controller key under delayed PD) says which
/// kind to change, instead of suggesting the key itself.
#[test]
fn key_of_another_kind_says_to_change_the_kind() {
    let err = stderr_of(
        upright().args(["simulate", "--set", "controller.reaction_time_s=0.3"]),
        2,
    );
    assert!(
        err.contains("is not a key of") && err.contains("controller.kind"),
        "{err}"
    );
    assert!(
        !err.contains("did you mean `controller.reaction_time_s`"),
        "{err}"
    );
}
