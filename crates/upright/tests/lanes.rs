//! The lane engine ([`upright::simulate_many`]) against the scalar engine: the same
//! results to the bit, on every instruction-set path this machine supports, at
//! every lane count, for random valid scenarios (covered by the kernel and not,
//! mixed in one batch so lanes are refilled and fall back case by case) and the
//! reference cases.

use upright::batch::Population;
use upright::model::ALL_CRITERIA;
use upright::{
    reference, simulate_many, simulate_with, Activation, Controller, Criteria, Criterion, Facing,
    LaneWorkspace, Lanes, Profile, RunHooks, RunOptions, Samples, Scenario, Step, StopRule,
    Trapezoid, Workspace,
};

/// The test's random numbers: the population's own seeded stream.
struct Draws(rand_chacha::ChaCha12Rng);

impl Draws {
    fn u(&mut self) -> f64 {
        use rand::RngExt;
        self.0.random()
    }

    fn chance(&mut self, p: f64) -> bool {
        self.u() < p
    }
}

/// A random scenario around the default (calibrated model, hard braking) and the
/// reference cases: gains, delays (also 0), onsets (also 0, and later than the
/// pulse), activation on or off, gain growth, acceleration feedback, strength
/// limits or none, a tethered lean-and-release start, facings, criteria subsets,
/// pulses from gentle to violent (also −0.0 and pulses at t = 0), durations and
/// steps; and about one in six of a shape the kernel does not cover (step and
/// sampled profiles, the report controller, no controller, a lean reference, the
/// foot limiting the torque), which the engine must hand to the scalar engine. Some
/// are invalid (the step longer than the delay), which must give the same error.
fn random_scenario(r: &mut Draws, i: usize) -> Scenario {
    let mut s = match i % 6 {
        0 => Scenario::builtin_default(),
        1 => reference::delayed_pd_braking(),
        2 => reference::delayed_pd_balanced(),
        3 => reference::calibrated_balanced(),
        4 => reference::clamped_braking(),
        _ => reference::large_oscillation(),
    };
    let onset = if r.chance(0.15) { 0.0 } else { 1.2 * r.u() };
    let peak = match r.u() {
        u if u < 0.04 => -0.0,
        u if u < 0.75 => -(0.1 + 4.0 * r.u()),
        _ => 0.1 + 4.0 * r.u(),
    };
    s.profile = Profile::Trapezoid(Trapezoid {
        onset_s: onset,
        jerk_mps3: 0.5 + 15.0 * r.u(),
        peak_mps2: peak,
        hold_s: if r.chance(0.1) { 0.0 } else { 2.0 * r.u() },
    });
    if let Controller::DelayedPd(pd) = &mut s.controller {
        pd.gain_nm_per_rad *= 0.3 + 1.5 * r.u();
        pd.damping_nms_per_rad *= 0.3 + 1.5 * r.u();
        if r.chance(0.3) {
            pd.delay_s = if r.chance(0.15) {
                0.0
            } else {
                0.01 + 0.2 * r.u()
            };
        }
        if r.chance(0.3) {
            pd.onset_s = if r.chance(0.3) { 0.0 } else { r.u() };
        }
        if r.chance(0.4) {
            pd.activation = if r.chance(0.3) {
                None
            } else {
                Some(Activation {
                    natural_frequency_radps: 5.0 + 20.0 * r.u(),
                    damping_ratio: 0.3 + r.u(),
                })
            };
        }
        if r.chance(0.15) {
            pd.gain_growth_per_rad = 20.0 * r.u();
        }
        if r.chance(0.15) {
            pd.accel_gain_nms2_per_rad = 5.0 * r.u();
        }
    }
    if r.chance(0.3) {
        let m = 30.0 + 500.0 * r.u();
        (s.ankle.max_plantarflexion_nm, s.ankle.max_dorsiflexion_nm) = if r.chance(0.2) {
            (None, None)
        } else {
            (Some(m), Some(m * (0.2 + r.u())))
        };
    }
    if r.chance(0.08) {
        s.initial.theta_rad = 0.12 * r.u();
        s.initial.ankle_torque_nm = Some(40.0 * r.u());
    } else if r.chance(0.1) {
        s.initial.theta_rad = 0.05 * (r.u() - 0.5);
        s.initial.omega_radps = 0.2 * (r.u() - 0.5);
    }
    if r.chance(0.4) {
        s.passenger.facing = Facing::Backward;
    }
    if r.chance(0.3) {
        let enabled: Vec<Criterion> = ALL_CRITERIA
            .iter()
            .copied()
            .filter(|_| r.chance(0.5))
            .collect();
        s.criteria = Criteria {
            forward_limit_rad: (2.0 + 28.0 * r.u()).to_radians(),
            backward_limit_rad: (2.0 + 28.0 * r.u()).to_radians(),
            ..Criteria::new(&enabled)
        };
    }
    if r.chance(0.3) {
        s.duration_s = 0.1 + 5.0 * r.u();
    }
    if r.chance(0.2) {
        s.time_step_s *= 0.2 + 0.9 * r.u();
    }
    // Shapes the kernel does not cover.
    match r.u() {
        u if u < 0.04 => {
            s.profile = Profile::Step(Step {
                onset_s: onset,
                accel_mps2: peak,
                duration_s: r.chance(0.5).then(|| 0.05 + r.u()),
            })
        }
        u if u < 0.07 => {
            s.profile = Profile::Samples(Samples {
                time_s: vec![onset, onset + 0.2, onset + 0.9, onset + 2.0].into(),
                accel_mps2: vec![0.0, peak, peak, 0.0].into(),
            })
        }
        u if u < 0.10 => s.controller = Controller::Report(Default::default()),
        u if u < 0.12 => s.controller = Controller::None,
        u if u < 0.15 => {
            if let Controller::DelayedPd(pd) = &mut s.controller {
                pd.lean_weight = r.u();
                pd.lean_time_constant_s = if r.chance(0.3) { 0.0 } else { r.u() };
            }
        }
        u if u < 0.17 => s.ankle.foot_limits_torque = true,
        _ => {}
    }
    s
}

