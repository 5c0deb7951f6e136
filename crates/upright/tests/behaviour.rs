//! Controllers, criteria, profiles and outputs do what their documentation says.

use crate::common::run;
use upright::model::{ProfilePreset, PROFILE_PRESETS};
use upright::{
    reference, simulate, Controller, Criteria, Criterion, Outcome, Profile, ReportController,
    RunOptions, Samples, Scenario, Side, StopRule, Trapezoid,
};

/// Delayed PD: the delivered active torque is exactly K_a·θ(t−d) + D_a·ω(t−d).
/// With d a multiple of the step, t − d is itself a node, so no interpolation enters.
#[test]
fn delayed_pd_applies_the_delayed_state() {
    let mut s = reference::delayed_pd_braking();
    s.ankle.max_plantarflexion_nm = None;
    s.ankle.max_dorsiflexion_nm = None;
    let Controller::DelayedPd(pd) = s.controller.clone() else {
        panic!()
    };
    let tr = run(&s).trajectory.unwrap();
    let lag = (pd.delay_s / s.time_step_s).round() as usize;
    let mut checked = 0;
    for i in lag..tr.len() {
        let j = i - lag;
        if (tr.time_s[i] - tr.time_s[j] - pd.delay_s).abs() > 1e-12 {
            continue; // a breakpoint node shifted the indices
        }
        let expected =
            pd.gain_nm_per_rad * tr.theta_rad[j] + pd.damping_nms_per_rad * tr.omega_radps[j];
        assert!((tr.active_torque_nm[i] - expected).abs() < 1e-9 * expected.abs().max(1.0));
        checked += 1;
    }
    assert!(checked > 100, "{checked} nodes checked");
}

/// Before its onset the delayed-PD controller delivers nothing.
#[test]
fn delayed_pd_is_silent_before_its_onset() {
    let mut s = reference::delayed_pd_braking();
    if let Controller::DelayedPd(pd) = &mut s.controller {
        pd.onset_s = 0.6;
    }
    let tr = run(&s).trajectory.unwrap();
    for i in 0..tr.len() {
        if tr.time_s[i] < 0.6 {
            assert_eq!(tr.active_torque_nm[i], 0.0);
        }
    }
    assert!(tr.active_torque_nm.iter().any(|&a| a != 0.0));
}

/// The report controller: passive spring only until the reaction time after the
/// perturbation starts, then K_eff = K + G(θ, ω) (eq. M5 and the report's eq. 4.15).
#[test]
fn report_controller_stiffness_is_passive_then_grows() {
    let mut s = reference::delayed_pd_braking();
    s.ankle.max_plantarflexion_nm = None;
    s.ankle.max_dorsiflexion_nm = None;
    s.ankle.passive_stiffness_nm_per_rad = upright::model::REPORT_STIFFNESS_NM_PER_RAD;
    let rc = ReportController::default();
    s.controller = Controller::Report(rc.clone());
    let k = s.ankle.passive_stiffness_nm_per_rad;
    let on = 0.3 + rc.reaction_time_s; // the pulse starts at 0.3 s
    let tr = run(&s).trajectory.unwrap();
    let mut before = 0;
    let mut after = 0;
    for i in 0..tr.len() {
        let kk = tr.stiffness_nm_per_rad[i];
        if kk.is_nan() {
            continue;
        }
        if tr.time_s[i] < on {
            assert!(
                (kk - k).abs() < 1e-6 * k,
                "t = {}: {kk} vs {k}",
                tr.time_s[i]
            );
            before += 1;
        } else {
            let g = rc.gain_nm_per_rad(tr.theta_rad[i], tr.omega_radps[i]);
            assert!((kk - (k + g)).abs() < 1e-6 * k);
            after += (g > 0.0) as usize;
        }
    }
    assert!(before > 10 && after > 10);
}

/// Foot-off is the earliest enabled criterion; with `FootOff` the run stops there
/// and the other criteria read `None`, with `AllCriteria` each reports its own time.
#[test]
fn foot_off_is_the_earliest_criterion_and_stop_rules_agree() {
    let mut s = reference::delayed_pd_braking();
    s.criteria = Criteria::new(&upright::model::ALL_CRITERIA);
    let all = simulate(
        &s,
        &RunOptions {
            record_trajectory: false,
            stop: StopRule::AllCriteria,
        },
    )
    .unwrap();
    let first = simulate(
        &s,
        &RunOptions {
            record_trajectory: false,
            stop: StopRule::FootOff,
        },
    )
    .unwrap();
    assert_eq!(all.outcome, first.outcome);
    assert_eq!(
        all.peaks, first.peaks,
        "peaks are taken up to foot-off only"
    );
    let times: Vec<f64> = all
        .criteria
        .iter()
        .filter_map(|c| c.crossing.map(|x| x.time_s))
        .collect();
    assert_eq!(times.len(), 4);
    let earliest = times.iter().cloned().fold(f64::INFINITY, f64::min);
    assert_eq!(all.outcome.foot_off_s(), Some(earliest));
    assert_eq!(
        first
            .criteria
            .iter()
            .filter(|c| c.crossing.is_some())
            .count(),
        1
    );
    let Outcome::LostBalance { criterion, .. } = all.outcome else {
        panic!()
    };
    let usage = all.criterion(criterion).unwrap().usage_forward;
    assert!(
        (usage - 1.0).abs() < 1e-6,
        "the firing criterion is at its limit: {usage}"
    );
}

