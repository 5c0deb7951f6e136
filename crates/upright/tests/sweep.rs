//! Sweeps, populations and the envelope: grid values, case order, determinism
//! across thread counts, RNG stream independence, bisection accuracy.

use upright::batch::{
    grid_value, parse_range, run_chunked, run_chunked_in, run_rows, Axis, CaseResult, Engine, Sweep,
};
use upright::files::{load_str, LoadedScenario};
use upright::{simulate, Profile, RunOptions, StopRule};

fn base() -> LoadedScenario {
    // The quiet-stance model: this grid must hold both outcomes.
    load_str("[model]\nname = \"quiet-stance\"\n", None, &[]).unwrap()
}

fn pool(threads: usize) -> rayon::ThreadPool {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap()
}

#[test]
fn grid_values_hit_both_ends_exactly() {
    for &(a, b, n) in &[
        (-1.0, -3.0, 21u64),
        (0.1, 0.7, 7),
        (0.08, 0.15, 1000),
        (1e-3, 0.3, 3),
    ] {
        assert_eq!(grid_value(a, b, n, 0), a);
        assert_eq!(grid_value(a, b, n, n - 1), b);
        for i in 1..n - 1 {
            let v = grid_value(a, b, n, i);
            let expected = a + i as f64 * (b - a) / (n - 1) as f64;
            assert_eq!(v, expected, "value {i} is computed from i, not accumulated");
        }
    }
    let axis = Axis::parse("profile.peak_mps2=-1:-3:21").unwrap();
    assert_eq!(axis.values.len(), 21);
    assert_eq!(axis.values[20].as_float(), Some(-3.0));
    assert_eq!(axis.values[10].as_float(), Some(-2.0));
    assert_eq!(
        parse_range("0:1:1"),
        Err("COUNT 1 with START 0 ≠ END 1: one value cannot span a range".into())
    );
}

