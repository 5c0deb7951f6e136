//! Sizes the user chooses are counted before anything is allocated (`--yes` above
//! 10⁶ cases in every command), and `--threads` is capped.

use crate::{stderr_of, upright};
use std::time::Instant;

fn refused_at_once(args: &[&str], needles: &[&str]) {
    let started = Instant::now();
    let err = stderr_of(upright().args(args), 2);
    assert!(
        started.elapsed().as_secs_f64() < 2.0,
        "{args:?} took too long"
    );
    assert_eq!(
        err.lines().filter(|l| l.starts_with("error:")).count(),
        1,
        "{err}"
    );
    for n in needles {
        assert!(err.contains(n), "{args:?}: {n:?} missing from {err}");
    }
    assert!(
        !err.contains("panicked") && !err.contains("internal error"),
        "{err}"
    );
}

#[test]
fn envelope_jerk_count_at_u64_max_is_refused() {
    refused_at_once(
        &["envelope", "--jerk", "1:2:18446744073709551615"],
        &["--jerk", "18446744073709551615", "--yes"],
    );
}

#[test]
fn envelope_population_sample_is_counted_before_it_is_drawn() {
    refused_at_once(
        &[
            "envelope",
            "--jerk",
            "1:2:2",
            "--population",
            "0.5",
            "--n",
            "1000000000",
        ],
        &["--n", "1000000000", "8000000000 cases", "--yes"],
    );
}

/// With --yes the count is allowed, but a vector that cannot exist is an error,
/// not an allocator panic.
#[test]
fn envelope_jerk_count_too_large_for_memory_is_an_error_even_with_yes() {
    refused_at_once(
        &["envelope", "--jerk", "1:2:18446744073709551615", "--yes"],
        &["--jerk", "do not fit in memory"],
    );
}

#[test]
fn population_n_above_a_million_needs_yes() {
    refused_at_once(
        &["population", "--n", "1000000000"],
        &["--n 1000000000", "--yes"],
    );
}

#[test]
fn too_many_threads_are_refused_with_the_cap() {
    refused_at_once(
        &[
            "sweep",
            "--threads",
            "20000",
            "--vary",
            "profile.peak_mps2=-1:-2:3",
        ],
        &["--threads 20000", "cores", "fix: use --threads"],
    );
    refused_at_once(
        &["population", "--threads", "20000", "--n", "3"],
        &["--threads 20000"],
    );
}

/// A share below 1/n cannot be resolved by the sample: refused, instead of
/// reporting the search cap as safe because one passenger of 500 kept balance.
#[test]
fn envelope_share_below_one_passenger_is_refused() {
    refused_at_once(
        &["envelope", "--jerk", "1:2:2", "--population", "1e-10"],
        &["--population 1e-10", "--n 500", "0.002"],
    );
}

/// A point balanced at the cap says the limit lies above it.
#[test]
fn envelope_point_safe_at_the_cap_warns() {
    let err = stderr_of(
        upright().args(["envelope", "--jerk", "1:1:1", "--max-peak", "0.05"]),
        0,
    );
    assert!(err.contains("warning") && err.contains("cap"), "{err}");
}
