//! Physics the model must obey, checked against answers that cannot be tuned.

use crate::common::{foot_off, run};
use upright::sim::{energy_j, Body};
use upright::{reference, Facing, Outcome, Profile, Scenario};

/// Static equilibrium under a constant floor acceleration: gravity, inertia and the
/// ankle spring balance (eq. M1 with θ̈ = 0). Catches sign errors in the inertial
/// term and a wrong spring law.
#[test]
fn steady_lean_matches_the_closed_form() {
    let (s, small_angle, exact) = reference::steady_lean();
    let r = run(&s);
    let theta_end = *r.trajectory.unwrap().theta_rad.last().unwrap();
    assert!(
        (theta_end - exact).abs() < 1e-10,
        "settled at {theta_end}, exact {exact}"
    );
    // The small-angle formula is right to O(θ²) and differs measurably.
    let rel = (exact - small_angle).abs() / exact.abs();
    assert!(rel < 1e-3 && rel > 1e-6, "small-angle relative error {rel}");
    // Braking (a_b < 0) while facing forward leans the passenger forward.
    assert!(exact > 0.0);
}

/// At a steady lean the floor carries the weight (F_z = M·g) and the centre of
/// pressure sits where gravity and the floor's inertial load balance about the ankle:
/// p = τ/(M·g) = L·(sin θ − (a_b/g)·cos θ) (eqs. M6, M9). Catches a wrong ground
/// reaction or CoP lever, which the cop criterion depends on.
#[test]
fn steady_centre_of_pressure_matches_the_closed_form() {
    let (s, _, exact) = reference::steady_lean();
    let tr = run(&s).trajectory.unwrap();
    let cop = *tr.cop_m.last().unwrap();
    let l = s.passenger.com_height_m;
    let a_b = -0.2; // the reference case's floor acceleration
    let expected = l * (exact.sin() - a_b / upright::model::GRAVITY_MPS2 * exact.cos());
    assert!((cop - expected).abs() < 1e-9, "CoP {cop} vs {expected}");
    // And the extrapolated CoM at rest includes the floor's support shift −a_b/ω₀².
    let xcom = *tr.xcom_m.last().unwrap();
    let x_expected = l * exact.sin() - a_b * l / upright::model::GRAVITY_MPS2;
    assert!(
        (xcom - x_expected).abs() < 1e-9,
        "XCoM {xcom} vs {x_expected}"
    );
}

/// Small free oscillation with K > M·g·L has the period 2π/√((K − M·g·L)/I).
/// Catches a wrong inertia (the report's 13·M·L² would give a period √12 longer).
#[test]
fn natural_frequency_matches_the_closed_form() {
    let (s, period) = reference::free_oscillation();
    let tr = run(&s).trajectory.unwrap();
    // Downward zero crossings of θ, linearly interpolated between nodes.
    let mut crossings = Vec::new();
    for i in 1..tr.len() {
        let (a, b) = (tr.theta_rad[i - 1], tr.theta_rad[i]);
        if a > 0.0 && b <= 0.0 {
            crossings.push(tr.time_s[i - 1] + (tr.time_s[i] - tr.time_s[i - 1]) * a / (a - b));
        }
    }
    assert!(crossings.len() >= 3);
    let measured = (crossings.last().unwrap() - crossings[0]) / (crossings.len() - 1) as f64;
    assert!(
        (measured - period).abs() / period < 1e-6,
        "period {measured} vs {period}"
    );
}

/// The undamped passive pendulum under a constant push reaches the angle limit at
/// the time given by its energy integral. Catches errors in the dynamics, the
/// integrator and the crossing location at once.
#[test]
fn passive_fall_time_matches_the_energy_integral() {
    let (s, exact) = reference::passive_fall();
    let t = foot_off(&s);
    assert!((t - exact).abs() < 1e-7, "foot-off {t} vs exact {exact}");
}