#[test]
fn list_values_are_read_like_set_values() {
    let a = Axis::parse("passenger.facing=forward,backward").unwrap();
    assert_eq!(a.values.len(), 2);
    assert_eq!(a.values[1].as_str(), Some("backward"));
    let a = Axis::parse("controller.delay_s=0.08,0.1,0.15").unwrap();
    assert_eq!(a.values[2].as_float(), Some(0.15));
    let a = Axis::parse(r#"criteria.use=["cop"],["cop","angle"]"#).unwrap();
    assert_eq!(a.values.len(), 2);
    assert!(a.values[1].is_array());
}

#[test]
fn bad_vary_expressions_name_the_fix() {
    let e = Axis::parse("profile.peak_mps=-1:-3:5").unwrap_err();
    assert!(
        e.to_string().contains("did you mean `profile.peak_mps2`"),
        "{e}"
    );
    for bad in [
        "profile.peak_mps2",
        "profile.peak_mps2=",
        "profile.peak_mps2=1:2:x",
        "profile.peak_mps2=1:2:0",
        "profile=1,2",
    ] {
        let e = Axis::parse(bad).unwrap_err().to_string();
        assert!(e.contains("--vary") && e.contains("fix"), "{bad}: {e}");
    }
    // A value the scenario cannot take is refused before anything runs.
    let axes = vec![Axis::parse("passenger.mass_kg=70,-5").unwrap()];
    let e = Sweep::new(&base(), None, axes).unwrap_err().to_string();
    assert!(e.contains("passenger.mass_kg") && e.contains("-5"), "{e}");
    // A key the scenario's controller kind does not take.
    let axes = vec![Axis::parse("controller.horizon_s=0.1,0.2").unwrap()];
    let e = Sweep::new(&base(), None, axes).unwrap_err().to_string();
    assert!(e.contains("controller.horizon_s"), "{e}");
}

#[test]
fn cases_are_numbered_first_axis_slowest() {
    let axes = vec![
        Axis::parse("profile.peak_mps2=-1:-3:3").unwrap(),
        Axis::parse("passenger.facing=forward,backward").unwrap(),
    ];
    let s = Sweep::new(&base(), None, axes).unwrap();
    assert_eq!(s.len(), 6);
    assert_eq!(s.indices(0), vec![0, 0]);
    assert_eq!(s.indices(1), vec![0, 1]);
    assert_eq!(s.indices(2), vec![1, 0]);
    assert_eq!(s.indices(5), vec![2, 1]);
    let sc = s.scenario(3).unwrap();
    let Profile::Trapezoid(t) = &sc.profile else {
        panic!("the preset is expanded to a trapezoid")
    };
    assert_eq!(t.peak_mps2, -2.0);
    assert_eq!(sc.passenger.facing, upright::Facing::Backward);
}

/// The fast path sets exactly what the resolver would, defaults re-derived.
#[test]
fn fast_path_matches_the_resolver() {
    let sets = [
        vec!["profile.peak_mps2=-0.5:-3:4", "profile.jerk_mps3=1,20"],
        vec!["profile.hold_s=0,1,5", "profile.onset_s=0,0.3"],
        vec![
            "controller.delay_s=0.003,0.1,0.2",
            "controller.gain_nm_per_rad=900,1200",
        ],
        vec![
            "controller.damping_nms_per_rad=300,500",
            "controller.onset_s=0,0.2",
        ],
        vec![
            "ankle.passive_stiffness_nm_per_rad=40,95",
            "ankle.passive_damping_nms_per_rad=11,69",
        ],
        vec![
            "ankle.max_torque_nm=100,200",
            "ankle.toe_m=0.15,0.2",
            "ankle.heel_m=0.04,0.06",
        ],
        vec![
            "criteria.forward_limit_deg=5,10",
            "criteria.backward_limit_deg=4,8",
        ],
        vec![
            "duration_s=3,6",
            "time_step_s=0.001,0.005",
            "passenger.facing=forward,backward",
        ],
        vec!["initial.theta_rad=0,0.01", "initial.omega_radps=0,-0.05"],
    ];
    for keys in sets {
        let axes = keys.iter().map(|k| Axis::parse(k).unwrap()).collect();
        let s = Sweep::new(&base(), None, axes).unwrap();
        assert!(s.uses_fast_path(), "{keys:?}");
        for i in 0..s.len() {
            assert_eq!(
                s.scenario(i).unwrap(),
                s.scenario_via_table(i).unwrap(),
                "{keys:?} case {i}"
            );
        }
    }
    // Passenger size rescales the default ankle and controller: resolver only.
    let s = Sweep::new(
        &base(),
        None,
        vec![Axis::parse("passenger.mass_kg=60,90").unwrap()],
    )
    .unwrap();
    assert!(!s.uses_fast_path());
    let (a, b) = (s.scenario(0).unwrap(), s.scenario(1).unwrap());
    assert!(a.ankle.passive_stiffness_nm_per_rad < b.ankle.passive_stiffness_nm_per_rad);
}

fn grid() -> Sweep {
    let axes = vec![
        Axis::parse("profile.peak_mps2=-0.5:-3:6").unwrap(),
        Axis::parse("controller.delay_s=0.08,0.12,0.16").unwrap(),
        Axis::parse("passenger.mass_kg=60,90").unwrap(),
    ];
    Sweep::new(&base(), None, axes).unwrap()
}

fn run_all(s: &Sweep, threads: usize, chunk: u64) -> Vec<(u64, Result<CaseResult, String>)> {
    let mut rows = Vec::new();
    pool(threads).install(|| {
        run_chunked(
            s.len(),
            chunk,
            |ws, i| (i, s.evaluate(ws, i)),
            |_, mut out| {
                rows.append(&mut out);
                true
            },
        )
    });
    rows
}

#[test]
fn rows_come_in_case_order_and_match_a_direct_simulation() {
    let s = grid();
    let rows = run_all(&s, 2, 5);
    assert_eq!(rows.len() as u64, s.len());
    for (k, (i, r)) in rows.iter().enumerate() {
        assert_eq!(*i, k as u64);
        let direct = simulate(
            &s.scenario_via_table(*i).unwrap(),
            &RunOptions {
                record_trajectory: false,
                stop: StopRule::FootOff,
            },
        )
        .unwrap();
        assert_eq!(r.as_ref().unwrap(), &CaseResult::of(&direct));
    }
    assert!(rows
        .iter()
        .any(|(_, r)| r.as_ref().unwrap().foot_off_s().is_some()));
    assert!(rows
        .iter()
        .any(|(_, r)| r.as_ref().unwrap().foot_off_s().is_none()));
}

#[test]
fn results_are_bit_identical_across_thread_counts_and_chunks() {
    let s = grid();
    let one = run_all(&s, 1, 1000);
    let two = run_all(&s, 2, 7);
    assert_eq!(one.len(), two.len());
    for ((i, a), (j, b)) in one.iter().zip(&two) {
        assert_eq!(i, j);
        let (a, b) = (a.as_ref().unwrap(), b.as_ref().unwrap());
        assert_eq!(
            a.foot_off_s().map(f64::to_bits),
            b.foot_off_s().map(f64::to_bits)
        );
        assert_eq!(
            a.peaks.theta_rad.max.value.to_bits(),
            b.peaks.theta_rad.max.value.to_bits()
        );
        assert_eq!(a, b);
    }
}

#[test]
fn stopping_after_a_chunk_keeps_a_prefix() {
    let s = grid();
    let mut seen = Vec::new();
    let done = pool(2).install(|| {
        run_chunked(
            s.len(),
            4,
            |_, i| i,
            |start, out| {
                assert_eq!(start, seen.len() as u64);
                seen.extend(out);
                seen.len() < 8
            },
        )
    });
    assert_eq!(done, 8);
    assert_eq!(seen, (0..8).collect::<Vec<u64>>());
}

/// From outside the pool the chunks run ahead of the sink: still in case order,
/// a stop still leaves a prefix (the chunks started ahead are dropped), and a
/// panic in a case reaches the caller instead of leaving it waiting.
#[test]
fn chunks_run_ahead_in_order_and_stop_on_a_prefix() {
    let p = pool(2);
    for chunk in [1, 3, 64] {
        let mut seen = Vec::new();
        let done = run_chunked_in(
            Some(&p),
            200,
            chunk,
            |_, i| i,
            |start, out| {
                assert_eq!(start, seen.len() as u64);
                seen.extend(out);
                true
            },
        );
        assert_eq!(done, 200);
        assert_eq!(seen, (0..200).collect::<Vec<u64>>());
        let mut seen = Vec::new();
        let done = run_chunked_in(
            Some(&p),
            200,
            chunk,
            |_, i| i,
            |_, out| {
                seen.extend(out);
                seen.len() < 10
            },
        );
        let expected = 10u64.div_ceil(chunk) * chunk;
        assert_eq!(done, expected);
        assert_eq!(seen, (0..expected).collect::<Vec<u64>>());
    }
    let panicked = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        run_chunked_in(
            Some(&p),
            100,
            10,
            |_, i| {
                assert!(i != 57, "case 57");
                i
            },
            |_, _| true,
        )
    }));
    assert!(panicked.is_err());
}

