//! Sweep throughput: cases per second of 5 s delayed-PD cases, stopped at foot-off,
//! no trajectory — the work of `upright sweep` / `population` / `envelope`.
//!
//! Run: `cargo bench -p upright --features bench --bench sweep`. Figures: docs/performance.md,
//! section "Sweeps and populations".

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use std::hint::black_box;
use upright::batch::{run_case, Axis, Sweep};
use upright::files::{load_str, resolve_table};
use upright::{Population, Workspace};

const CASES: u64 = 256;

fn sweep_cases(c: &mut Criterion) {
    let loaded = load_str("", None, &[]).unwrap();
    let axes = vec![
        Axis::parse("profile.peak_mps2=-0.5:-3:16").unwrap(),
        Axis::parse("controller.delay_s=0.08:0.15:16").unwrap(),
    ];
    let sweep = Sweep::new(&loaded, None, axes).unwrap();
    assert!(sweep.uses_fast_path());
    let mut g = c.benchmark_group("sweep");
    g.throughput(Throughput::Elements(CASES));
    let mut ws = Workspace::default();
    g.bench_function("grid_fast_path_256_cases", |b| {
        b.iter(|| {
            for i in 0..CASES {
                black_box(sweep.evaluate(&mut ws, black_box(i)).unwrap());
            }
        })
    });
    g.bench_function("grid_via_toml_resolver_256_cases", |b| {
        b.iter(|| {
            for i in 0..CASES {
                let s = sweep.scenario_via_table(black_box(i)).unwrap();
                black_box(run_case(&mut ws, &s).unwrap());
            }
        })
    });
    g.bench_function("toml_resolve_only_256_cases", |b| {
        b.iter(|| {
            for _ in 0..CASES {
                black_box(resolve_table(black_box(&loaded.table), None).unwrap());
            }
        })
    });
    g.finish();
}

/// Population-style cases: default population, 5 s delayed-PD runs stopped at
/// foot-off, in hard braking (most lose balance early) and normal braking (most
/// keep it for the whole run).
fn population_cases(c: &mut Criterion) {
    let population = Population::default();
    let mut g = c.benchmark_group("population");
    g.throughput(Throughput::Elements(CASES));
    for (name, text) in [
        ("bus_brake_2_5_256_cases", ""),
        (
            "bus_brake_1_0_256_cases",
            "[profile]\nkind = \"preset\"\nname = \"bus-brake-1.0\"\n",
        ),
    ] {
        let base = load_str(text, None, &[]).unwrap().scenario;
        let mut ws = Workspace::default();
        g.bench_function(name, |b| {
            b.iter(|| {
                for i in 0..CASES {
                    let s = population.draw(1, black_box(i)).scenario(&base);
                    black_box(run_case(&mut ws, &s).unwrap());
                }
            })
        });
    }
    g.finish();
}

criterion_group!(benches, sweep_cases, population_cases);
criterion_main!(benches);
