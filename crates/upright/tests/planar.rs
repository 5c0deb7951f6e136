//! The planar model (docs/model.md, § "The planar model"): properties that cannot be
//! tuned. The sagittal results with zero lateral input, rotations of the input,
//! mirror symmetry, energy, small-angle closed forms and the convergence order.

use crate::common::{run, with_step};
use upright::model::{Criteria, Criterion, Direction, Facing, Frontal, HumanModel, Passenger};
use upright::sim::{planar_energy_j, PlanarBody};
use upright::{reference, simulate, Profile, RunOptions, Scenario, Step, StopRule, Trapezoid};

/// A zero lateral channel that adds no breakpoint (a step to 0 at t = 0).
fn zero_lateral() -> Profile {
    Profile::Step(Step {
        onset_s: 0.0,
        accel_mps2: 0.0,
        duration_s: None,
    })
}

fn trapezoid(onset_s: f64, jerk_mps3: f64, peak_mps2: f64, hold_s: f64) -> Profile {
    Profile::Trapezoid(Trapezoid {
        onset_s,
        jerk_mps3,
        peak_mps2,
        hold_s,
    })
}

fn all_criteria(s: &Scenario) -> upright::SimulationResult {
    simulate(
        s,
        &RunOptions {
            record_trajectory: false,
            stop: StopRule::AllCriteria,
        },
    )
    .expect("valid scenario")
}

/// The reference cases the sagittal engine is pinned to, two sampled logs, and the
/// default passenger in every bus preset, both facings.
fn sagittal_cases() -> Vec<Scenario> {
    let mut cases = vec![
        reference::delayed_pd_braking(),
        reference::clamped_braking(),
        reference::delayed_pd_balanced(),
        reference::delayed_pd_smooth(),
        reference::calibrated_balanced(),
        reference::steady_lean().0,
        reference::free_oscillation().0,
        // Logs: every sample a corner, with the delayed copies each law gets
        // (`Controller::corner_copies`: none for the calibrated, one for quiet stance).
        reference::sampled_log(&HumanModel::calibrated()),
        reference::sampled_log(&HumanModel::quiet_stance()),
        reference::passive_fall().0,
    ];
    for p in upright::model::PROFILE_PRESETS {
        for facing in [Facing::Forward, Facing::Backward] {
            let mut s = Scenario::new(Passenger::male_50th(), p.profile());
            s.passenger.facing = facing;
            cases.push(s);
        }
    }
    cases
}

/// With a zero lateral channel the planar engine (two tilt angles, two delay lines,
/// its own loop) gives the sagittal engine's result to the bit, on every reference
/// case: P2 reduces to M1 term for term at φ ≡ 0, P4 to M6, and the loop, the
/// crossing locator and the peaks are the sagittal ones. This pins the planar
/// equations and loop to the independently verified sagittal engine.
#[test]
fn zero_lateral_input_gives_the_sagittal_results_to_the_bit() {
    for s in sagittal_cases() {
        // Only the sagittal criteria, so that the runs stop alike (frontal criteria
        // that never fire would keep `AllCriteria` going).
        let planar = Scenario {
            lateral: Some(zero_lateral()),
            criteria: Criteria {
                enabled: s.criteria.sagittal().to_vec(),
                ..s.criteria.clone()
            },
            ..s.clone()
        };
        assert!(planar.is_planar() && !s.is_planar());
        let (a, b) = (all_criteria(&s), all_criteria(&planar));
        assert_eq!(a.outcome, b.outcome, "{:?}", s.profile);
        assert_eq!(a.end_s.to_bits(), b.end_s.to_bits());
        assert_eq!(a.end_reason, b.end_reason);
        let sagittal: Vec<_> = b
            .criteria
            .iter()
            .filter(|c| !c.criterion.is_frontal())
            .collect();
        assert_eq!(a.criteria.len(), sagittal.len());
        for (x, y) in a.criteria.iter().zip(sagittal) {
            assert_eq!(x, y);
        }
        let (p, q) = (&a.peaks, &b.peaks);
        assert_eq!(p.theta_rad, q.theta_rad);
        assert_eq!(p.ankle_torque_nm, q.ankle_torque_nm);
        assert_eq!(p.torque_demand_nm, q.torque_demand_nm);
        assert_eq!(p.cop_m, q.cop_m);
        assert_eq!(p.xcom_m, q.xcom_m);
        // No frontal motion at all.
        let phi = q.phi_rad.expect("a planar run reports φ");
        assert_eq!((phi.min.value, phi.max.value), (0.0, 0.0));
        for c in b.criteria.iter().filter(|c| c.criterion.is_frontal()) {
            assert!(c.crossing.is_none());
        }
    }
}