/// The chunks run ahead of a slow sink, but not without bound: when the sink
/// takes the chunk from `start`, no case at or past
/// `start + (2 × CHUNKS_AHEAD + 1) × chunk` has started (memory stays flat however
/// slow the writing); and they do run ahead (a sink that waits finds later cases
/// done).
#[test]
fn chunks_run_ahead_of_a_slow_sink_within_the_bound() {
    use std::sync::atomic::{AtomicU64, Ordering};
    let p = pool(2);
    let chunk = 4u64;
    let furthest = AtomicU64::new(0);
    let mut ahead_seen = 0u64;
    let done = run_chunked_in(
        Some(&p),
        400,
        chunk,
        |_, i| {
            furthest.fetch_max(i, Ordering::SeqCst);
            i
        },
        |start, out| {
            std::thread::sleep(std::time::Duration::from_millis(2));
            let f = furthest.load(Ordering::SeqCst);
            let bound = start + (2 * upright::batch::CHUNKS_AHEAD + 1) * chunk;
            assert!(f < bound, "case {f} started before the sink took {start}");
            ahead_seen = ahead_seen.max(f.saturating_sub(start + chunk - 1));
            assert_eq!(out, (start..start + chunk).collect::<Vec<u64>>());
            true
        },
    );
    assert_eq!(done, 400);
    assert!(
        ahead_seen >= chunk,
        "the pool never ran ahead ({ahead_seen})"
    );
}

