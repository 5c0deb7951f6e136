//! Bad input is refused with the field, the value and the fix; never a panic or NaN.

use upright::{
    reference, simulate, Controller, Profile, RunOptions, Samples, Scenario, SimulationError,
    Trapezoid,
};

fn refused(s: &Scenario) -> upright::InvalidParameter {
    match simulate(s, &RunOptions::default()) {
        Err(SimulationError::Invalid(e)) => e,
        other => panic!("expected a validation error, got {other:?}"),
    }
}

#[test]
fn each_bad_value_names_its_field() {
    let base = reference::delayed_pd_braking();
    type Breaker = Box<dyn Fn(&mut Scenario)>;
    let cases: Vec<(&str, Breaker)> = vec![
        ("passenger.mass_kg", Box::new(|s| s.passenger.mass_kg = 0.0)),
        (
            "passenger.com_height_m",
            Box::new(|s| s.passenger.com_height_m = -1.0),
        ),
        (
            "passenger.mass_kg",
            Box::new(|s| s.passenger.mass_kg = f64::NAN),
        ),
        (
            "ankle.passive_stiffness_nm_per_rad",
            Box::new(|s| s.ankle.passive_stiffness_nm_per_rad = -5.0),
        ),
        (
            "ankle.max_plantarflexion_nm",
            Box::new(|s| s.ankle.max_plantarflexion_nm = Some(0.0)),
        ),
        ("ankle.toe_m", Box::new(|s| s.ankle.toe_m = 0.0)),
        ("ankle.heel_m", Box::new(|s| s.ankle.heel_m = f64::INFINITY)),
        (
            "controller.delay_s",
            Box::new(|s| {
                if let Controller::DelayedPd(p) = &mut s.controller {
                    p.delay_s = -0.1
                }
            }),
        ),
        ("time_step_s", Box::new(|s| s.time_step_s = 0.2)),
        ("time_step_s", Box::new(|s| s.time_step_s = 0.0)),
        ("duration_s", Box::new(|s| s.duration_s = -1.0)),
        ("duration_s", Box::new(|s| s.duration_s = 1e9)),
        (
            "criteria.forward_limit_deg",
            Box::new(|s| s.criteria.forward_limit_rad = 95f64.to_radians()),
        ),
        (
            "criteria.backward_limit_deg",
            Box::new(|s| s.criteria.backward_limit_rad = 0.0),
        ),
        (
            "profile.jerk_mps3",
            Box::new(|s| {
                s.profile = Profile::Trapezoid(Trapezoid {
                    onset_s: 0.0,
                    jerk_mps3: 0.0,
                    peak_mps2: -1.0,
                    hold_s: 1.0,
                })
            }),
        ),
        (
            "profile.time_s[2]",
            Box::new(|s| {
                s.profile = Profile::Samples(Samples {
                    time_s: vec![0.0, 1.0, 1.0].into(),
                    accel_mps2: vec![0.0, -1.0, -1.0].into(),
                })
            }),
        ),
        (
            "profile.time_s",
            Box::new(|s| {
                s.profile = Profile::Samples(Samples {
                    time_s: vec![0.0].into(),
                    accel_mps2: vec![-1.0].into(),
                })
            }),
        ),
        (
            "profile.accel_mps2[1]",
            Box::new(|s| {
                s.profile = Profile::Samples(Samples {
                    time_s: vec![0.0, 1.0].into(),
                    accel_mps2: vec![0.0, f64::NAN].into(),
                })
            }),
        ),
    ];
    for (field, break_it) in cases {
        let mut s = base.clone();
        break_it(&mut s);
        let e = refused(&s);
        assert_eq!(e.field, field, "{e}");
        let text = e.to_string();
        assert!(text.contains(field) && text.contains("Fix:"), "{text}");
    }
}

/// A sampled profile's checks are made once and shared by its clones (a scan's
/// thousand passengers share one event's log): a clone of a refused log is refused
/// again with the same field, and a clone of a good one still runs.
#[test]
fn a_log_s_clones_share_its_verdict() {
    let mut bad = reference::delayed_pd_braking();
    bad.duration_s = 2.0;
    bad.profile = Profile::Samples(Samples {
        time_s: vec![0.0, 0.5, 0.5, 1.0].into(),
        accel_mps2: vec![0.0, -1.0, -1.0, 0.0].into(),
    });
    for _ in 0..3 {
        let e = refused(&bad.clone());
        assert_eq!(e.field, "profile.time_s[2]", "{e}");
    }
    let mut good = bad.clone();
    good.profile = Profile::Samples(Samples {
        time_s: vec![0.0, 0.5, 0.75, 1.0].into(),
        accel_mps2: vec![0.0, -1.0, -1.0, 0.0].into(),
    });
    for _ in 0..3 {
        assert!(simulate(&good.clone(), &RunOptions::default()).is_ok());
    }
    // The values alone decide: the same times with a NaN acceleration are refused.
    let Profile::Samples(g) = &good.profile else {
        unreachable!()
    };
    let mut nan = good.clone();
    nan.profile = Profile::Samples(Samples {
        time_s: g.time_s.clone(),
        accel_mps2: vec![0.0, f64::NAN, -1.0, 0.0].into(),
    });
    assert_eq!(refused(&nan).field, "profile.accel_mps2[1]");
}

/// A time step longer than the delay is refused with the largest step allowed.
#[test]
fn step_longer_than_the_delay_names_the_limit() {
    let mut s = reference::delayed_pd_braking();
    s.time_step_s = 0.15;
    let e = refused(&s);
    assert!(e.fix.contains("0.1"), "{e}");
}

/// Extreme but valid parameters end in an outcome or a clear error, never NaN.
#[test]
fn extreme_parameters_give_an_outcome_not_nan() {
    let mut s = reference::delayed_pd_braking();
    s.passenger.mass_kg = 1e6;
    s.ankle.passive_stiffness_nm_per_rad = 1e12;
    if let Controller::DelayedPd(p) = &mut s.controller {
        p.gain_nm_per_rad = 1e12;
    }
    match simulate(&s, &RunOptions::default()) {
        Ok(r) => assert!(r.end_s.is_finite()),
        Err(SimulationError::NonFinite { time_s, .. }) => assert!(time_s.is_finite()),
        Err(e) => panic!("{e}"),
    }
}

/// An empty scenario file is exactly the built-in default scenario, so the command
/// line can start from "" and `--set preset=NAME` starts from that preset alone.
#[test]
fn empty_scenario_is_the_default_scenario() {
    use upright::files::load_str;
    use upright::model::ScenarioPreset;
    let empty = load_str("", None, &[]).unwrap();
    let default = load_str(ScenarioPreset::find("default").unwrap().toml, None, &[]).unwrap();
    assert_eq!(empty.scenario, default.scenario);
    assert_eq!(empty.scenario, upright::Scenario::builtin_default());
}
