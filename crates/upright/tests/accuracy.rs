//! Numerical accuracy: convergence order and agreement with a tight reference.

use crate::common::{foot_off, with_step};
use upright::reference;
use upright::{Controller, Profile, ReportController, Step};

/// RK4 with stage-time evaluation of input and delayed state, steps aligned with
/// every breakpoint, and Hermite history: the foot-off time converges at fourth
/// order. Catches input held over a step (first order), linear history
/// interpolation (second order) and unaligned corners.
#[test]
fn foot_off_time_converges_at_fourth_order() {
    let s = reference::delayed_pd_smooth();
    let steps = [0.04, 0.02, 0.01, 0.005];
    let t_ref = foot_off(&with_step(&s, 0.000_625));
    let errors: Vec<f64> = steps
        .iter()
        .map(|&dt| (foot_off(&with_step(&s, dt)) - t_ref).abs())
        .collect();
    // Over the whole range (three halvings) the order is 4; each single halving is
    // within pre-asymptotic noise of it. A first-, second- or third-order defect
    // anywhere would pull the average to its own order.
    let average = (errors[0] / errors[3]).log2() / 3.0;
    assert!(
        (3.8..4.3).contains(&average),
        "average order {average}; errors {errors:?}"
    );
    for w in errors.windows(2) {
        let order = (w[0] / w[1]).log2();
        assert!(
            (3.4..4.8).contains(&order),
            "observed order {order}; errors {errors:?}"
        );
    }
}

fn assert_close_to_fine_reference(s: &upright::Scenario, tol_s: f64) -> f64 {
    let coarse = foot_off(s);
    let fine = foot_off(&with_step(s, s.time_step_s / 100.0));
    let diff = (coarse - fine).abs();
    assert!(
        diff < tol_s,
        "foot-off {coarse} vs reference {fine}: {diff} s"
    );
    diff
}

/// At the default step the foot-off time agrees with RK4 at a 100× smaller step to
/// far better than 1 ms (the requirement), for delayed PD with and without the
/// strength limit clamping. The clamp's onset is a kink the steps cannot be aligned
/// with, so that case is only second order: ≈ 7e-7 s at 5 ms.
#[test]
fn default_step_agrees_with_a_100x_finer_reference() {
    assert_eq!(
        reference::delayed_pd_braking().time_step_s,
        upright::model::TIME_STEP_DEFAULT_S
    );
    assert_close_to_fine_reference(&reference::delayed_pd_braking(), 1e-8);
    assert_close_to_fine_reference(&reference::clamped_braking(), 1e-5);
}

/// The clamped case really clamps before foot-off (otherwise the test above would
/// not cover the strength limit).
#[test]
fn clamped_reference_reaches_its_strength_limit() {
    let mut s = reference::clamped_braking();
    let foot_off = foot_off(&s);
    s.criteria = upright::Criteria::new(&[upright::Criterion::Torque]);
    let r = crate::common::run(&s);
    let torque = r
        .criterion(upright::Criterion::Torque)
        .unwrap()
        .crossing
        .unwrap()
        .time_s;
    assert!(
        torque < foot_off - 0.1,
        "clamp at {torque} s, foot-off {foot_off} s"
    );
    let tr = r.trajectory.unwrap();
    assert!(tr.ankle_torque_nm.iter().all(|t| t.abs() <= 120.0));
}

/// A step jump that falls between grid points is not smeared: the step is split at
/// the jump and each side is sampled from its own side.
#[test]
fn off_grid_jump_is_integrated_exactly() {
    let mut s = reference::delayed_pd_braking();
    s.profile = Profile::Step(Step {
        onset_s: 0.503_7,
        accel_mps2: -1.5,
        duration_s: Some(1.234_5),
    });
    assert_close_to_fine_reference(&s, 1e-7);
}

/// The report's controller (state-dependent, kinked gains) also agrees with a fine
/// reference at the default step.
#[test]
fn report_controller_agrees_with_a_fine_reference() {
    let mut s = reference::delayed_pd_braking();
    s.ankle.passive_stiffness_nm_per_rad = upright::model::REPORT_STIFFNESS_NM_PER_RAD;
    s.controller = Controller::Report(ReportController::default());
    s.criteria = upright::Criteria::new(&[upright::Criterion::Cop]);
    assert_close_to_fine_reference(&s, 1e-5);
}