/// `run_rows` gives each case's row from the same result as the case-by-case
/// runner, in case order, a block at a time; a row declined stops the batch there.
#[test]
fn rows_are_the_cases_results_in_order_and_stop_where_declined() {
    let s = grid();
    let n = s.len();
    let expected: Vec<String> = run_all(&s, 1, 1000)
        .into_iter()
        .map(|(i, r)| format!("{i}:{r:?}\n"))
        .collect();
    let p = pool(2);
    for engine in [Engine::default(), Engine::SCALAR] {
        for (chunk, stop_at) in [(1000, None), (7, None), (7, Some(23u64)), (1000, Some(0))] {
            let mut text = String::new();
            let mut values = Vec::new();
            let mut blocks = 0;
            let done = run_rows(
                Some(&p),
                engine,
                n,
                chunk,
                None,
                |i, out| (s.scenario(i).map(|s| out.push(s)), i),
                |i, c, r, line| {
                    assert_eq!(i, c);
                    if Some(i) == stop_at {
                        return None;
                    }
                    line.push_str(&format!("{i}:{r:?}\n"));
                    Some(i)
                },
                |b| {
                    assert_eq!(b.start, values.len() as u64);
                    let mut from = 0;
                    for &(end, v) in &b.rows {
                        assert_eq!(&b.text[from..end], expected[v as usize]);
                        from = end;
                    }
                    assert_eq!(from, b.text.len());
                    text.push_str(&b.text);
                    values.extend(b.rows.drain(..).map(|(_, v)| v));
                    blocks += 1;
                    true
                },
            );
            let kept = stop_at.unwrap_or(n);
            assert_eq!(values, (0..kept).collect::<Vec<u64>>());
            assert_eq!(text, expected[..kept as usize].concat());
            assert!(done >= kept && done <= n, "{done}");
            assert!(blocks >= 1);
        }
    }
}