/// The scalar engine's results, as the `Debug` text of each (which tells −0.0
/// from 0.0 and prints every float to the bit).
fn scalar(scenarios: &[Scenario], stop: StopRule) -> Vec<String> {
    let mut ws = Workspace::default();
    let options = RunOptions {
        record_trajectory: false,
        stop,
    };
    scenarios
        .iter()
        .map(|s| {
            format!(
                "{:?}",
                simulate_with(&mut ws, s, &options, RunHooks::default())
            )
        })
        .collect()
}

/// The lane engine's results in the scenarios' order, each exactly once; checks
/// that at least `covered` of the cases ran in the lanes (none with `Off`).
fn lanes(
    lanes: Lanes,
    width: usize,
    scenarios: &[Scenario],
    stop: StopRule,
    covered: usize,
) -> Vec<String> {
    let mut out = vec![None; scenarios.len()];
    let mut ws = LaneWorkspace::default();
    let in_lanes = simulate_many(lanes, width, &mut ws, scenarios, stop, None, &mut |i, r| {
        assert!(out[i].is_none(), "case {i} reported twice");
        out[i] = Some(format!("{r:?}"));
    });
    if lanes == Lanes::Off {
        assert_eq!(in_lanes, 0);
    } else {
        assert!(
            in_lanes >= covered,
            "{in_lanes} of {} cases in the lanes, {covered} expected",
            scenarios.len()
        );
    }
    out.into_iter()
        .enumerate()
        .map(|(i, r)| r.unwrap_or_else(|| panic!("case {i} never reported")))
        .collect()
}

/// Paths a run of these tests must check, named in this environment variable
/// (`avx512,avx2`, `UPRIGHT_LANES`' names): unset, the tests check the paths
/// the machine has and skip the others silently; set, a machine without one of
/// them fails instead of passing on fewer paths.
const REQUIRE_PATHS_ENV: &str = "UPRIGHT_TEST_REQUIRE_LANES";