/// A sagittal scenario still takes the sagittal engine: its result has no frontal
/// peaks and no frontal criteria, though the default criteria include them.
#[test]
fn sagittal_runs_have_no_frontal_plane() {
    let s = reference::delayed_pd_braking();
    assert!(!s.is_planar());
    let r = all_criteria(&s);
    assert!(r.peaks.phi_rad.is_none() && r.peaks.cop_lateral_m.is_none());
    assert!(r.criteria.iter().all(|c| !c.criterion.is_frontal()));
    let d = Criteria::default();
    assert!(d.has(Criterion::Edge) && !d.has(Criterion::Unload));
}

/// A passenger facing ψ in a pulse along the vehicle's x axis feels, in their own
/// frame, what a passenger facing forward feels in that pulse rotated by −ψ (eq.
/// P1): the same body motion and the same outcome, to rounding.
#[test]
fn rotating_the_passenger_equals_rotating_the_input() {
    for psi in [30.0f64, 90.0, 135.0, -60.0] {
        let pulse = trapezoid(0.5, 3.0, -1.5, 1.0);
        let mut a = Scenario::new(Passenger::male_50th(), pulse.clone());
        a.passenger.facing = Facing::from_deg(psi).unwrap();
        let (c, s) = a.passenger.facing.cos_sin();
        let part = |f: f64| {
            if f == 0.0 {
                zero_lateral()
            } else {
                pulse.scaled(f)
            }
        };
        let mut b = Scenario::new(Passenger::male_50th(), part(c));
        b.lateral = Some(part(-s));
        let (ra, rb) = (run(&a), run(&b));
        assert_eq!(
            std::mem::discriminant(&ra.outcome),
            std::mem::discriminant(&rb.outcome),
            "ψ = {psi}"
        );
        let (ta, tb) = (ra.outcome.foot_off_s(), rb.outcome.foot_off_s());
        match (ta, tb) {
            (Some(x), Some(y)) => assert!((x - y).abs() < 1e-9, "ψ = {psi}: {x} vs {y}"),
            (None, None) => {}
            _ => panic!("ψ = {psi}: {ta:?} vs {tb:?}"),
        }
        let (ja, jb) = (ra.trajectory.unwrap(), rb.trajectory.unwrap());
        let worst = |x: &[f64], y: &[f64]| {
            x.iter()
                .zip(y)
                .map(|(p, q)| (p - q).abs())
                .fold(0.0f64, f64::max)
        };
        assert!(worst(&ja.theta_rad, &jb.theta_rad) < 1e-12, "ψ = {psi}");
        assert!(worst(&ja.phi_rad, &jb.phi_rad) < 1e-12, "ψ = {psi}");
    }
}

