//! Batches on the lane engine ([`crate::simulate_many`]): the cases of a chunk are
//! cut into blocks of [`BLOCK_CASES`], the blocks run on the rayon pool, each in
//! one thread's lanes, and the results come back in case order. Every case's result
//! is the scalar engine's to the bit, so the output does not depend on the path,
//! the lane count or the number of threads.

use crate::batch::sweep::{case_outcome, each_chunk, CaseError, CaseResult, CASE_OPTIONS};
use crate::model::scenario::Scenario;
use crate::sim::lanes::{simulate_many, LaneWorkspace, Lanes};
use rayon::prelude::*;
use std::sync::atomic::AtomicBool;

/// Which engine a batch runs on: the lane engine's path ([`Lanes::Off`]: the scalar
/// engine) and its lane count.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Engine {
    /// The instruction-set path.
    pub lanes: Lanes,
    /// Lanes per thread, one of [`crate::sim::LANE_WIDTHS`].
    pub width: usize,
}

impl Default for Engine {
    /// The widest path this machine has, at its lane count.
    fn default() -> Self {
        Engine::new(Lanes::Auto)
    }
}

impl Engine {
    /// The scalar engine, case by case.
    pub const SCALAR: Engine = Engine {
        lanes: Lanes::Off,
        // (Unused without lanes.)
        width: 8,
    };

    /// Path `lanes` at its lane count ([`Lanes::default_width`]).
    pub fn new(lanes: Lanes) -> Engine {
        Engine {
            lanes,
            width: lanes.default_width(),
        }
    }
}

/// Cases one thread takes at a time: enough to keep its lanes full (a lane whose
/// case ends takes the next of the block), few enough to share a chunk between the
/// threads evenly.
pub const BLOCK_CASES: u64 = 512;

/// Evaluates cases `0..n` like [`crate::batch::run_chunked_in`], on `engine`:
/// `prepare(i)` gives case `i`'s scenario (or why it has none) and what `finish`
/// needs besides the result; each chunk's cases run in blocks on `pool` (the
/// current pool when `None`), every run connected to `cancel`; `finish(i, c, r)`
/// turns the result into the `T` handed to `sink` in case order (`r` is `None` for
/// a case `cancel` stopped, as [`crate::batch::run_case_with`]). Returns the number
/// of cases handed to `sink`.
#[allow(clippy::too_many_arguments)] // (the same as run_chunked_in, plus three)
pub fn run_chunked_cases<C: Send, T: Send>(
    pool: Option<&rayon::ThreadPool>,
    engine: Engine,
    n: u64,
    chunk: u64,
    cancel: Option<&AtomicBool>,
    prepare: impl Fn(u64) -> (Result<Scenario, CaseError>, C) + Sync + Send,
    finish: impl Fn(u64, C, Option<Result<CaseResult, CaseError>>) -> T + Sync + Send,
    sink: impl FnMut(u64, Vec<T>) -> bool,
) -> u64 {
    run_in_blocks(
        pool,
        engine,
        (n, chunk, BLOCK_CASES),
        cancel,
        prepare,
        finish,
        sink,
    )
}

/// [`run_chunked_cases`] with blocks of `block` cases (at least 1) instead of
/// [`BLOCK_CASES`]: a batch of a few cases (an envelope's round) is spread over
/// the threads in smaller blocks.
pub(crate) fn run_in_blocks<C: Send, T: Send>(
    pool: Option<&rayon::ThreadPool>,
    engine: Engine,
    (n, chunk, block_cases): (u64, u64, u64),
    cancel: Option<&AtomicBool>,
    prepare: impl Fn(u64) -> (Result<Scenario, CaseError>, C) + Sync + Send,
    finish: impl Fn(u64, C, Option<Result<CaseResult, CaseError>>) -> T + Sync + Send,
    sink: impl FnMut(u64, Vec<T>) -> bool,
) -> u64 {
    let block_cases = block_cases.max(1);
    // One block of cases in one thread's lanes, results in case order.
    let block = |ws: &mut LaneWorkspace, (start, end): (u64, u64)| -> Vec<T> {
        let len = (end - start) as usize;
        let (mut scenarios, mut index) = (Vec::with_capacity(len), Vec::with_capacity(len));
        let mut contexts = Vec::with_capacity(len);
        let mut results: Vec<Option<Option<Result<CaseResult, CaseError>>>> = vec![None; len];
        for (k, i) in (start..end).enumerate() {
            let (s, c) = prepare(i);
            contexts.push(c);
            match s {
                Ok(s) => {
                    index.push(k);
                    scenarios.push(s);
                }
                Err(e) => results[k] = Some(Some(Err(e))),
            }
        }
        simulate_many(
            engine.lanes,
            engine.width,
            ws,
            &scenarios,
            CASE_OPTIONS.stop,
            cancel,
            &mut |j, r| results[index[j]] = Some(case_outcome(r)),
        );
        contexts
            .into_iter()
            .zip(results)
            .zip(start..end)
            .map(|((c, r), i)| finish(i, c, r.expect("every case has a result")))
            .collect()
    };
    let work = |start: u64, end: u64| -> Vec<T> {
        let blocks: Vec<(u64, u64)> = (start..end)
            .step_by(block_cases as usize)
            .map(|b| (b, (b + block_cases).min(end)))
            .collect();
        blocks
            .into_par_iter()
            .map_init(LaneWorkspace::default, block)
            .flatten_iter()
            .collect()
    };
    each_chunk(pool, n, chunk, work, sink)
}
