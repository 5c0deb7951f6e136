//! The lane engine against the scalar engine: cases per second, one thread, for
//! every instruction-set path this machine has and each lane count, on the
//! default population's 5 s delayed-PD cases stopped at foot-off, in hard braking
//! (the default: every passenger loses balance ≈ 0.3 s after the pulse starts) and
//! gentle braking (−0.4 m/s²: a third keep balance for the whole 5 s, the others
//! lose it later).
//!
//! Also the batch engine alone on two threads (`lanes_two_threads`) and the lane
//! kernel alone (`lanes_kernel`).
//!
//! Run: `cargo bench -p upright --features bench --bench lanes`. Figures:
//! docs/performance.md, "Lane engine" and "The lane engine today".

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use std::hint::black_box;
use upright::files::load_str;
use upright::sim::LANE_WIDTHS;
use upright::{simulate_many, LaneWorkspace, Lanes, Population, Scenario, StopRule};

const CASES: u64 = 1024;

/// The first `n` default-population passengers in the scenario `profile` sets.
fn cases(profile: &str, n: u64) -> Vec<Scenario> {
    let base = load_str(profile, None, &[]).unwrap().scenario;
    let population = Population::default();
    (0..n)
        .map(|i| population.draw(1, i).scenario(&base))
        .collect()
}

fn lanes(c: &mut Criterion) {
    for (name, profile) in [
        ("bus_brake_2_5_foot_off", ""),
        (
            "gentle_0_4_long_runs",
            "duration_s = 5.0\n[profile]\nkind = \"trapezoid\"\nonset_s = 0.5\n\
             jerk_mps3 = 3.7\npeak_mps2 = -0.4\nhold_s = 2.0\n",
        ),
    ] {
        let scenarios = cases(profile, CASES);
        let mut g = c.benchmark_group(format!("lanes/{name}"));
        g.throughput(Throughput::Elements(CASES));
        for path in Lanes::paths() {
            let widths: &[usize] = if path == Lanes::Off {
                &[1]
            } else {
                &LANE_WIDTHS
            };
            for &width in widths {
                let mut ws = LaneWorkspace::default();
                let id = BenchmarkId::new(path.name(), width);
                g.bench_function(id, |b| {
                    b.iter(|| {
                        let w = width.max(4);
                        simulate_many(
                            path,
                            w,
                            &mut ws,
                            black_box(&scenarios),
                            StopRule::FootOff,
                            None,
                            &mut |_, r| {
                                black_box(r.unwrap());
                            },
                        )
                    })
                });
            }
        }
        g.finish();
    }
}

/// The batch engine alone on two threads (the 600k cases/s target): the
/// default population's hard-braking cases, 8,192 an iteration, in blocks of 512
/// (as `upright population` runs them), on the default path and lane count, with a
/// workspace per rayon split (`map_init`).
fn two_threads(c: &mut Criterion) {
    const TWO_CASES: u64 = 8192;
    let scenarios = cases("", TWO_CASES);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .unwrap();
    let lanes = Lanes::Auto;
    let width = lanes.default_width();
    let mut g = c.benchmark_group("lanes_two_threads/bus_brake_2_5_foot_off");
    g.throughput(Throughput::Elements(TWO_CASES));
    g.bench_function(BenchmarkId::new(lanes.resolve().name(), width), |b| {
        b.iter(|| {
            pool.install(|| {
                use rayon::prelude::*;
                scenarios
                    .par_chunks(512)
                    .map_init(LaneWorkspace::default, |ws, block| {
                        let mut lost = 0u32;
                        simulate_many(
                            lanes,
                            width,
                            ws,
                            black_box(block),
                            StopRule::FootOff,
                            None,
                            &mut |_, r| {
                                lost += u32::from(r.unwrap().outcome.foot_off_s().is_some())
                            },
                        );
                        lost
                    })
                    .sum::<u32>()
            })
        })
    });
    g.finish();
}

/// The lane kernel alone (`upright::sim::kernel_steps`: one step of 16 lanes, the
/// delay line's two readings and RK4, called again on the same state, without the
/// engine's scheduling and bookkeeping around it), per instruction-set path, in
/// lane-steps per second: set against a whole lane-step (`lanes_cases`, "The lane
/// engine today" in docs/performance.md), it shows what the bookkeeping costs.
fn kernel_alone(c: &mut Criterion) {
    // (Many steps a call: the set-up of ≈ 20 µs is then ≈ 0.5 % of it.)
    const STEPS: u64 = 20_000;
    let mut g = c.benchmark_group("lanes_kernel/step_16_lanes");
    g.throughput(Throughput::Elements(STEPS * 16));
    for path in Lanes::paths().into_iter().filter(|&p| p != Lanes::Off) {
        g.bench_function(path.name(), |b| {
            b.iter(|| upright::sim::kernel_steps(path, black_box(STEPS)))
        });
    }
    g.finish();
}

criterion_group!(benches, lanes, two_threads, kernel_alone);
criterion_main!(benches);