/// Mirror symmetry left and right: the lateral input reversed, φ reverses, every
/// time is the same to the bit, and left and right swap (P2 is even in φ, P3 odd,
/// the polynomial sine exactly odd, the controllers odd).
#[test]
fn left_and_right_are_mirror_images() {
    let mut s = Scenario::new(
        upright::model::PassengerPreset::find("female-50th")
            .unwrap()
            .passenger(),
        trapezoid(0.3, 2.0, -1.0, 1.5),
    );
    s.lateral = Some(trapezoid(0.6, 4.0, 1.2, 0.8));
    s.passenger.facing = Facing::from_deg(20.0).unwrap();
    let mut m = s.clone();
    m.lateral = Some(s.lateral.as_ref().unwrap().scaled(-1.0));
    m.passenger.facing = Facing::from_deg(-20.0).unwrap();
    let (a, b) = (all_criteria(&s), all_criteria(&m));
    let flip = |d: Direction| match d {
        Direction::Left => Direction::Right,
        Direction::Right => Direction::Left,
        d => d,
    };
    for (x, y) in a.criteria.iter().zip(&b.criteria) {
        assert_eq!(x.criterion, y.criterion);
        match (x.crossing, y.crossing) {
            (Some(p), Some(q)) => {
                assert_eq!(p.time_s.to_bits(), q.time_s.to_bits(), "{:?}", x.criterion);
                assert_eq!(flip(p.direction), q.direction);
            }
            (None, None) => {}
            other => panic!("{:?}: {other:?}", x.criterion),
        }
        assert_eq!(
            x.usage_forward.to_bits(),
            if x.criterion.is_frontal() {
                y.usage_backward
            } else {
                y.usage_forward
            }
            .to_bits()
        );
    }
    let (p, q) = (a.peaks.phi_rad.unwrap(), b.peaks.phi_rad.unwrap());
    assert_eq!(p.max.value, -q.min.value);
    assert_eq!(p.min.value, -q.max.value);
    assert_eq!(a.peaks.theta_rad, b.peaks.theta_rad);
    assert!(
        a.outcome.foot_off_s().is_some(),
        "the case should test a crossing"
    );
}

/// A free two-angle pendulum on ankle springs (no damping, no muscles, no floor
/// motion) conserves E = ½·J(φ)·θ̇² + ½·I·φ̇² + M·g·L·cos θ·cos φ + ½·K·(θ² + φ²)
/// (eq. P5) through large coupled swings: P2 and P3 come from one Lagrangian.
#[test]
fn free_planar_pendulum_conserves_energy() {
    let mut s = reference::large_oscillation();
    let k = s.ankle.passive_stiffness_nm_per_rad;
    s.lateral = Some(zero_lateral());
    s.frontal = Frontal {
        controller: None,
        passive_stiffness_nm_per_rad: k,
        passive_damping_nms_per_rad: 0.0,
    };
    s.initial.theta_rad = 0.25;
    s.initial.omega_radps = 0.4;
    s.initial.phi_rad = 0.2;
    s.initial.phi_rate_radps = -0.6;
    s.criteria = Criteria::new(&[]);
    s.time_step_s = 0.001;
    let body = PlanarBody::of(&s.passenger);
    let energy = |th: f64, om: f64, ph: f64, pr: f64| {
        planar_energy_j(&body, th, ph, om, pr) + 0.5 * k * (th * th + ph * ph)
    };
    let t = run(&s).trajectory.unwrap();
    let e0 = energy(
        t.theta_rad[0],
        t.omega_radps[0],
        t.phi_rad[0],
        t.phi_rate_radps[0],
    );
    let mut worst = 0.0f64;
    let mut swing = 0.0f64;
    for i in 0..t.len() {
        let e = energy(
            t.theta_rad[i],
            t.omega_radps[i],
            t.phi_rad[i],
            t.phi_rate_radps[i],
        );
        worst = worst.max((e - e0).abs());
        swing = swing.max(t.phi_rad[i].abs());
    }
    assert!(swing > 0.15, "the case must swing in both planes");
    assert!(
        worst / e0.abs() < 1e-9,
        "relative energy drift {}",
        worst / e0.abs()
    );
}

