//! Sizes the user chooses, counted before anything is allocated: more than
//! [`LARGE_SWEEP_CASES`] cases in any command need `--yes` (as `sweep` always
//! did), and `--threads` is capped at [`THREADS_PER_CORE`] × the cores.

use crate::error::{CliError, CliResult};
use upright::batch::LARGE_SWEEP_CASES;

/// `--threads` may ask for at most this many threads per core: more only adds
/// switching (results do not depend on it), and 20 000 threads never finished a
/// 3-case sweep.
pub const THREADS_PER_CORE: usize = 4;

/// Refuses `count` cases above [`LARGE_SWEEP_CASES`] unless `yes`. `what` says
/// where the count comes from, e.g. "the --vary grid has"; `fix` how to shrink it.
pub fn check_count(count: u128, yes: bool, what: &str, fix: &str) -> CliResult {
    if count > LARGE_SWEEP_CASES as u128 && !yes {
        return Err(CliError::Input(format!(
            "{what} {count} cases, more than {LARGE_SWEEP_CASES}\n  fix: add --yes to run them all, or {fix}"
        )));
    }
    Ok(())
}

/// The cores of this machine (1 when unknown).
pub fn cores() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}

/// Refuses `--threads` above [`THREADS_PER_CORE`] × the cores.
pub fn check_threads(threads: Option<u16>) -> CliResult {
    let cores = cores();
    let cap = THREADS_PER_CORE * cores;
    match threads {
        Some(t) if usize::from(t) > cap => Err(CliError::Input(format!(
            "--threads {t}: more than {THREADS_PER_CORE} × the {cores} cores of this machine ({cap})\n  fix: use --threads {cap} or fewer, or leave it out to use every core; results do not depend on it"
        ))),
        _ => Ok(()),
    }
}

/// A vector for `count` values, or an input error when that much memory cannot
/// be reserved (never the allocator's "capacity overflow" panic).
pub fn vec_for<T>(count: u64, what: &str) -> CliResult<Vec<T>> {
    let mut v = Vec::new();
    usize::try_from(count)
        .ok()
        .and_then(|n| v.try_reserve_exact(n).ok())
        .ok_or_else(|| {
            CliError::Input(format!(
                "{what}: {count} values do not fit in memory\n  fix: use fewer values"
            ))
        })?;
    Ok(v)
}
