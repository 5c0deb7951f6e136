//! Inputs that used to give silently wrong or misleading results (issue 10): CSV
//! logs with old-Mac line ends, UTF-16 text or huge fields, and a population whose
//! delay is 0.

use upright::batch::run_case;
use upright::files::{parse_csv_profile, ECHO_CHARS};
use upright::{Passenger, Profile, Scenario, Workspace};

/// CR-only line ends: the bad field is on line 4, and the message says so (every
/// row used to be "line 1"); a `#` comment line is still a comment.
#[test]
fn cr_only_line_ends_keep_line_numbers() {
    let bytes = b"# logger v2\rtime_s,accel_mps2\r0,0\r1,oops\r2,-1\r";
    let e = parse_csv_profile(bytes, "mac.csv").expect_err("a text field");
    assert_eq!(e.location, "mac.csv:4", "{e}");
    let ok = parse_csv_profile(b"time_s,accel_mps2\r0,0\r1,-1\r", "mac.csv").unwrap();
    assert_eq!(ok.samples.time_s, [0.0, 1.0]);
}

/// UTF-16 (with or without a byte-order mark) gets an encoding hint instead of a
/// missing-header or not-UTF-8 message.
#[test]
fn utf16_logs_get_an_encoding_hint() {
    let text = "time_s,accel_mps2\n0,0\n1,-1\n";
    let le: Vec<u8> = text.encode_utf16().flat_map(u16::to_le_bytes).collect();
    let be: Vec<u8> = text.encode_utf16().flat_map(u16::to_be_bytes).collect();
    let with_bom: Vec<u8> = [0xff, 0xfe].into_iter().chain(le.clone()).collect();
    for bytes in [le, be, with_bom] {
        let e = parse_csv_profile(&bytes, "u16.csv").expect_err("UTF-16 is refused");
        assert!(
            e.message.contains("UTF-16") && e.fix.contains("UTF-8"),
            "{e}"
        );
    }
}

/// A bad 1 MB field is quoted by its start and its size, not whole.
#[test]
fn a_huge_bad_field_is_not_echoed_whole() {
    let field = "x".repeat(1 << 20);
    let text = format!("time_s,accel_mps2\n0,0\n1,{field}\n");
    let e = parse_csv_profile(text.as_bytes(), "big.csv").expect_err("text field");
    let shown = e.to_string();
    assert!(shown.len() < 400, "{} bytes", shown.len());
    assert!(shown.contains(&"x".repeat(ECHO_CHARS)), "{shown}");
    assert!(shown.contains("1048576 bytes"), "{shown}");
    // Short fields are still quoted whole.
    let e = parse_csv_profile(b"time_s,accel_mps2\n0,0\n1,-1,5\n2,abc\n", "s.csv").unwrap_err();
    assert!(e.message.contains("`abc`"), "{e}");
}

/// `[population] delay_s = 0` is a valid passenger without a delay (the time step
/// used to become 0, every case invalid, and the share "NaN%").
#[test]
fn a_population_without_delay_runs() {
    let table: toml::Table = toml::from_str("delay_s = 0\n").unwrap();
    let p = upright::files::population_from_table(&table, &upright::HumanModel::default()).unwrap();
    let profile = upright::model::PROFILE_PRESETS[0].pulse.clone();
    let base = Scenario::new(Passenger::male_50th(), Profile::Trapezoid(profile));
    let mut ws = Workspace::default();
    for i in 0..20 {
        let person = p.draw(1, i);
        assert_eq!(person.delay_s, 0.0);
        let s = person.scenario(&base);
        assert_eq!(s.time_step_s, base.time_step_s);
        run_case(&mut ws, &s).unwrap_or_else(|e| panic!("case {i}: {e}"));
    }
}

/// A runaway state is reported with its numbers in exponent form, not as
/// 300-digit decimals (issue 10: some numbers printed as 300-digit strings).
#[test]
fn a_runaway_states_numbers_are_short() {
    let e = upright::SimulationError::NonFinite {
        time_s: 1.25,
        theta_rad: 1e300,
        omega_radps: -3.7e-320,
    };
    let text = e.to_string();
    assert!(
        text.contains("t = 1.25 s") && text.contains("1e300"),
        "{text}"
    );
    assert!(text.contains("-3.7e-320"), "{text}");
    assert!(text.len() < 250, "{} chars: {text}", text.len());
}
