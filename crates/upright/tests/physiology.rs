//! The physiology of the calibrated model: activation dynamics, the lean filter, the
//! foot's torque limit, and the lean-and-release protocol. Each test states the
//! physics it protects.

use crate::common::run;
use upright::batch::{lean_release, static_lean_limit_rad};
use upright::files::load_str;
use upright::{Activation, Controller, Criteria, Profile, Scenario};

fn lean_release_scenario(model: &str) -> Scenario {
    let text = format!("preset = \"lean-release\"\n[model]\nname = \"{model}\"\n");
    load_str(&text, None, &[]).unwrap().scenario
}

/// Muscle activation dynamics (eq. M11) make the active torque continuous: when the
/// release is sensed the neural command jumps, but the torque rises smoothly from its
/// held value. Without activation (quiet-stance) the same jump reaches the torque at
/// once. Catches an activation filter that is bypassed or applied to the wrong signal.
#[test]
fn activation_dynamics_keep_the_active_torque_from_jumping() {
    let max_step_change = |s: &Scenario| {
        let mut s = s.clone();
        s.initial.theta_rad = 0.08;
        let tr = run(&s).trajectory.unwrap();
        tr.active_torque_nm
            .windows(2)
            .map(|w| (w[1] - w[0]).abs())
            .fold(0.0, f64::max)
    };
    let smooth = max_step_change(&lean_release_scenario("calibrated"));
    let instant = max_step_change(&lean_release_scenario("quiet-stance"));
    // One 5 ms step of a critically damped 16 rad/s filter passes at most
    // ω·dt/e ≈ 3 % of a command jump; the instant controller passes all of it.
    assert!(
        smooth < 6.0,
        "activation: largest change in one step {smooth} N·m"
    );
    assert!(instant > 40.0, "no activation: the jump {instant} N·m");
}

/// The lean filter (eq. M10) only delays the reference: with w = 1 and any time
/// constant, under a constant floor acceleration the body settles exactly on the
/// gravito-inertial vertical atan(a_b/g), where the ankle carries no torque.
#[test]
fn the_filtered_lean_settles_on_the_gravito_inertial_vertical() {
    let mut s = Scenario::new(
        upright::Passenger::male_50th(),
        Profile::Step(upright::Step {
            onset_s: 0.0,
            accel_mps2: -0.6,
            duration_s: None,
        }),
    );
    s.criteria = Criteria::new(&[]);
    s.duration_s = 60.0;
    let Controller::DelayedPd(pd) = &mut s.controller else {
        panic!()
    };
    pd.lean_weight = 1.0;
    pd.lean_time_constant_s = 2.0;
    pd.activation = Some(Activation::default());
    let tr = run(&s).trajectory.unwrap();
    let settled = *tr.theta_rad.last().unwrap();
    let exact = (-0.6f64 / upright::model::GRAVITY_MPS2).atan();
    assert!(
        (settled - exact).abs() < 1e-8,
        "settled {settled}, atan(a/g) {exact}"
    );
    assert!(tr.ankle_torque_nm.last().unwrap().abs() < 1e-5);
}

/// Strength per direction: the total ankle torque never exceeds the plantarflexion
/// limit towards the toe nor the (weaker) dorsiflexion limit towards the heel.
#[test]
fn strength_is_limited_per_direction() {
    for facing in ["forward", "backward"] {
        let text = format!(
            "[passenger]\nfacing = \"{facing}\"\n[ankle]\nmax_plantarflexion_nm = 120\nmax_dorsiflexion_nm = 30\n[criteria]\nuse = [\"angle\"]\n"
        );
        let s = load_str(&text, None, &[]).unwrap().scenario;
        let tr = run(&s).trajectory.unwrap();
        let hi = tr.ankle_torque_nm.iter().copied().fold(f64::MIN, f64::max);
        let lo = tr.ankle_torque_nm.iter().copied().fold(f64::MAX, f64::min);
        assert!(
            hi <= 120.0 && lo >= -30.0,
            "{facing}: torque in [{lo}, {hi}]"
        );
    }
}

/// The flat foot's limit (eq. M12): with it, the centre of pressure τ/F_z stays on the
/// foot at every instant, however hard the muscles push; without it the same run puts
/// it past the toe.
#[test]
fn the_foot_limit_keeps_the_centre_of_pressure_on_the_foot() {
    let text = "[criteria]\nuse = [\"angle\"]\n[model]\nfoot_limits_torque = true\n";
    let s = load_str(text, None, &[]).unwrap().scenario;
    let tr = run(&s).trajectory.unwrap();
    let (toe, heel) = (s.ankle.toe_m, s.ankle.heel_m);
    for (t, p) in tr.time_s.iter().zip(&tr.cop_m) {
        assert!(
            *p <= toe * (1.0 + 1e-12) && *p >= -heel * (1.0 + 1e-12),
            "t = {t}: CoP {p}"
        );
    }
    let mut free = s.clone();
    free.ankle.foot_limits_torque = false;
    let tr = run(&free).trajectory.unwrap();
    assert!(
        tr.cop_m.iter().any(|p| *p > toe),
        "the unlimited run leaves the foot"
    );
}