/// Small angles in the frontal plane: a constant lateral floor acceleration a on a
/// damped frontal spring K settles at the exact equilibrium of P3 with θ = 0,
/// M·g·L·sin φ − M·L·a·cos φ = K·φ, close to the linear −M·L·a/(K − M·g·L); and the
/// sagittal plane, with no input, does not move at all.
#[test]
fn frontal_steady_lean_matches_the_closed_form() {
    let (sag, _, _) = reference::steady_lean();
    let b = upright::sim::Body::of(&sag.passenger);
    let (k, damping) = (
        sag.ankle.passive_stiffness_nm_per_rad,
        sag.ankle.passive_damping_nms_per_rad,
    );
    let a = -0.2;
    let mut s = sag.clone();
    s.profile = zero_lateral();
    s.lateral = Some(Profile::Step(Step {
        onset_s: 0.0,
        accel_mps2: a,
        duration_s: None,
    }));
    s.frontal = Frontal {
        controller: None,
        passive_stiffness_nm_per_rad: k,
        passive_damping_nms_per_rad: damping,
    };
    s.criteria = Criteria::new(&[]);
    let mut phi = -b.ml_kgm * a / (k - b.mgl_nm);
    let small = phi;
    for _ in 0..50 {
        let f = b.mgl_nm * phi.sin() - b.ml_kgm * a * phi.cos() - k * phi;
        let df = b.mgl_nm * phi.cos() + b.ml_kgm * a * phi.sin() - k;
        phi -= f / df;
    }
    let t = run(&s).trajectory.unwrap();
    let end = *t.phi_rad.last().unwrap();
    assert!((end - phi).abs() < 1e-9, "φ {end} vs exact {phi}");
    assert!((end - small).abs() < 1e-3 * small.abs(), "linear {small}");
    assert!(t.theta_rad.iter().all(|&x| x == 0.0));
}

/// Small free oscillations in the frontal plane have the period 2π/√((K − M·g·L)/I).
#[test]
fn frontal_small_oscillation_has_the_closed_form_period() {
    let (sag, period) = reference::free_oscillation();
    let mut s = sag.clone();
    s.initial.theta_rad = 0.0;
    s.initial.phi_rad = 0.001;
    s.lateral = Some(zero_lateral());
    s.frontal = Frontal {
        controller: None,
        passive_stiffness_nm_per_rad: s.ankle.passive_stiffness_nm_per_rad,
        passive_damping_nms_per_rad: 0.0,
    };
    s.criteria = Criteria::new(&[]);
    s.time_step_s = 0.001;
    let t = run(&s).trajectory.unwrap();
    // Upward zero crossings of φ̇ (the maxima of φ), linearly interpolated.
    let mut maxima = Vec::new();
    for i in 1..t.len() {
        let (a, b) = (t.phi_rate_radps[i - 1], t.phi_rate_radps[i]);
        if a > 0.0 && b <= 0.0 {
            maxima.push(t.time_s[i - 1] + (t.time_s[i] - t.time_s[i - 1]) * a / (a - b));
        }
    }
    assert!(maxima.len() >= 3);
    let measured = (maxima[maxima.len() - 1] - maxima[0]) / (maxima.len() - 1) as f64;
    assert!(
        (measured - period).abs() < 1e-4 * period,
        "period {measured} vs {period}"
    );
}

/// The frontal foot-off (one foot unloads) converges at fourth order in the step,
/// as the sagittal one does: the planar loop evaluates input and both delayed
/// states at every stage and ends steps on both channels' breakpoints.
#[test]
fn planar_foot_off_converges_at_fourth_order() {
    let mut s = Scenario::of_model(
        &HumanModel::quiet_stance(),
        Passenger::male_50th(),
        trapezoid(0.2, 1.5, -0.4, 2.0),
    );
    s.lateral = Some(trapezoid(0.35, 2.5, 1.2, 2.0));
    s.criteria = Criteria::new(&[Criterion::Unload]);
    s.duration_s = 3.0;
    let unload = |dt: f64| {
        let r = all_criteria(&with_step(&s, dt));
        r.criterion(Criterion::Unload)
            .and_then(|c| c.crossing)
            .expect("the case unloads a foot")
            .time_s
    };
    // Steps of 40 and 20 ms are pre-asymptotic here (single halvings measured 3.7
    // and 3.3); from 10 ms down the order is 4 (3.5, 4.5 and 3.5 per halving: the
    // crossing moves across the step grid, so single halvings scatter).
    let t_ref = unload(0.000_078_125);
    let steps = [0.01, 0.005, 0.0025, 0.00125];
    let errors: Vec<f64> = steps.iter().map(|&dt| (unload(dt) - t_ref).abs()).collect();
    let average = (errors[0] / errors[3]).log2() / 3.0;
    assert!(
        (3.7..4.4).contains(&average),
        "average order {average}; errors {errors:?}"
    );
}