/// Every path against the scalar engine, case by case, with the scenario in the
/// failure message; at least `covered` cases must have run in the lanes.
fn check_all(scenarios: &[Scenario], stop: StopRule, covered: usize) -> usize {
    let expected = scalar(scenarios, stop);
    let mut checked = 0;
    let paths = Lanes::paths();
    if let Ok(required) = std::env::var(REQUIRE_PATHS_ENV) {
        for name in required.split(',').map(str::trim).filter(|n| !n.is_empty()) {
            assert!(
                paths.iter().any(|p| p.name() == name),
                "{REQUIRE_PATHS_ENV} requires the {name} path, which this machine lacks \
                 (it has {:?}); fix: run on a machine with it, or leave {name} out",
                paths.iter().map(|p| p.name()).collect::<Vec<_>>()
            );
        }
    }
    for path in paths {
        for width in upright::sim::LANE_WIDTHS {
            let got = lanes(path, width, scenarios, stop, covered);
            for (i, (a, b)) in expected.iter().zip(&got).enumerate() {
                assert_eq!(
                    a, b,
                    "case {i}, {path:?} × {width} lanes, {stop:?}: {:?}",
                    scenarios[i]
                );
            }
            checked += 1;
        }
    }
    checked
}

/// Protects the lane engine's central invariant: for random scenarios (covered
/// and not, valid and not, both stop rules) every instruction-set path this
/// machine has, at every lane count, gives the scalar engine's results to the bit
/// (outcome, foot-off, criterion, direction, every criterion's crossing and usage,
/// the peaks and their times, the end and its reason, and the same errors).
#[test]
fn lanes_equal_the_scalar_engine_to_the_bit() {
    let mut r = Draws(upright::batch::case_rng(20261216, 0));
    let scenarios: Vec<Scenario> = (0..1500).map(|i| random_scenario(&mut r, i)).collect();
    let lost = scalar(&scenarios, StopRule::FootOff)
        .iter()
        .filter(|r| r.contains("LostBalance"))
        .count();
    assert!(
        lost > 300 && lost < 1300,
        "{lost} of 1500 lose balance: both outcomes are exercised"
    );
    for stop in [StopRule::FootOff, StopRule::AllCriteria] {
        let paths = check_all(&scenarios, stop, 900);
        assert!(
            paths >= 2 * upright::sim::LANE_WIDTHS.len(),
            "{paths} paths checked"
        );
    }
}

/// The reference cases and default-population passengers (the figures' and the
/// targets' cases) on every path, to the bit.
#[test]
fn lanes_equal_the_scalar_engine_on_the_reference_and_population_cases() {
    let mut scenarios = vec![
        Scenario::builtin_default(),
        reference::delayed_pd_braking(),
        reference::delayed_pd_balanced(),
        reference::delayed_pd_smooth(),
        reference::calibrated_balanced(),
        reference::clamped_braking(),
        reference::large_oscillation(),
        reference::steady_lean().0,
        reference::free_oscillation().0,
        reference::passive_fall().0,
    ];
    let base = Scenario::builtin_default();
    let population = Population::default();
    scenarios.extend((0..2000).map(|i| population.draw(1, i).scenario(&base)));
    // All but the four with other controllers or profiles run in the lanes.
    for stop in [StopRule::FootOff, StopRule::AllCriteria] {
        check_all(&scenarios, stop, scenarios.len() - 4);
    }
}

/// A raised cancellation flag stops every case before its first step, in the lane
/// engine as in the scalar one (the same `Cancelled` error at t = 0).
#[test]
fn a_raised_flag_cancels_every_case_in_the_lanes() {
    let flag = std::sync::atomic::AtomicBool::new(true);
    let scenarios = vec![Scenario::builtin_default(); 20];
    for path in Lanes::paths() {
        let mut n = 0;
        simulate_many(
            path,
            8,
            &mut LaneWorkspace::default(),
            &scenarios,
            StopRule::FootOff,
            Some(&flag),
            &mut |_, r| {
                assert!(
                    matches!(r, Err(upright::SimulationError::Cancelled { time_s }) if time_s == 0.0),
                    "{r:?}"
                );
                n += 1;
            },
        );
        assert_eq!(n, 20);
    }
}