/// The lean-and-release limit lies between upright and the static limit, where the
/// still body's centre of pressure reaches the toe (sin θ = toe/L); the calibrated
/// 50th-percentile man's limit lies within the published 5.9 ± 1.1°.
#[test]
fn the_largest_recoverable_lean_is_within_the_published_range() {
    let s = lean_release_scenario("calibrated");
    let r = lean_release(&s).unwrap();
    let deg = r.largest_recoverable_lean_rad.to_degrees();
    assert!(
        (5.9 - 1.1..=5.9 + 1.1).contains(&deg),
        "largest recoverable lean {deg}°"
    );
    assert!(r.largest_recoverable_lean_rad < static_lean_limit_rad(&s));
    assert_eq!(
        static_lean_limit_rad(&s),
        (s.ankle.toe_m / s.passenger.com_height_m).asin()
    );
    // Just above the limit the heels lift; just below they stay down.
    let mut ws = upright::Workspace::default();
    let limit = r.largest_recoverable_lean_rad;
    assert!(upright::batch::recovers(&mut ws, &s, limit).unwrap());
    assert!(!upright::batch::recovers(&mut ws, &s, limit + 1e-4).unwrap());
}

/// The calibrated benchmark case is what it says: balanced for its whole 5 s.
#[test]
fn the_calibrated_benchmark_case_is_balanced() {
    let r = run(&upright::reference::calibrated_balanced());
    assert_eq!(r.outcome, upright::Outcome::Balanced);
    assert_eq!(r.end_s, 5.0);
}

/// The quiet-stance passenger under a constant floor acceleration, no criteria.
fn steady(accel_mps2: f64) -> Scenario {
    let mut s = Scenario::of_model(
        &upright::HumanModel::quiet_stance(),
        upright::Passenger::male_50th(),
        Profile::Step(upright::Step {
            onset_s: 0.0,
            accel_mps2,
            duration_s: None,
        }),
    );
    s.criteria = Criteria::new(&[]);
    s.duration_s = 30.0;
    s.ankle.max_plantarflexion_nm = None;
    s.ankle.max_dorsiflexion_nm = None;
    s
}

/// Perturbation-dependent gain (Kim, Atkeson & Park 2012): with K_a·(1 + c·|e|) the
/// settled lean solves M·g·L·sin θ − M·L·a_b·cos θ = K·θ + K_a·(1 + c·|θ|)·θ exactly,
/// and a growing gain leans less than a constant one.
#[test]
fn a_growing_gain_settles_at_its_own_equilibrium() {
    let a_b = -0.6;
    let mut settled = Vec::new();
    for c in [0.0, 5.0] {
        let mut s = steady(a_b);
        let Controller::DelayedPd(pd) = &mut s.controller else {
            panic!()
        };
        pd.gain_growth_per_rad = c;
        let (ka, k) = (pd.gain_nm_per_rad, s.ankle.passive_stiffness_nm_per_rad);
        let body = upright::sim::Body::of(&s.passenger);
        let mut th: f64 = 0.0;
        for _ in 0..80 {
            let f = body.mgl_nm * th.sin()
                - body.ml_kgm * a_b * th.cos()
                - k * th
                - ka * (1.0 + c * th.abs()) * th;
            let df = body.mgl_nm * th.cos() + body.ml_kgm * a_b * th.sin()
                - k
                - ka * (1.0 + 2.0 * c * th.abs());
            th -= f / df;
        }
        let tr = run(&s).trajectory.unwrap();
        let last = *tr.theta_rad.last().unwrap();
        assert!(
            (last - th).abs() < 1e-9,
            "c = {c}: settled {last}, exact {th}"
        );
        settled.push(last.abs());
    }
    assert!(settled[1] < settled[0], "{settled:?}");
}

/// Acceleration feedback (Welch & Ting 2009) acts on θ̈(t−d), which is zero in a
/// steady lean: it changes the transient, never the equilibrium.
#[test]
fn acceleration_feedback_leaves_the_equilibrium_alone() {
    let plain = run(&steady(-0.6)).trajectory.unwrap();
    let mut s = steady(-0.6);
    let Controller::DelayedPd(pd) = &mut s.controller else {
        panic!()
    };
    pd.accel_gain_nms2_per_rad = 0.05 * upright::sim::Body::of(&s.passenger).mgl_nm;
    let with = run(&s).trajectory.unwrap();
    let (a, b) = (
        *plain.theta_rad.last().unwrap(),
        *with.theta_rad.last().unwrap(),
    );
    assert!((a - b).abs() < 1e-9, "{a} vs {b}");
    let early = |tr: &upright::Trajectory| tr.theta_rad[60];
    assert!(
        (early(&plain) - early(&with)).abs() > 1e-6,
        "the transient changes"
    );
}
