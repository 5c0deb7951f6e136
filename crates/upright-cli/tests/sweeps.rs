//! `upright sweep`, `population` and `envelope`: output shape, exit statuses,
//! determinism across thread counts, figures.

use crate::{stderr_of, stdout_of, upright};

fn lines(s: &str) -> Vec<&str> {
    s.lines().collect()
}

#[test]
fn sweep_writes_one_row_per_case_with_the_varied_values() {
    let out = stdout_of(
        upright().args([
            "sweep",
            "--vary",
            "profile.peak_mps2=-0.5:-3:6",
            "--vary",
            "passenger.facing=forward,backward",
        ]),
        0,
    );
    let l = lines(&out);
    assert_eq!(l.len(), 13, "{out}");
    assert!(l[0].starts_with(
        "case,profile.peak_mps2,passenger.facing,outcome,foot_off_s,criterion,direction"
    ));
    let width = l[0].split(',').count();
    for (i, row) in l[1..].iter().enumerate() {
        let f: Vec<&str> = row.split(',').collect();
        assert_eq!(f.len(), width, "{row}");
        assert_eq!(f[0], i.to_string());
    }
    assert!(l[1].starts_with("0,-0.5,forward,"));
    assert!(l[2].starts_with("1,-0.5,backward,"));
    assert!(
        l[12].starts_with("11,-3,backward,lost-balance,"),
        "{}",
        l[12]
    );
}

#[test]
fn sweep_is_identical_on_one_and_two_threads() {
    let args = [
        "sweep",
        "--vary",
        "profile.peak_mps2=-0.5:-3:8",
        "--vary",
        "controller.delay_s=0.08,0.15",
        "--vary",
        "passenger.mass_kg=60,90",
    ];
    let one = stdout_of(upright().args(args).args(["--threads", "1"]), 0);
    let two = stdout_of(upright().args(args).args(["--threads", "2"]), 0);
    assert_eq!(one, two);
}

#[test]
fn sweep_errors_exit_2_with_the_fix() {
    let e = stderr_of(
        upright().args(["sweep", "--vary", "profile.peak_mps=-1:-3:5"]),
        2,
    );
    assert!(e.contains("did you mean `profile.peak_mps2`"), "{e}");
    let e = stderr_of(
        upright().args(["sweep", "--vary", "profile.peak_mps2=-1:-3"]),
        2,
    );
    assert!(e.contains("START:END:COUNT"), "{e}");
    let e = stderr_of(upright().args(["sweep"]), 2);
    assert!(e.contains("--vary"), "{e}");
    let e = stderr_of(
        upright().args([
            "sweep",
            "--vary",
            "profile.peak_mps2=-1:-3:1001",
            "--vary",
            "controller.delay_s=0.05:0.2:1001",
        ]),
        2,
    );
    assert!(e.contains("1002001") && e.contains("--yes"), "{e}");
}

#[test]
fn sweep_writes_a_file_and_a_heat_map() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("s.csv");
    let figs = dir.path().join("figs");
    let e = stderr_of(
        upright()
            .args([
                "sweep",
                "crates/upright/presets/default.toml",
                "--vary",
                "profile.peak_mps2=-0.5:-3:5",
                "--vary",
                "profile.jerk_mps3=1:12:4",
                "--output",
            ])
            .arg(&out)
            .arg("--plot")
            .arg(&figs),
        0,
    );
    assert!(e.contains("20 cases"), "{e}");
    let text = std::fs::read_to_string(&out).unwrap();
    assert_eq!(text.lines().count(), 21);
    for ext in ["svg", "png"] {
        assert!(figs.join(format!("default-heatmap.{ext}")).exists());
    }
}

#[test]
fn peer_cases_give_the_peer_result_format() {
    let dir = tempfile::tempdir().unwrap();
    let cases = dir.path().join("cases.csv");
    std::fs::write(
        &cases,
        "mass_kg,com_height_m,inertia_com_kgm2,facing,passive_stiffness_nm_per_rad,passive_damping_nms_per_rad,max_torque_nm,toe_m,heel_m,gain_nm_per_rad,damping_nms_per_rad,delay_s,onset_s,jerk_mps3,peak_mps2,hold_s,duration_s,time_step_s,forward_limit_deg,backward_limit_deg\n\
77.3,1.0079,6.54,1,76.4,48.9,200.0,0.2132,0.0533,1100.6,527.4,0.1,0.5,9.3,-2.5,2.0,5.0,0.001,10.0,8.0\n\
77.3,1.0079,6.54,1,76.4,48.9,200.0,0.2132,0.0533,1100.6,527.4,0.1,0.5,9.3,-0.3,2.0,5.0,0.001,10.0,8.0\n",
    )
    .unwrap();
    let out = stdout_of(upright().args(["sweep", "--cases"]).arg(&cases), 0);
    let l = lines(&out);
    assert_eq!(l[0], "case,foot_off_s,criterion,direction");
    assert!(
        l[1].starts_with("0,") && l[1].ends_with(",cop,forward"),
        "{out}"
    );
    assert_eq!(l[2], "1,,,");
}