#[test]
fn peer_case_file_is_read_in_column_order() {
    let dir = std::env::temp_dir().join(format!("upright-peer-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("cases.csv");
    let header = upright::files::PEER_COLUMNS.join(",");
    std::fs::write(
        &path,
        format!("{header}\n77.3,1.0079,6.5,-1,76.4,48.9,200.0,0.2132,0.0533,1100.0,527.0,0.1,0.5,9.3,-2.5,2.0,5.0,0.001,10.0,8.0\n"),
    )
    .unwrap();
    let cases = upright::files::read_peer_cases(&path).unwrap();
    std::fs::remove_dir_all(&dir).ok();
    assert_eq!(cases.len(), 1);
    let c = &cases[0];
    c.validate().unwrap();
    assert_eq!(c.passenger.facing, upright::Facing::Backward);
    assert_eq!(c.passenger.inertia_com_kgm2, 6.5);
    assert_eq!(c.time_step_s, 0.001);
    let Profile::Trapezoid(t) = &c.profile else {
        panic!()
    };
    assert_eq!(
        (t.onset_s, t.jerk_mps3, t.peak_mps2, t.hold_s),
        (0.5, 9.3, -2.5, 2.0)
    );
    assert!((c.criteria.forward_limit_rad - 10f64.to_radians()).abs() < 1e-15);
}

mod population {
    use super::*;
    use upright::batch::run_case;
    use upright::batch::{bisect, EnvelopeSpec, Motion, Subjects, PEAK_TOLERANCE_MPS2};
    use upright::batch::{case_rng, wilson, Population, Summary, Z_95};
    use upright::{Facing, Workspace};

    #[test]
    fn a_passenger_depends_only_on_seed_and_index() {
        let p = Population::default();
        let a = p.draw(7, 12345);
        // Drawing others first, or in another order, changes nothing.
        for i in (0..100).rev() {
            p.draw(7, i);
        }
        assert_eq!(p.draw(7, 12345), a);
        assert_ne!(p.draw(7, 12346), a);
        assert_ne!(p.draw(8, 12345), a);
    }

    #[test]
    fn case_streams_are_independent() {
        use rand::RngExt;
        // Neighbouring streams share no words, and their uniforms are uncorrelated.
        let n = 4000;
        let draw = |i: u64| -> Vec<f64> {
            let mut r = case_rng(1, i);
            (0..n).map(|_| r.random::<f64>()).collect()
        };
        let (a, b) = (draw(0), draw(1));
        assert!(a.iter().zip(&b).all(|(x, y)| x != y));
        let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
        let (ma, mb) = (mean(&a), mean(&b));
        let cov: f64 = a
            .iter()
            .zip(&b)
            .map(|(x, y)| (x - ma) * (y - mb))
            .sum::<f64>()
            / n as f64;
        let corr = cov / (1.0 / 12.0);
        assert!(corr.abs() < 4.0 / (n as f64).sqrt(), "correlation {corr}");
        assert!((ma - 0.5).abs() < 0.02);
        // The first words of 1000 streams are all different.
        let mut firsts: Vec<u64> = (0..1000)
            .map(|i| {
                use rand::Rng;
                case_rng(3, i).next_u64()
            })
            .collect();
        firsts.sort();
        firsts.dedup();
        assert_eq!(firsts.len(), 1000);
    }

    #[test]
    fn defaults_have_the_documented_medians() {
        let p = Population::default();
        let mut men: Vec<f64> = (0..4000)
            .map(|i| p.draw(1, i))
            .filter(|x| p.groups[x.group].name == "male-20-49")
            .map(|x| x.stature_m)
            .collect();
        men.sort_by(f64::total_cmp);
        let median = men[men.len() / 2];
        assert!((median - 1.753).abs() < 0.01, "{median}");
        let backward = (0..4000)
            .filter(|&i| p.draw(1, i).facing == Facing::Backward)
            .count();
        assert!((1800..2200).contains(&backward), "{backward}");
    }

    #[test]
    fn population_table_is_read_and_checked() {
        let text = r#"
[population]
facing_backward_share = 0
delay_s = { dist = "uniform", min = 0.1, max = 0.2 }
[population.groups."female-60+"]
share = 1
"#;
        let loaded = load_str(text, None, &[]).unwrap();
        let p = upright::files::population_of_scenario(&loaded.table, &loaded.model).unwrap();
        assert_eq!(p.groups.len(), 1);
        assert_eq!(p.groups[0].name, "female-60+");
        for i in 0..200 {
            let x = p.draw(2, i);
            assert_eq!(x.facing, Facing::Forward);
            assert!((0.1..=0.2).contains(&x.delay_s));
        }
        // Loading the file refuses a bad [population] table (whatever the command).
        let e = load_str("[population]\ndelay = 0.1\n", None, &[])
            .unwrap_err()
            .to_string();
        assert!(e.contains("did you mean `delay_s`"), "{e}");
        let e = load_str(
            "[population]\ndelay_s = { dist = \"normall\", mean = 1, sd = 1 }\n",
            None,
            &[],
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("did you mean \"normal\""), "{e}");
        let mut p = Population::default();
        let e = p.select(&["female-60".into()]).unwrap_err().to_string();
        assert!(e.contains("female-60+"), "{e}");
    }

    #[test]
    fn wilson_interval_and_summary() {
        let (lo, hi) = wilson(50, 100, Z_95);
        assert!(
            (lo - 0.4038).abs() < 1e-3 && (hi - 0.5962).abs() < 1e-3,
            "{lo} {hi}"
        );
        let (lo, hi) = wilson(0, 10, Z_95);
        assert_eq!(lo, 0.0);
        assert!((hi - 0.2775).abs() < 1e-3);
        let mut s = Summary::new(vec!["a".into(), "b".into()]);
        for i in 0..100 {
            s.add(0, Some(Some(1.0 + i as f64 * 0.01)));
        }
        s.add(1, Some(None));
        let lines = s.lines();
        assert_eq!(lines.len(), 3);
        assert_eq!(lines[0].lost, 100);
        let q50 = lines[0].foot_off_quantiles_s[2].unwrap();
        assert!((q50 - 1.49).abs() < 2e-4, "{q50}");
        assert_eq!(lines[2].n, 101);
    }

    fn spec() -> EnvelopeSpec {
        let mut table = base().table;
        upright::batch::expand_profile_preset(&mut table);
        EnvelopeSpec {
            base: upright::files::resolve_table(&table, None)
                .unwrap()
                .scenario,
            rederive_duration: true,
            jerks: vec![2.0],
            max_peak_mps2: 6.0,
            channel: upright::model::Channel::Longitudinal,
        }
    }

    /// A lateral envelope pushes the floor sideways only: its pulses are planar,
    /// with the longitudinal channel at zero, and pushing to the left facing
    /// forward is the mirror of pushing to the right facing backward (eq. P1 with
    /// ψ = 180°: a_l = −a_y), so the two curves agree to the bit.
    #[test]
    fn a_lateral_envelope_is_planar_and_mirror_symmetric() {
        use upright::batch::{bisect, Motion, Subjects};
        use upright::model::{Channel, Facing};
        let mut spec = spec();
        spec.channel = Channel::Lateral;
        let pulse = upright::batch::pulse_scenario(&spec, &spec.base, 2.0, 1.0, Facing::Forward);
        assert!(pulse.is_planar());
        assert_eq!(
            pulse.profile.accel_mps2(1.0, upright::model::Side::Left),
            0.0
        );
        let left = bisect(&spec, &Subjects::One, 2.0, Motion::ToLeft, Facing::Forward);
        let right = bisect(
            &spec,
            &Subjects::One,
            2.0,
            Motion::ToRight,
            Facing::Backward,
        );
        assert_eq!(left.max_peak_mps2.to_bits(), right.max_peak_mps2.to_bits());
        assert!(left.max_peak_mps2 > 0.0 && left.max_peak_mps2 < 6.0);
    }

    /// When balance is lost even without a pulse (a passenger started tilted 0.3 rad),
    /// the point says "unsafe from 0" instead of calling a peak of 0 safe.
    #[test]
    fn a_loss_without_any_pulse_is_unsafe_from_zero() {
        let mut spec = spec();
        spec.base.initial.theta_rad = 0.3;
        let p = bisect(&spec, &Subjects::One, 2.0, Motion::Braking, Facing::Forward);
        assert_eq!(
            (p.max_peak_mps2, p.unsafe_peak_mps2),
            (0.0, Some(0.0)),
            "{p:?}"
        );
        assert_eq!(p.share_balanced, 0.0);
        assert!(p.error.is_none());
    }

    /// The bisection's answer holds when simulated directly, and 0.01 m/s² more fails.
    #[test]
    fn bisection_is_accurate_to_a_hundredth() {
        let spec = spec();
        let mut ws = Workspace::default();
        for (motion, facing) in [
            (Motion::Braking, Facing::Forward),
            (Motion::Acceleration, Facing::Backward),
            (Motion::Braking, Facing::Backward),
        ] {
            let p = bisect(&spec, &Subjects::One, 2.0, motion, facing);
            let hi = p.unsafe_peak_mps2.expect("fails below 6 m/s²");
            assert!(hi - p.max_peak_mps2 <= PEAK_TOLERANCE_MPS2);
            let sign = if motion == Motion::Braking { -1.0 } else { 1.0 };
            let mut at = |peak: f64| {
                let s = upright::batch::pulse_scenario(&spec, &spec.base, 2.0, sign * peak, facing);
                run_case(&mut ws, &s).unwrap().foot_off_s()
            };
            assert_eq!(at(p.max_peak_mps2), None, "{p:?}");
            assert!(at(p.max_peak_mps2 + PEAK_TOLERANCE_MPS2).is_some(), "{p:?}");
            assert!(p.max_peak_mps2 > 0.1);
        }
    }

    /// The envelope runs every point's bisection steps side by side on the lane
    /// engine (one round of runs per step); each point is the one its own
    /// bisection finds on the scalar engine (`bisect`), field for field: the
    /// longitudinal and the lateral envelope, one passenger and a population
    /// sample, a point found at the cap, one unsafe from 0 and one with an error.
    #[test]
    fn the_envelope_side_by_side_is_each_point_s_own_bisection() {
        use upright::batch::{envelope, facings};
        use upright::model::Channel;
        let mut specs = Vec::new();
        let mut long = spec();
        long.jerks = vec![0.5, 2.0, 8.0];
        specs.push(("longitudinal", long.clone()));
        let mut low_cap = long.clone();
        low_cap.max_peak_mps2 = 0.05; // every point holds at the cap
        specs.push(("at the cap", low_cap));
        let mut tilted = long.clone();
        tilted.base.initial.theta_rad = 0.3; // unsafe from 0
        specs.push(("tilted", tilted));
        let mut bad = long.clone();
        bad.base.passenger.mass_kg = f64::NAN; // every case an error
        specs.push(("invalid", bad));
        let mut lat = spec();
        lat.channel = Channel::Lateral;
        lat.jerks = vec![1.0, 4.0];
        specs.push(("lateral", lat));
        for (what, spec) in &specs {
            for subjects in [
                Subjects::One,
                Subjects::sample(&Population::default(), 3, 12, 0.75),
                // No one to keep balanced: every point holds at the cap, share 0.
                Subjects::sample(&Population::default(), 3, 0, 0.75),
            ] {
                let side_by_side = envelope(spec, &subjects);
                let mut own = Vec::new();
                for &j in &spec.jerks {
                    for m in Motion::of(spec.channel) {
                        for f in facings(spec.channel) {
                            own.push(bisect(spec, &subjects, j, m, f));
                        }
                    }
                }
                assert_eq!(side_by_side.len(), own.len());
                for (a, b) in side_by_side.iter().zip(&own) {
                    // Debug text: every float to the bit, NaN shares included.
                    assert_eq!(format!("{a:?}"), format!("{b:?}"), "{what}");
                }
                let nobody =
                    matches!(&subjects, Subjects::Sample { people, .. } if people.is_empty());
                if *what == "invalid" && !nobody {
                    assert!(own.iter().all(|p| p.error.is_some()), "{own:?}");
                }
            }
        }
    }

    #[test]
    fn population_envelope_keeps_the_share() {
        let spec = spec();
        let subjects = Subjects::sample(&Population::default(), 1, 40, 0.9);
        let p = bisect(&spec, &subjects, 2.0, Motion::Braking, Facing::Forward);
        assert!(p.share_balanced >= 0.9, "{p:?}");
        let one = bisect(&spec, &Subjects::One, 2.0, Motion::Braking, Facing::Forward);
        assert!(p.max_peak_mps2 > 0.0 && one.max_peak_mps2 > 0.0);
        // Same answer on one thread and two.
        let q = pool(1).install(|| bisect(&spec, &subjects, 2.0, Motion::Braking, Facing::Forward));
        assert_eq!(p, q);
    }
}

/// A sweep case is one passenger: the `[population]` keys, which only `upright
/// population` reads, are refused by `--vary` rather than giving identical rows.
#[test]
fn population_keys_are_not_sweep_keys() {
    for text in [
        "population.mass_kg=60,90",
        "population.facing_backward_share=0,1",
    ] {
        let e = upright::batch::Axis::parse(text).unwrap_err();
        assert!(
            e.to_string()
                .contains("not a scenario key that takes a value"),
            "{e}"
        );
    }
}