/// A step as long as the delay (the longest `validate` accepts), with the pulse's
/// corners and the controller's onset on a grid point, just after one (within the
/// merge tolerance, so the step grows past the delay) or between two: the steps
/// whose end reads the delay line at or after their own start, where a
/// breakpoint's right limit can differ from its left one
/// (`Consts::right_limit_is_left`) and the reading depends on the node pushed at
/// the step's end.
fn step_equal_to_delay(r: &mut Draws, i: usize) -> Scenario {
    let mut s = Scenario::builtin_default();
    let dt = [0.005, 0.01, 0.004][i % 3];
    s.time_step_s = dt;
    s.duration_s = 1.5 + r.u();
    let merge = upright::sim::merge_tolerance_s(dt);
    let place = |r: &mut Draws, k: f64| match (r.u() * 3.0) as u32 {
        0 => k * dt,
        1 => k * dt + 0.3 * merge,
        _ => k * dt + 0.5 * dt * r.u(),
    };
    let k = (20.0 + 60.0 * r.u()).floor();
    s.profile = Profile::Trapezoid(Trapezoid {
        onset_s: place(r, k),
        jerk_mps3: 1.0 + 9.0 * r.u(),
        peak_mps2: -(0.3 + 2.0 * r.u()),
        hold_s: 0.3 * r.u(),
    });
    let Controller::DelayedPd(pd) = &mut s.controller else {
        unreachable!("the default is a delayed PD")
    };
    pd.delay_s = dt;
    if r.chance(0.5) {
        pd.accel_gain_nms2_per_rad = 5.0 * r.u();
    }
    if r.chance(0.5) {
        let k = (10.0 + 40.0 * r.u()).floor();
        pd.onset_s = place(r, k);
    }
    if r.chance(0.3) {
        pd.activation = None;
    }
    if r.chance(0.2) {
        s.initial.theta_rad = 0.05 * r.u();
        s.initial.ankle_torque_nm = Some(30.0 * r.u());
    }
    s
}

/// Protects the breakpoint rule of the lanes' quiet steps where it is decided:
/// with the step as long as the delay, a step's end reads the delay line at its
/// own start, and the lanes must leave such breakpoints to the scalar engine (a
/// rule that ignored the delayed reading, or took `≤` for `<`, gives other peaks
/// here: found in review).
#[test]
fn lanes_equal_the_scalar_engine_where_the_step_equals_the_delay() {
    let mut r = Draws(upright::batch::case_rng(20261216, 1));
    let scenarios: Vec<Scenario> = (0..300).map(|i| step_equal_to_delay(&mut r, i)).collect();
    for (i, s) in scenarios.iter().enumerate() {
        s.validate().unwrap_or_else(|e| panic!("case {i}: {e}"));
    }
    for stop in [StopRule::FootOff, StopRule::AllCriteria] {
        check_all(&scenarios, stop, 300);
    }
}

/// Protects the delay line's forgetting under the lanes' window: runs long enough
/// (9,000–11,000 steps, never at rest, the pulse after 40 s) that each delay line
/// drops its oldest nodes several times while its lane reads it.
#[test]
fn lanes_equal_the_scalar_engine_on_runs_that_forget() {
    let mut r = Draws(upright::batch::case_rng(20261216, 2));
    let scenarios: Vec<Scenario> = (0..24)
        .map(|i| {
            let mut s = Scenario::builtin_default();
            s.duration_s = 45.0 + 10.0 * r.u();
            s.initial.theta_rad = 0.01 + 0.02 * r.u();
            s.profile = Profile::Trapezoid(Trapezoid {
                onset_s: 40.0 + 5.0 * r.u(),
                jerk_mps3: 1.0 + 9.0 * r.u(),
                peak_mps2: -(0.3 + 2.0 * r.u()),
                hold_s: 0.5 * r.u(),
            });
            if let Controller::DelayedPd(pd) = &mut s.controller {
                pd.delay_s = if i % 3 == 0 {
                    s.time_step_s
                } else {
                    0.05 + 0.1 * r.u()
                };
            }
            s
        })
        .collect();
    let steps = 45.0 / Scenario::builtin_default().time_step_s;
    assert!(
        steps > 2.0 * upright::sim::FORGET_BATCH as f64,
        "{steps} steps: the delay lines forget"
    );
    check_all(&scenarios, StopRule::AllCriteria, 24);
}