/// The angle criterion fires when θ equals the limit, located inside the step.
#[test]
fn angle_crossing_is_located_inside_the_step() {
    let mut s = reference::delayed_pd_braking();
    s.criteria = Criteria::new(&[Criterion::Angle]);
    s.time_step_s = 0.01; // a coarse step: rounding to it would be visible
    let r = simulate(
        &s,
        &RunOptions {
            record_trajectory: false,
            stop: StopRule::FootOff,
        },
    )
    .unwrap();
    let t = r.outcome.foot_off_s().unwrap();
    assert!(
        (t / 0.01 - (t / 0.01).round()).abs() > 1e-3,
        "not rounded to the step: {t}"
    );
    assert!((r.peaks.theta_rad.max.value - s.criteria.forward_limit_rad).abs() < 1e-9);
}

/// A balanced run uses less than all of every limit, and reports each share.
#[test]
fn balanced_run_reports_margins_below_one() {
    let r = run(&reference::delayed_pd_balanced());
    assert_eq!(r.outcome, Outcome::Balanced);
    assert_eq!(r.end_s, 5.0);
    for c in &r.criteria {
        assert!(c.crossing.is_none());
        assert!(c.usage_forward < 1.0 && c.usage_backward < 1.0, "{c:?}");
    }
    assert!(r.criteria.iter().any(|c| c.usage_forward > 0.1));
}

/// Same input, same output, to the bit (including NaN stiffness cells).
#[test]
fn runs_are_bit_identical() {
    let s = reference::clamped_braking();
    let (a, b) = (run(&s), run(&s));
    assert_eq!(a.outcome, b.outcome);
    let (ta, tb) = (a.trajectory.unwrap(), b.trajectory.unwrap());
    for i in 0..ta.len() {
        assert_eq!(ta.row(i).map(f64::to_bits), tb.row(i).map(f64::to_bits));
    }
}

/// A passenger at rest cannot lose balance before the vehicle moves.
#[test]
fn no_criterion_fires_before_the_profile_starts() {
    for p in PROFILE_PRESETS {
        let mut s = Scenario::of_model(
            &upright::HumanModel::quiet_stance(),
            upright::Passenger::male_50th(),
            p.profile(),
        );
        s.criteria = Criteria::new(&upright::model::ALL_CRITERIA);
        let start = s.profile.start_s().unwrap();
        let r = run(&s);
        for c in &r.criteria {
            if let Some(x) = c.crossing {
                assert!(
                    x.time_s > start,
                    "{}: {:?} fired at {} before {start}",
                    p.name,
                    c.criterion,
                    x.time_s
                );
            }
        }
    }
}

/// Samples: linear between points, 0 before the first, the last value after the
/// last; the jump at the first sample is taken from the requested side.
#[test]
fn samples_interpolate_and_hold() {
    let p = Profile::Samples(Samples {
        time_s: vec![1.0, 2.0, 4.0].into(),
        accel_mps2: vec![-1.0, -3.0, -2.0].into(),
    });
    let a = |t| p.accel_mps2(t, Side::Right);
    assert_eq!(a(0.5), 0.0);
    assert_eq!(p.accel_mps2(1.0, Side::Left), 0.0);
    assert_eq!(a(1.0), -1.0);
    assert_eq!(a(1.5), -2.0);
    assert_eq!(a(3.0), -2.5);
    assert_eq!(a(4.0), -2.0);
    assert_eq!(a(100.0), -2.0);
    assert_eq!(p.breakpoints(), vec![1.0, 2.0, 4.0]);
    assert_eq!(p.start_s(), Some(1.0));
}

/// Trapezoid: ramps at the jerk, holds, ramps back; corners are breakpoints.
#[test]
fn trapezoid_has_its_shape() {
    let p = Profile::Trapezoid(Trapezoid {
        onset_s: 0.5,
        jerk_mps3: 2.0,
        peak_mps2: -3.0,
        hold_s: 1.0,
    });
    let a = |t| p.accel_mps2(t, Side::Right);
    assert_eq!(a(0.5), 0.0);
    assert_eq!(a(1.0), -1.0);
    assert_eq!(a(2.0), -3.0);
    assert_eq!(a(2.5), -3.0);
    assert_eq!(a(3.25), -2.5);
    assert_eq!(a(4.0), -1.0);
    assert_eq!(a(4.5), 0.0);
    assert_eq!(p.breakpoints(), vec![0.5, 2.0, 3.0, 4.5]);
}

