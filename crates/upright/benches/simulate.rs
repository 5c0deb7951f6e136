//! Benchmarks on the shared reference cases (`upright::reference`), so every
//! figure measured here is for a case whose answer the tests check.
//!
//! Run: `cargo bench -p upright --features bench --bench simulate`. Figures: docs/performance.md.

use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;
use upright::{reference, simulate_in, RunOptions, StopRule, Workspace};

fn one_case(c: &mut Criterion) {
    let balanced = reference::delayed_pd_balanced();
    let braking = reference::delayed_pd_braking();
    let calibrated = reference::calibrated_balanced();
    let mut ws = Workspace::default();
    let quiet = RunOptions {
        record_trajectory: false,
        stop: StopRule::AllCriteria,
    };
    c.bench_function("delayed_pd_5s_balanced_default_step", |b| {
        b.iter(|| simulate_in(&mut ws, black_box(&balanced), &quiet).unwrap())
    });
    let recorded = RunOptions {
        record_trajectory: true,
        stop: StopRule::AllCriteria,
    };
    c.bench_function("delayed_pd_5s_balanced_with_trajectory", |b| {
        b.iter(|| simulate_in(&mut ws, black_box(&balanced), &recorded).unwrap())
    });
    let first = RunOptions {
        record_trajectory: false,
        stop: StopRule::FootOff,
    };
    c.bench_function("delayed_pd_braking_stop_at_foot_off", |b| {
        b.iter(|| simulate_in(&mut ws, black_box(&braking), &first).unwrap())
    });
    c.bench_function("calibrated_5s_balanced_default_step", |b| {
        b.iter(|| simulate_in(&mut ws, black_box(&calibrated), &quiet).unwrap())
    });
}

criterion_group!(benches, one_case);
criterion_main!(benches);