/// Protects Ctrl-C in the lanes: a flag raised while long runs are in the lanes
/// (when the first, short case ends) stops each of them at its next cancellation
/// check, within `CANCEL_CHECK_STEPS` steps, with `Cancelled` (the lanes' grid
/// steps must leave that check to the run).
#[test]
fn a_flag_raised_mid_run_cancels_the_runs_in_the_lanes() {
    let mut short = Scenario::builtin_default();
    short.duration_s = 0.05;
    let mut long = Scenario::builtin_default();
    long.duration_s = 120.0;
    long.profile = Profile::Trapezoid(Trapezoid {
        onset_s: 0.5,
        jerk_mps3: 2.0,
        peak_mps2: -0.3,
        hold_s: 0.5,
    });
    let mut scenarios = vec![short];
    scenarios.extend(std::iter::repeat_n(long, 7));
    let check_s = upright::sim::CANCEL_CHECK_STEPS as f64 * scenarios[0].time_step_s;
    for path in Lanes::paths() {
        let flag = std::sync::atomic::AtomicBool::new(false);
        let mut results = vec![None; scenarios.len()];
        simulate_many(
            path,
            8,
            &mut LaneWorkspace::default(),
            &scenarios,
            StopRule::AllCriteria,
            Some(&flag),
            &mut |i, r| {
                results[i] = Some(r);
                flag.store(true, std::sync::atomic::Ordering::Relaxed);
            },
        );
        assert!(
            matches!(results[0], Some(Ok(_))),
            "{path:?}: {:?}",
            results[0]
        );
        for (i, r) in results.iter().enumerate().skip(1) {
            let Some(Err(upright::SimulationError::Cancelled { time_s })) = r else {
                panic!("{path:?}, case {i}: {r:?}");
            };
            // Raised at 0.05 s (or at t = 0 in the scalar engine, case by case).
            assert!(
                *time_s <= 0.05 + check_s + 1e-9,
                "{path:?}, case {i}: {time_s} s"
            );
        }
    }
}

/// Every path's default lane count is one the engine is compiled for (a batch
/// with another would panic in `simulate_many`).
#[test]
fn every_path_runs_at_a_compiled_lane_count() {
    for lanes in upright::sim::LANES {
        let w = lanes.default_width();
        assert!(upright::sim::LANE_WIDTHS.contains(&w), "{lanes:?}: {w}");
        assert_eq!(upright::batch::Engine::new(lanes).width, w);
    }
}

/// Protects the chunks' per-lane choices where one chunk holds lanes that choose
/// differently, in a fixed batch rather than by chance: swings past 0.25 rad (the
/// long sin/cos polynomial) and past 0.8 rad (the C library) beside small ones,
/// activation dynamics beside none, acceleration feedback beside none, cycling
/// through every lane of every chunk at every lane count.
#[test]
fn lanes_equal_the_scalar_engine_with_mixed_chunks() {
    // The large free oscillation (no criteria, a stiff ankle), with a delayed-PD
    // controller of zero gains so the lanes take it, from 0.3 rad and 0.9 rad.
    let swing = |theta_rad: f64| -> Scenario {
        let mut s = reference::large_oscillation();
        let mut c = reference::delayed_pd_balanced().controller;
        if let Controller::DelayedPd(pd) = &mut c {
            (pd.gain_nm_per_rad, pd.damping_nms_per_rad) = (0.0, 0.0);
        }
        s.controller = c;
        s.profile = Profile::Trapezoid(Trapezoid {
            onset_s: 0.5,
            jerk_mps3: 5.0,
            peak_mps2: -0.5,
            hold_s: 0.5,
        });
        s.initial.theta_rad = theta_rad;
        s
    };
    let kinds = |k: usize| -> Scenario {
        match k % 6 {
            0 => swing(0.3),
            1 => swing(0.9),
            2 => {
                let mut s = reference::delayed_pd_balanced();
                if let Controller::DelayedPd(pd) = &mut s.controller {
                    pd.activation = None;
                }
                s
            }
            3 => {
                let mut s = reference::delayed_pd_balanced();
                if let Controller::DelayedPd(pd) = &mut s.controller {
                    pd.activation = Some(Activation {
                        natural_frequency_radps: 12.0,
                        damping_ratio: 0.7,
                    });
                }
                s
            }
            4 => {
                let mut s = reference::delayed_pd_balanced();
                if let Controller::DelayedPd(pd) = &mut s.controller {
                    pd.accel_gain_nms2_per_rad = 3.0;
                }
                s
            }
            _ => Scenario::builtin_default(),
        }
    };
    let scenarios: Vec<Scenario> = (0..60).map(kinds).collect();
    for stop in [StopRule::FootOff, StopRule::AllCriteria] {
        check_all(&scenarios, stop, 60);
    }
}