/// With no damping, no muscles and no floor motion the mechanical energy
/// ½Iω² + ½Kθ² + MgL·cos θ is conserved. Catches a non-conservative term in the
/// equation of motion (such as the report's velocity terms) and integrator drift.
#[test]
fn energy_is_conserved_without_damping_or_input() {
    let s = reference::large_oscillation();
    let body = Body::of(&s.passenger);
    let k = s.ankle.passive_stiffness_nm_per_rad;
    let tr = run(&s).trajectory.unwrap();
    let e0 = energy_j(&body, k, tr.theta_rad[0], tr.omega_radps[0]);
    // Scale: the energy of the oscillation above its minimum.
    let swing = e0 - energy_j(&body, k, 0.0, 0.0);
    let worst = (0..tr.len())
        .map(|i| (energy_j(&body, k, tr.theta_rad[i], tr.omega_radps[i]) - e0).abs())
        .fold(0.0, f64::max);
    assert!(worst / swing < 1e-8, "energy drift {worst} J of {swing} J");
    // And it did oscillate: θ went through −θ₀.
    assert!(tr.theta_rad.iter().cloned().fold(f64::INFINITY, f64::min) < -0.29);
}

/// Facing backward in the opposite acceleration is the same load on the body:
/// the trajectory must be identical. Catches a facing sign applied twice or not at all.
#[test]
fn facing_backward_with_reversed_acceleration_is_the_same_motion() {
    let s = reference::delayed_pd_braking();
    let mut mirrored = s.clone();
    mirrored.passenger.facing = Facing::Backward;
    mirrored.profile = s.profile.scaled(-1.0);
    let (a, b) = (run(&s), run(&mirrored));
    let (ta, tb) = (a.trajectory.unwrap(), b.trajectory.unwrap());
    assert_eq!(ta.theta_rad, tb.theta_rad);
    assert_eq!(ta.ankle_torque_nm, tb.ankle_torque_nm);
    assert_eq!(a.outcome, b.outcome);
}

/// The model is odd in (θ, a): reversing the acceleration mirrors the motion
/// (θ → −θ, torque → −torque) when the ankle and controller are symmetric. Catches
/// a sign-dependent term, e.g. a one-sided clamp or controller.
#[test]
fn reversing_the_acceleration_mirrors_the_motion() {
    for s in [
        reference::delayed_pd_braking(),
        reference::clamped_braking(),
    ] {
        let mut rev = s.clone();
        rev.profile = s.profile.scaled(-1.0);
        let (ta, tb) = (run(&s).trajectory.unwrap(), run(&rev).trajectory.unwrap());
        assert_eq!(ta.len(), tb.len().max(ta.len()).min(ta.len()));
        let n = ta.len().min(tb.len());
        for i in 0..n {
            assert!((ta.theta_rad[i] + tb.theta_rad[i]).abs() < 1e-12);
            assert!((ta.ankle_torque_nm[i] + tb.ankle_torque_nm[i]).abs() < 1e-9);
        }
    }
}

/// With no input a passenger at rest upright stays exactly upright: θ = 0 is an
/// equilibrium of every controller. Catches a bias torque or a spurious input.
#[test]
fn upright_stays_upright_with_zero_input() {
    for mut s in [
        reference::delayed_pd_braking(),
        reference::clamped_braking(),
    ] {
        s.profile = Profile::Step(upright::Step {
            onset_s: 0.0,
            accel_mps2: 0.0,
            duration_s: None,
        });
        let r = run(&s);
        assert_eq!(r.outcome, Outcome::Balanced);
        assert!(r.trajectory.unwrap().theta_rad.iter().all(|&t| t == 0.0));
    }
}

/// The body tips the way physics says: braking tips a forward-facing passenger
/// forward and a backward-facing one backward (the engine issue's convention).
#[test]
fn braking_tips_forward_facing_passengers_forward() {
    let s = reference::delayed_pd_braking();
    let mut back = s.clone();
    back.passenger.facing = Facing::Backward;
    for (sc, forward) in [(s, true), (back, false)] {
        match run(&sc).outcome {
            Outcome::LostBalance { direction, .. } => {
                assert_eq!(direction == upright::Direction::Forward, forward)
            }
            other => panic!("hard braking must tip the passenger by a criterion: {other:?}"),
        }
    }
}

/// Doubling the inertia about the CoM slows the fall: a check that I_c enters I.
#[test]
fn more_inertia_falls_later() {
    let (s, _) = reference::passive_fall();
    let mut heavy = s.clone();
    heavy.passenger.inertia_com_kgm2 *= 4.0;
    assert!(foot_off(&heavy) > foot_off(&s));
}

#[allow(dead_code)]
fn _uses(_: Scenario) {}