/// Every preset is found by name and simulates.
#[test]
fn presets_resolve_and_run() {
    for p in PROFILE_PRESETS {
        assert_eq!(ProfilePreset::find(p.name).unwrap().name, p.name);
        run(&Scenario::of_model(
            &upright::HumanModel::quiet_stance(),
            upright::Passenger::male_50th(),
            p.profile(),
        ));
    }
    for p in upright::model::PASSENGER_PRESETS {
        let passenger = upright::model::PassengerPreset::find(p.name)
            .unwrap()
            .passenger();
        assert!((passenger.com_height_m / passenger.stature_m - 0.575).abs() < 1e-3);
    }
}

/// The lean weight w moves the steady posture towards the gravito-inertial vertical:
/// under a constant floor acceleration the settled θ solves
/// M·g·L·sin θ − M·L·a_b·cos θ = K·θ + K_a·(θ − θ_ref) − K·θ_ref, θ_ref = w·atan(a_b/g)
/// (eqs. M1, M8, M10, the lean filter settled), and with w = 1 it is exactly
/// atan(a_b/g), where the ankle carries no torque: the centre of pressure is at the
/// ankle.
#[test]
fn lean_weight_settles_at_the_exact_equilibrium() {
    let mut cop = Vec::new();
    for w in [0.0, 0.5, 1.0] {
        let mut s = Scenario::of_model(
            &upright::HumanModel::quiet_stance(),
            upright::Passenger::male_50th(),
            Profile::Step(upright::Step {
                onset_s: 0.0,
                accel_mps2: -0.6,
                duration_s: None,
            }),
        );
        s.ankle.max_plantarflexion_nm = None;
        s.ankle.max_dorsiflexion_nm = None;
        s.criteria = Criteria::new(&[]);
        s.duration_s = 30.0;
        let Controller::DelayedPd(pd) = &mut s.controller else {
            panic!()
        };
        pd.lean_weight = w;
        let (ka, k) = (pd.gain_nm_per_rad, s.ankle.passive_stiffness_nm_per_rad);
        let body = upright::sim::Body::of(&s.passenger);
        let a_b = -0.6;
        let reference = w * (a_b / upright::model::GRAVITY_MPS2).atan();
        let mut th: f64 = 0.0;
        for _ in 0..60 {
            let f = body.mgl_nm * th.sin()
                - body.ml_kgm * a_b * th.cos()
                - k * th
                - ka * (th - reference)
                + k * reference;
            let df = body.mgl_nm * th.cos() + body.ml_kgm * a_b * th.sin() - k - ka;
            th -= f / df;
        }
        let tr = run(&s).trajectory.unwrap();
        let settled = *tr.theta_rad.last().unwrap();
        assert!(
            (settled - th).abs() < 1e-9,
            "w = {w}: settled {settled}, exact {th}"
        );
        cop.push(tr.cop_m.last().unwrap().abs());
        if w == 1.0 {
            assert!(
                (settled - reference).abs() < 1e-9,
                "w = 1 settles on atan(a_b/g)"
            );
        }
    }
    assert!(
        cop[2] < 1e-6,
        "w = 1: no ankle torque, the CoP at the ankle: {cop:?}"
    );
    assert!(cop[0] > cop[1] && cop[1] > cop[2], "{cop:?}");
}

/// A fall that no enabled criterion catches is still a loss of balance: with only
/// the (unlimited) torque criterion a passive pendulum falls to 90°, and the outcome
/// is `Fell` at that time, never `Balanced`.
#[test]
fn a_fall_no_criterion_catches_is_not_balanced() {
    let (mut s, _) = reference::passive_fall();
    s.criteria = Criteria::new(&[Criterion::Torque]);
    let r = run(&s);
    assert_eq!(r.end_reason, upright::EndReason::Fell);
    // The fall's instant is located: it matches the energy integral to 90°
    // (measured 2.2e-11 s at the default step).
    let exact = reference::passive_fall_time_s(&s, std::f64::consts::FRAC_PI_2);
    match r.outcome {
        Outcome::Fell { time_s, direction } => {
            assert!(
                (time_s - exact).abs() < 1e-9,
                "fell at {time_s}, exact {exact}"
            );
            assert!(time_s <= r.end_s);
            assert_eq!(direction, upright::Direction::Forward);
        }
        other => panic!("expected Fell, got {other:?}"),
    }
}

/// A signal that passes zero only in the right limit at a breakpoint is caught
/// there: a jump to +0.6 m/s² at 0.5 s moves the XCoM (which contains −a_b/ω₀²)
/// behind the heel at once, and the ramp back to 0 by 0.501 s brings it inside again
/// before the step ends. Without the right-limit check this crossing was missed.
#[test]
fn a_crossing_in_a_breakpoints_right_limit_is_caught() {
    let mut s = reference::delayed_pd_braking();
    s.profile = Profile::Samples(Samples {
        time_s: vec![0.5, 0.501].into(),
        accel_mps2: vec![0.6, 0.0].into(),
    });
    s.criteria = Criteria::new(&[Criterion::Xcom]);
    let r = run(&s);
    assert_eq!(
        r.outcome,
        Outcome::LostBalance {
            time_s: 0.5,
            criterion: Criterion::Xcom,
            direction: upright::Direction::Backward
        }
    );
}