/// The default frontal plane of a planar run: with a lateral pulse, one foot unloads
/// before the body tips over the outer edge, on the side the floor pushes it to.
#[test]
fn a_left_turn_unloads_the_right_foot_first() {
    // The floor accelerates to the vehicle's left: the passenger, facing forward,
    // is thrown to their right.
    let mut s = Scenario::new(Passenger::male_50th(), zero_lateral());
    s.lateral = Some(trapezoid(0.5, 4.0, 2.5, 2.0));
    s.criteria = Criteria::new(&[Criterion::Cop, Criterion::Unload, Criterion::Edge]);
    let r = all_criteria(&s);
    let unload = r.criterion(Criterion::Unload).unwrap().crossing.unwrap();
    let edge = r.criterion(Criterion::Edge).unwrap().crossing.unwrap();
    assert_eq!(unload.direction, Direction::Right);
    assert_eq!(edge.direction, Direction::Right);
    assert!(unload.time_s < edge.time_s);
    assert!(r.peaks.phi_rad.unwrap().min.value < 0.0);
}

/// The two-foot base of support, quasi-statically: a very slow lateral ramp on a
/// passive frontal spring K (no controller) tilts the body until the centre of
/// pressure, p_y = K·φ/(M·g) at rest, reaches half the stance width (`unload`) and
/// then the outer edge (`edge`). Each fires where the static equilibrium
/// M·g·L·sin φ − M·L·a·cos φ = K·φ puts p_y on that line: the lateral acceleration
/// at the crossing matches the closed form to the ramp's small dynamic lag.
#[test]
fn the_feet_unload_and_tip_where_the_static_balance_says() {
    let mut s = Scenario::new(Passenger::male_50th(), zero_lateral());
    let b = upright::sim::Body::of(&s.passenger);
    let k = 3.0 * b.mgl_nm;
    s.frontal = Frontal {
        controller: None,
        passive_stiffness_nm_per_rad: k,
        passive_damping_nms_per_rad: 0.5 * b.mgl_nm,
    };
    let jerk = 0.02;
    s.lateral = Some(trapezoid(0.0, jerk, 2.0, 0.0));
    s.criteria = Criteria::new(&[Criterion::Unload, Criterion::Edge]);
    s.duration_s = 100.0;
    let r = all_criteria(&s);
    let weight = b.mass_kg * upright::model::GRAVITY_MPS2;
    let half = 0.5 * s.passenger.stance_width_m;
    for (c, limit) in [
        (Criterion::Unload, half),
        (Criterion::Edge, half + 0.5 * s.ankle.foot_width_m),
    ] {
        let x = r.criterion(c).unwrap().crossing.expect("fires on the ramp");
        assert_eq!(x.direction, Direction::Right);
        // The body tilts right (φ < 0) until K·|φ| = M·g·limit.
        let phi = -limit * weight / k;
        let a_static = (b.mgl_nm * phi.sin() - k * phi) / (b.ml_kgm * phi.cos());
        let a_at = jerk * x.time_s;
        assert!(
            (a_at - a_static).abs() < 0.005 * a_static,
            "{c:?}: a {a_at} at the crossing, static {a_static}"
        );
    }
}