#[test]
fn population_rows_and_summary() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("p.csv");
    let summary = dir.path().join("summary.csv");
    let text = stdout_of(
        upright()
            .args(["population", "--n", "300", "--seed", "3", "--output"])
            .arg(&out)
            .arg("--summary")
            .arg(&summary),
        0,
    );
    assert!(
        text.contains("female-60+") && text.contains("all"),
        "{text}"
    );
    let rows = std::fs::read_to_string(&out).unwrap();
    assert_eq!(rows.lines().count(), 301);
    assert!(rows.starts_with("case,group,facing,stature_m,mass_kg"));
    let s = std::fs::read_to_string(&summary).unwrap();
    assert!(
        s.starts_with("group,n,lost,invalid,share_lost,ci95_low,ci95_high,foot_off_q05_s"),
        "{s}"
    );
    assert_eq!(s.lines().last().unwrap().split(',').nth(1), Some("300"));
    // Same rows on one thread.
    let one = dir.path().join("p1.csv");
    stdout_of(
        upright()
            .args([
                "population",
                "--n",
                "300",
                "--seed",
                "3",
                "--threads",
                "1",
                "--output",
            ])
            .arg(&one),
        0,
    );
    assert_eq!(std::fs::read_to_string(&one).unwrap(), rows);
    // A group that does not exist.
    let e = stderr_of(
        upright().args(["population", "--n", "10", "--group", "female-60"]),
        2,
    );
    assert!(e.contains("did you mean `female-60+`"), "{e}");
}

#[test]
fn envelope_has_four_curves_per_jerk() {
    let dir = tempfile::tempdir().unwrap();
    let out = stdout_of(
        upright()
            .args(["envelope", "--jerk", "2:8:2", "--plot"])
            .arg(dir.path()),
        0,
    );
    let l = lines(&out);
    assert_eq!(
        l[0],
        "jerk_mps3,motion,facing,max_peak_mps2,unsafe_peak_mps2,share_balanced,simulations,error"
    );
    assert_eq!(l.len(), 9, "{out}");
    assert!(l[1].starts_with("2,braking,forward,"));
    assert!(l[8].starts_with("8,acceleration,backward,"));
    for row in &l[1..] {
        let peak: f64 = row.split(',').nth(3).unwrap().parse().unwrap();
        assert!(peak > 0.0 && peak <= 6.0, "{row}");
    }
    assert!(dir.path().join("default-envelope.png").exists());
    let e = stderr_of(upright().args(["envelope", "--jerk", "2:8"]), 2);
    assert!(e.contains("START:END:COUNT"), "{e}");
    let e = stderr_of(
        upright().args(["envelope", "--jerk", "2:8:2", "--population", "1.5"]),
        2,
    );
    assert!(e.contains("0 < SHARE"), "{e}");
}

#[test]
fn population_envelope_runs() {
    let out = stdout_of(
        upright().args([
            "envelope",
            "--jerk",
            "4:4:1",
            "--population",
            "0.9",
            "--n",
            "20",
            "--group",
            "female-60+",
        ]),
        0,
    );
    assert_eq!(lines(&out).len(), 5, "{out}");
}

/// `population --plot` writes its figure (SVG and PNG) and says so.
#[test]
fn population_plot_writes_its_figure() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("rows.csv");
    let err = crate::stderr_of(
        crate::upright()
            .args(["population", "--n", "40", "--seed", "3", "--output"])
            .arg(&out)
            .arg("--plot")
            .arg(dir.path()),
        0,
    );
    assert!(err.contains("wrote 2 figures"), "{err}");
    for ext in ["svg", "png"] {
        assert!(dir
            .path()
            .join(format!("default-population.{ext}"))
            .exists());
    }
}

/// Protects the lane engine's promise at the command line: `upright population`,
/// `upright sweep` and `upright envelope` (a population envelope, longitudinal and
/// lateral) write the same bytes on every instruction-set path this
/// machine supports (`UPRIGHT_LANES`) as with the lanes off (the scalar engine),
/// on one and two threads, for a sweep that mixes both outcomes, cases the kernel
/// does not cover (the foot limiting the torque, a lean reference) and invalid
/// cases (a delay shorter than the step).
#[test]
fn batch_output_is_the_same_on_every_lane_path() {
    let population = ["population", "--n", "3000", "--seed", "7"];
    let sweep = [
        "sweep",
        "--vary",
        "profile.peak_mps2=-0.3:-3:6",
        "--vary",
        "time_step_s=0.001,0.005",
        "--vary",
        "ankle.foot_limits_torque=false,true",
        "--vary",
        "controller.lean_weight=0,0.5",
        "--vary",
        "controller.delay_s=0.002,0.08,0.15",
    ];
    let envelope = [
        "envelope",
        "--jerk",
        "1:8:3",
        "--population",
        "0.9",
        "--n",
        "30",
    ];
    let lateral = ["envelope", "--jerk", "1:8:2", "--lateral"];
    for args in [&population[..], &sweep[..], &envelope[..], &lateral[..]] {
        let off = stdout_of(upright().args(args).env("UPRIGHT_LANES", "off"), 0);
        if args[0] == "envelope" {
            assert!(
                off.starts_with("jerk_mps3,") && off.lines().count() > 8,
                "{off}"
            );
        } else {
            assert!(off.contains("lost-balance"), "{off}");
        }
        if args[0] == "sweep" {
            assert!(
                off.contains(",balanced,") && off.contains("invalid"),
                "{off}"
            );
        }
        for path in upright::Lanes::paths() {
            for threads in ["1", "2"] {
                let out = stdout_of(
                    upright()
                        .args(args)
                        .args(["--threads", threads])
                        .env("UPRIGHT_LANES", path.name()),
                    0,
                );
                assert!(out == off, "{} {path:?} on {threads} threads", args[0]);
            }
        }
    }
}

/// `UPRIGHT_LANES` with a value that is not a path is refused (exit 2), naming the
/// choices.
#[test]
fn an_unknown_lane_path_is_refused() {
    for args in [
        &["population", "--n", "10"][..],
        &["envelope", "--jerk", "1:2:2"],
    ] {
        let e = stderr_of(upright().args(args).env("UPRIGHT_LANES", "sse9"), 2);
        assert!(
            e.contains("UPRIGHT_LANES=sse9") && e.contains("avx512"),
            "{e}"
        );
    }
}