/// A 100 Hz log has a corner at every sample (linear interpolation of noisy
/// values). Steps end on every sample, and on its copies one and two delays later
/// as far as the law needs them (`Controller::corner_copies`): both for a law that
/// reads the delayed input itself (a lean reference or acceleration feedback), the
/// first for delayed PD without activation dynamics, none with them. The foot-off
/// time at the default 5 ms step is compared with a run at 0.1 ms, with a delay
/// that puts the copies between samples. Measured errors (this policy / every copy
/// / +d copies only / no copies at all), from which the bounds are 3–5× the first:
/// - quiet stance: 1.2e-10 / 1.2e-10 / 1.2e-10 / 1.6e-8 s;
/// - lean reference, unfiltered: 2.8e-11 / 2.8e-11 / 3.2e-10 / 1.3e-6 s;
/// - lean reference, filtered: 8.6e-13 / 8.6e-13 / 7.5e-13 / 2.9e-7 s;
/// - calibrated (activation dynamics): 9.5e-10 / 3.8e-10 / 2.1e-9 / 9.5e-10 s.
///   At other steps the copies do help (docs/validation.md), but at the steps in
///   use (5 and 10 ms) they do not pay for their extra steps, so this law gets
///   none (`Controller::corner_copies`, which `corner_copies_by_law` pins);
/// - acceleration feedback: 7.0e-8 / 7.0e-8 / 4.1e-9 / 1.7e-7 s, limited by the
///   delayed θ̈, which the history interpolates linearly (second order), so this
///   case only guards the 1 ms requirement, with a bound 3,000× inside it. Its
///   +2d copies are kept (a corner reaches θ̈ at t + d undamped and comes back at
///   t + 2d) though on this log they measured worse.
///
/// The first three catch the samples left unaligned, the +d copies dropped and the
/// +2d copies dropped for the lean reference; the calibrated case catches its error
/// growing 4× (a copy rule that made it worse). (The convergence order itself does
/// not show cleanly: how a log's corners split the steps changes with the step.)
#[test]
fn a_sampled_log_is_integrated_accurately_with_the_delayed_copies_it_needs() {
    use upright::{Controller, DelayedPd, HumanModel, Profile, Samples};
    let with = |model: HumanModel, f: &dyn Fn(&mut DelayedPd), scale: f64| {
        let mut s = reference::sampled_log(&model);
        if let Controller::DelayedPd(pd) = &mut s.controller {
            f(pd);
        }
        if let Profile::Samples(p) = &s.profile {
            s.profile = Profile::Samples(Samples {
                time_s: p.time_s.clone(),
                accel_mps2: p.accel_mps2.iter().map(|a| a * scale).collect(),
            });
        }
        s
    };
    let off_grid = |pd: &mut DelayedPd| pd.delay_s = 0.0937;
    let lean = |tau_s: f64| {
        move |pd: &mut DelayedPd| {
            off_grid(pd);
            pd.lean_weight = 0.5;
            pd.lean_time_constant_s = tau_s;
        }
    };
    let feedback = |pd: &mut DelayedPd| {
        off_grid(pd);
        pd.accel_gain_nms2_per_rad = 5.0;
    };
    // (case, scenario, bound at 5 ms [s])
    let cases = [
        (
            "quiet-stance",
            with(HumanModel::quiet_stance(), &off_grid, 1.0),
            5e-10,
        ),
        (
            "lean, unfiltered",
            with(HumanModel::quiet_stance(), &lean(0.0), 2.5),
            1e-10,
        ),
        (
            "lean, filtered",
            with(HumanModel::quiet_stance(), &lean(0.3), 2.5),
            4e-12,
        ),
        (
            "acceleration feedback",
            with(HumanModel::quiet_stance(), &feedback, 1.0),
            3e-7,
        ),
        (
            "calibrated",
            with(HumanModel::calibrated(), &|_| {}, 1.0),
            4e-9,
        ),
    ];
    for (name, s, bound_s) in cases {
        let t_ref = foot_off(&with_step(&s, 0.000_1));
        let error_s = (foot_off(&s) - t_ref).abs();
        assert!(
            error_s < bound_s,
            "{name}: foot-off {error_s} s off at 5 ms (bound {bound_s})"
        );
    }
}

/// Which delayed copies of a sampled log's corners each law gets (the rule the test
/// above measures; `Controller::corner_copies`): a change of the rule fails here,
/// not only where it moves an error past a bound.
#[test]
fn corner_copies_by_law() {
    use upright::{Controller, DelayedPd, HumanModel};
    let law = |model: HumanModel, f: &dyn Fn(&mut DelayedPd)| {
        let mut s = reference::sampled_log(&model);
        if let Controller::DelayedPd(pd) = &mut s.controller {
            f(pd);
        }
        s.controller.corner_copies()
    };
    // Activation dynamics: none.
    assert_eq!(law(HumanModel::calibrated(), &|_| {}), 0);
    // The delayed θ and ω straight into the torque: one delay later.
    assert_eq!(law(HumanModel::quiet_stance(), &|_| {}), 1);
    // The delayed input itself read: one and two delays later, with or without
    // activation.
    assert_eq!(
        law(HumanModel::quiet_stance(), &|pd| pd.lean_weight = 0.5),
        2
    );
    assert_eq!(
        law(HumanModel::calibrated(), &|pd| pd.accel_gain_nms2_per_rad =
            5.0),
        2
    );
    assert_eq!(Controller::None.corner_copies(), 1);
}
