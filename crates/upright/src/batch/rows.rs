//! Batches whose every case becomes a line of text (the CSV rows of `upright sweep`
//! and `upright population`), formatted on the thread that ran the case, straight
//! into a buffer per block of cases. The buffers, and each block's scenarios and
//! lane workspace, are pooled: after the first few blocks a batch allocates
//! nothing per case or per block. Rows come back in case order, a block at a
//! time, while the pool runs ahead ([`crate::batch::sweep`]'s `each_chunk`).

use crate::batch::lanes::{Engine, BLOCK_CASES};
use crate::batch::sweep::{case_outcome, each_chunk, CaseError, CaseResult, CASE_OPTIONS};
use crate::model::scenario::Scenario;
use crate::sim::lanes::{simulate_many, LaneWorkspace};
use rayon::prelude::*;
use std::sync::atomic::AtomicBool;
use std::sync::Mutex;

/// The rows of one block of consecutive cases.
#[derive(Debug)]
pub struct RowBlock<T> {
    /// The block's first case.
    pub start: u64,
    /// The rows' text, one after another.
    pub text: String,
    /// Per row, in case order: where its text ends in `text`, and its value.
    pub rows: Vec<(usize, T)>,
    /// A case of the block was stopped (its run cancelled, or `row` declined it):
    /// `rows` are the cases before it, and no later block has any.
    pub stopped: bool,
}

/// A few buffers handed from block to block (a lock taken twice per block).
struct Pool<B>(Mutex<Vec<B>>);

impl<B> Pool<B> {
    fn new() -> Self {
        Pool(Mutex::new(Vec::new()))
    }

    fn take(&self) -> Option<B> {
        self.0.lock().unwrap_or_else(|e| e.into_inner()).pop()
    }

    fn put(&self, b: B) {
        self.0.lock().unwrap_or_else(|e| e.into_inner()).push(b);
    }
}

/// What one block needs besides its rows, kept between blocks.
struct BlockWork<C> {
    lanes: LaneWorkspace,
    scenarios: Vec<Scenario>,
    index: Vec<usize>,
    contexts: Vec<C>,
    results: Vec<Option<Option<Result<CaseResult, CaseError>>>>,
}

impl<C> Default for BlockWork<C> {
    fn default() -> Self {
        BlockWork {
            lanes: LaneWorkspace::default(),
            scenarios: Vec::new(),
            index: Vec::new(),
            contexts: Vec::new(),
            results: Vec::new(),
        }
    }
}

/// Room reserved per row in a new block buffer (a population row is ≈ 360 bytes).
const ROW_BYTES: usize = 384;

/// Evaluates cases `0..n` on `engine` like [`crate::batch::run_chunked_cases`],
/// each case's result turned into a line of text where it ran: `prepare(i, out)`
/// pushes case `i`'s scenario onto `out` and returns `Ok`, or pushes nothing and
/// returns why it has none (else it panics), and with either what `row` needs.
/// (The scenario is pushed, not returned: a returned `Scenario` was copied four
/// times on its way into the block.) `row(i, c, r, text)` appends case `i`'s line
/// to `text` and returns the value handed on with it, or `None` to stop there (it
/// must then append nothing). A case that `cancel` stopped stops its block too.
/// `sink` gets the blocks ([`BLOCK_CASES`] cases each) in case order on the
/// calling thread and returns `false` to stop; a block
/// with [`RowBlock::stopped`] is the last it gets. Chunks of `chunk` cases run on
/// `pool` (the current pool when `None`), the next ones while `sink` takes one.
/// Returns the number of cases whose blocks were handed on.
#[allow(clippy::too_many_arguments)] // (as run_chunked_cases)
pub fn run_rows<C: Send, T: Send>(
    pool: Option<&rayon::ThreadPool>,
    engine: Engine,
    n: u64,
    chunk: u64,
    cancel: Option<&AtomicBool>,
    prepare: impl Fn(u64, &mut Vec<Scenario>) -> (Result<(), CaseError>, C) + Sync + Send,
    row: impl Fn(u64, C, Result<CaseResult, CaseError>, &mut String) -> Option<T> + Sync + Send,
    mut sink: impl FnMut(&mut RowBlock<T>) -> bool,
) -> u64 {
    let works: Pool<BlockWork<C>> = Pool::new();
    let texts: Pool<(String, Vec<(usize, T)>)> = Pool::new();
    let block = |(start, end): (u64, u64)| -> RowBlock<T> {
        let len = (end - start) as usize;
        let mut w = works.take().unwrap_or_default();
        w.results.clear();
        w.results.resize(len, None);
        for (k, i) in (start..end).enumerate() {
            let before = w.scenarios.len();
            let (s, c) = prepare(i, &mut w.scenarios);
            w.contexts.push(c);
            let after = w.scenarios.len();
            match s {
                Ok(()) => {
                    assert_eq!(after, before + 1, "case {i}: prepare pushes one scenario");
                    w.index.push(k);
                }
                Err(e) => {
                    assert_eq!(after, before, "case {i}: prepare pushes no scenario on Err");
                    w.results[k] = Some(Some(Err(e)));
                }
            }
        }
        let BlockWork {
            lanes,
            scenarios,
            index,
            contexts,
            results,
        } = &mut w;
        simulate_many(
            engine.lanes,
            engine.width,
            lanes,
            scenarios,
            CASE_OPTIONS.stop,
            cancel,
            &mut |j, r| results[index[j]] = Some(case_outcome(r)),
        );
        let (mut text, mut rows) = texts.take().unwrap_or_else(|| {
            (
                String::with_capacity(len * ROW_BYTES),
                Vec::with_capacity(len),
            )
        });
        let mut stopped = false;
        for ((c, r), i) in contexts.drain(..).zip(results.drain(..)).zip(start..end) {
            let Some(r) = r.expect("every case has a result") else {
                stopped = true;
                break;
            };
            let before = text.len();
            match row(i, c, r, &mut text) {
                Some(v) => rows.push((text.len(), v)),
                None => {
                    text.truncate(before);
                    stopped = true;
                    break;
                }
            }
        }
        contexts.clear();
        results.clear();
        scenarios.clear();
        index.clear();
        works.put(w);
        RowBlock {
            start,
            text,
            rows,
            stopped,
        }
    };
    let work = |start: u64, end: u64| -> Vec<RowBlock<T>> {
        let blocks: Vec<(u64, u64)> = (start..end)
            .step_by(BLOCK_CASES as usize)
            .map(|b| (b, (b + BLOCK_CASES).min(end)))
            .collect();
        blocks.into_par_iter().map(block).collect()
    };
    each_chunk(pool, n, chunk, work, |_, blocks| {
        let mut go_on = true;
        for mut b in blocks {
            if go_on {
                go_on = sink(&mut b) && !b.stopped;
            }
            let (mut text, mut rows) = (b.text, b.rows);
            text.clear();
            rows.clear();
            texts.put((text, rows));
        }
        go_on
    })
}
