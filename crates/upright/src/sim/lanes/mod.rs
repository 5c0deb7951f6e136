//! The lane engine: many runs stepped side by side, in lock-step by step index.
//!
//! Each lane holds one scalar [`Run`] (its own time, step schedule, breakpoints, delay
//! line, criteria and peaks). Per step, every lane's RK4 step and the model at its end
//! are computed at once by the lane kernel (`kernel::step`, the scalar engine's
//! arithmetic lane by lane, on chunks of lanes in the vector registers of the
//! instruction set chosen at run time, `vector`); then `book::Book::quiet` tells, for
//! all lanes at once, which steps are quiet (nothing to locate, no breakpoint that
//! needs the model's right limit, no fall, not the first step) and does their
//! bookkeeping lane-wise (the criteria's signals, the peaks; the state stays in the
//! lanes, `kernel::Now`), and only the other lanes' runs take their step's end
//! ([`Run::commit`]) and do the scalar bookkeeping ([`Run::after_step`]: crossings,
//! breakpoints, the fall, the quiet start's skip). Grid steps are scheduled lane-wise
//! too (`clock::Clock`); the others by the run. A lane whose run ends takes the next
//! case at once.
//!
//! While a run is in a lane, the lane's copies of its state, held signals and
//! peaks are the authoritative ones; they are written into the run
//! (`Now::store`, `Book::store`) before scalar code reads it, and taken back
//! (`Now::set`, `Book::load`) after scalar code changed it.
//!
//! Results are the scalar engine's to the bit (docs/performance.md, "Batch engine";
//! tested by `tests/lanes.rs` on every instruction set this machine has). Cases the
//! kernel does not cover ([`kernel::covers`]: controllers other than delayed PD, a
//! lean reference, step and sampled profiles, the foot limiting the torque) and
//! invalid scenarios run in the scalar engine, case by case, in the same call.

mod book;
mod clock;
mod kernel;
#[cfg(feature = "bench")]
mod kernel_bench;
mod mask;
#[cfg(test)]
mod shared_tests;
mod vector;
mod window;

use crate::model::scenario::Scenario;
use crate::sim::breakpoints::Breakpoints;
use crate::sim::error::SimulationError;
use crate::sim::history::History;
use crate::sim::outcome::SimulationResult;
use crate::sim::recorder::Rows;
use crate::sim::simulation::{simulate_with, Run, RunHooks, RunOptions, StopRule, Workspace};
use book::Book;
use clock::Clock;
use kernel::{covers, Consts, Lines, Now, Readings};
use mask::mask;
use std::sync::atomic::AtomicBool;
use vector::Chunk;

#[cfg(feature = "bench")]
pub use kernel_bench::kernel_steps;

/// Which instruction set the lane engine runs on, or none.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Lanes {
    /// The widest this machine supports: AVX-512, else AVX2, else the portable
    /// kernel (since session 9 faster than the scalar engine on this machine's
    /// baseline x86-64: docs/performance.md).
    #[default]
    Auto,
    /// The kernel compiled for AVX-512F (x86-64).
    Avx512,
    /// The kernel compiled for AVX2 (x86-64).
    Avx2,
    /// The kernel as plain Rust for the build's baseline instruction set.
    Portable,
    /// No lanes: the scalar engine, case by case.
    Off,
}

/// Every choice, for `UPRIGHT_LANES` and tests.
pub const LANES: [Lanes; 5] = [
    Lanes::Auto,
    Lanes::Avx512,
    Lanes::Avx2,
    Lanes::Portable,
    Lanes::Off,
];

/// The lane counts the engine is compiled for.
pub const LANE_WIDTHS: [usize; 3] = [4, 8, 16];

/// The environment variable that forces a path in the command line tool.
pub const LANES_ENV: &str = "UPRIGHT_LANES";

impl Lanes {
    /// The name `UPRIGHT_LANES` takes.
    pub fn name(self) -> &'static str {
        match self {
            Lanes::Auto => "auto",
            Lanes::Avx512 => "avx512",
            Lanes::Avx2 => "avx2",
            Lanes::Portable => "portable",
            Lanes::Off => "off",
        }
    }

    /// The choice named `name` ([`Lanes::name`]).
    pub fn parse(name: &str) -> Result<Lanes, String> {
        LANES.into_iter().find(|l| l.name() == name).ok_or_else(|| {
            let names: Vec<_> = LANES.iter().map(|l| l.name()).collect();
            format!("{LANES_ENV}={name}: not one of {}", names.join(", "))
        })
    }

    /// The choice in `UPRIGHT_LANES` (`Auto` when unset or empty); an instruction
    /// set this machine lacks is refused.
    pub fn from_env() -> Result<Lanes, String> {
        let lanes = match std::env::var(LANES_ENV) {
            Ok(v) if !v.is_empty() => Lanes::parse(&v)?,
            _ => Lanes::Auto,
        };
        if !lanes.supported() {
            return Err(format!(
                "{LANES_ENV}={}: this machine does not support it; it supports {}",
                lanes.name(),
                Lanes::paths()
                    .iter()
                    .map(|l| l.name())
                    .collect::<Vec<_>>()
                    .join(", ")
            ));
        }
        Ok(lanes)
    }

    /// Whether this machine can run it.
    pub fn supported(self) -> bool {
        match self {
            #[cfg(target_arch = "x86_64")]
            // (The AVX-512 path also runs four-lane chunks in AVX2 registers.)
            Lanes::Avx512 => {
                std::arch::is_x86_feature_detected!("avx512f")
                    && std::arch::is_x86_feature_detected!("avx2")
            }
            #[cfg(target_arch = "x86_64")]
            Lanes::Avx2 => std::arch::is_x86_feature_detected!("avx2"),
            #[cfg(not(target_arch = "x86_64"))]
            Lanes::Avx512 | Lanes::Avx2 => false,
            Lanes::Auto | Lanes::Portable | Lanes::Off => true,
        }
    }

    /// The path `Auto` stands for here; any other choice unchanged (one this
    /// machine lacks becomes `Portable`).
    pub fn resolve(self) -> Lanes {
        match self {
            Lanes::Auto => [Lanes::Avx512, Lanes::Avx2]
                .into_iter()
                .find(|l| l.supported())
                .unwrap_or(Lanes::Portable),
            l if l.supported() => l,
            _ => Lanes::Portable,
        }
    }

    /// The lane count batches use on this path ([`Lanes::resolve`]d first): the
    /// fastest one measured here (docs/performance.md, "Session 9": criterion's
    /// `lanes` bench, 1,024 cases an iteration, in cases/s at 4, 8 and 16 lanes;
    /// hard braking to foot-off and gentle braking over 5 s): AVX-512 16 (123k,
    /// 184k, 226k; 25k, 40k, 54k), AVX2 8 (174k, 178k, 176k; 38k, 40k, 37k),
    /// portable 4 (116k, 99k, 74k; 23k, 22k, 14k; the scalar engine 105k, 20k). With
    /// AVX2's chunks paired (session 12), 8 still beat 16 (4 not measured again).
    /// The results are the same at every count, to the bit.
    pub fn default_width(self) -> usize {
        match self.resolve() {
            Lanes::Avx512 => 16,
            Lanes::Avx2 => 8,
            Lanes::Portable => 4,
            // (No lanes; any count.)
            Lanes::Off | Lanes::Auto => 8,
        }
    }

    /// Every concrete path this machine runs (`Off` included), for tests.
    pub fn paths() -> Vec<Lanes> {
        [Lanes::Avx512, Lanes::Avx2, Lanes::Portable, Lanes::Off]
            .into_iter()
            .filter(|l| l.supported())
            .collect()
    }
}

/// Buffers the lane engine keeps between calls (one per thread).
#[derive(Debug, Default)]
pub struct LaneWorkspace {
    /// For the cases run in the scalar engine.
    scalar: Workspace,
    /// Delay lines and breakpoint lists of finished runs, for the next.
    spare: Vec<(History, Breakpoints)>,
}

/// What one case gives: its result, or its error (also
/// [`SimulationError::Cancelled`] when `cancel` stopped it).
pub type ManyResult = Result<SimulationResult, SimulationError>;

/// Runs every scenario as [`simulate_with`] would with no trajectory, stop rule
/// `stop` and the cancellation flag `cancel`, and hands each result, identical to
/// the bit, to `on_result` with the scenario's index, in the order the runs end
/// (not the scenarios' order). `lanes` chooses the path ([`Lanes::Off`]: the scalar
/// engine), `width` the lane count (one of [`LANE_WIDTHS`]). Returns how many
/// cases ran in the lanes (the rest ran in the scalar engine).
pub fn simulate_many(
    lanes: Lanes,
    width: usize,
    ws: &mut LaneWorkspace,
    scenarios: &[Scenario],
    stop: StopRule,
    cancel: Option<&AtomicBool>,
    on_result: &mut dyn FnMut(usize, ManyResult),
) -> usize {
    let isa = lanes.resolve();
    let args = Args {
        ws,
        scenarios,
        stop,
        cancel,
        on_result,
    };
    match (isa, width) {
        (Lanes::Off, _) => {
            args.scalar_all();
            0
        }
        (_, 4) => dispatch::<4>(isa, args),
        (_, 8) => dispatch::<8>(isa, args),
        (_, 16) => dispatch::<16>(isa, args),
        _ => panic!("lane width {width}: the engine has {LANE_WIDTHS:?}"),
    }
}

/// What [`simulate_many`] passes on to the engine.
struct Args<'a, 'c, 'f> {
    ws: &'a mut LaneWorkspace,
    scenarios: &'a [Scenario],
    stop: StopRule,
    cancel: Option<&'c AtomicBool>,
    on_result: &'f mut dyn FnMut(usize, ManyResult),
}

impl Args<'_, '_, '_> {
    fn options(&self) -> RunOptions {
        RunOptions {
            record_trajectory: false,
            stop: self.stop,
        }
    }

    /// Case `i` in the scalar engine.
    fn scalar(&mut self, i: usize) {
        let hooks = RunHooks {
            cancel: self.cancel,
            rows: None,
        };
        let options = self.options();
        let r = simulate_with(&mut self.ws.scalar, &self.scenarios[i], &options, hooks);
        (self.on_result)(i, r);
    }

    fn scalar_all(mut self) {
        for i in 0..self.scenarios.len() {
            self.scalar(i);
        }
    }
}

fn dispatch<const N: usize>(isa: Lanes, args: Args) -> usize {
    match isa {
        // SAFETY: `resolve` gives these only where `is_x86_feature_detected!` found
        // the instruction set.
        #[cfg(target_arch = "x86_64")]
        Lanes::Avx512 => unsafe { drive_avx512::<N>(args) },
        #[cfg(target_arch = "x86_64")]
        Lanes::Avx2 => unsafe { drive_avx2::<N>(args) },
        _ => drive::<N, vector::L<N>>(args),
    }
}

/// [`drive`] compiled for AVX-512F, on chunks of eight lanes (of four, in AVX2
/// registers, for a lane count that is not a multiple of eight).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
unsafe fn drive_avx512<const N: usize>(args: Args) -> usize {
    if N.is_multiple_of(vector::Z8::LANES) {
        drive::<N, vector::Z8>(args)
    } else {
        drive::<N, vector::Y4>(args)
    }
}

/// [`drive`] compiled for AVX2, on chunks of four lanes (no FMA: the scalar engine
/// has none, and Rust never contracts on its own anyway), taken two at a time
/// ([`vector::Pair`]) where the lane count allows: faster at the default eight
/// lanes (docs/performance.md, "Session 12"). AVX-512's chunks of eight gained
/// nothing from pairing, so they stay single.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn drive_avx2<const N: usize>(args: Args) -> usize {
    if N.is_multiple_of(2 * vector::Y4::LANES) {
        drive::<N, vector::Pair<vector::Y4>>(args)
    } else {
        drive::<N, vector::Y4>(args)
    }
}

/// A lane's delay line is its run's.
impl<const N: usize> Lines for [Option<(usize, Run<'_, '_, '_>)>; N] {
    #[inline(always)]
    fn line(&mut self, l: usize) -> Option<&mut History> {
        self[l].as_mut().map(|(_, run)| &mut run.history)
    }
}

/// The engine: fills the lanes with runs, steps them together, refills a lane as
/// its run ends.
#[inline(always)]
fn drive<const N: usize, V: Chunk>(mut args: Args) -> usize {
    const { assert!(N <= 64, "a lane mask is one u64") };
    let scenarios = args.scenarios;
    let (stop, cancel) = (args.stop, args.cancel);
    let mut runs: [Option<(usize, Run)>; N] = std::array::from_fn(|_| None);
    let mut k = Consts::<N>::default();
    let mut book = Book::<N>::default();
    let mut window = window::Window::<N>::default();
    let mut clock = Clock::<N>::default();
    let mut readings = Readings::<N>::default();
    // The lanes' states at their last step ends, and the buffer the next step's
    // ends go into; swapped after each step.
    let mut buffers = [Now::<N>::default(), Now::<N>::default()];
    let [a, b] = &mut buffers;
    let (mut now, mut next_now) = (a, b);
    let (mut t1, mut at_breakpoint) = ([0.0; N], [false; N]);
    let (mut next, mut in_lanes) = (0, 0);
    // A finished run: its result out, its buffers back, its lane emptied (the
    // run is not moved out: a `Run` is 1.8 kB).
    let done = |args: &mut Args, lane: &mut Option<(usize, Run)>, r: ManyResult| {
        if let Some((i, run)) = lane {
            (args.on_result)(*i, r);
            args.ws.spare.push(run.take_buffers());
        }
        *lane = None;
    };
    loop {
        // Grid steps lane-wise; every other lane's next step from its run. The
        // lanes that hold a run this step are a mask word each (`present`): the
        // grid lanes, lane-wise, and the others as the loop below finds them; it
        // visits only the lanes off the grid (most steps, none or a few).
        let grid = clock.next(&now.t, &mut t1);
        let mut present = [0u64; N];
        let mut off_grid = 0u64;
        for l in 0..N {
            present[l] = mask(grid[l]);
            at_breakpoint[l] &= !grid[l];
            off_grid |= u64::from(!grid[l]) << l;
        }
        // (A lane's clock is on only while it holds a run.)
        debug_assert!((0..N).all(|l| !grid[l] || runs[l].is_some()));
        let mut live = N - off_grid.count_ones() as usize;
        while off_grid != 0 {
            let l = off_grid.trailing_zeros() as usize;
            off_grid &= off_grid - 1;
            loop {
                if runs[l].is_none() {
                    // The next case the lanes cover; the others run here, in the
                    // scalar engine.
                    while next < scenarios.len() {
                        let i = next;
                        next += 1;
                        let s = &scenarios[i];
                        // Invalid and planar scenarios (two tilt angles: their own
                        // loop) run in the scalar engine.
                        if s.validate().is_err() || s.is_planar() {
                            args.scalar(i);
                            continue;
                        }
                        let buffers = args.ws.spare.pop().unwrap_or_default();
                        // (Made in its lane: a `Run` is 1.8 kB, and a local moved
                        // into the lane was two `memcpy`s.)
                        let (_, run) = runs[l].insert((
                            i,
                            Run::new(s, stop, buffers, Rows::new(None, None), cancel, false),
                        ));
                        if !covers(&run.model) {
                            args.ws.spare.push(run.take_buffers());
                            runs[l] = None;
                            args.scalar(i);
                            continue;
                        }
                        k.load(l, &run.model);
                        book.start(l, s, run);
                        window.clear(l);
                        clock.load(l, run);
                        now.set(l, &run.now);
                        in_lanes += 1;
                        break;
                    }
                }
                let Some((_, run)) = &mut runs[l] else {
                    // No case left: the lane idles on a harmless state.
                    now.set_idle(l);
                    clock.off(l);
                    t1[l] = 1.0;
                    break;
                };
                clock.store(l, run);
                match run.next_step_from(now.t[l]) {
                    Ok(Some((t, bp))) => {
                        clock.load(l, run);
                        (t1[l], at_breakpoint[l]) = (t, bp);
                        present[l] = mask(true);
                        live += 1;
                        break;
                    }
                    Ok(None) => {
                        now.store(l, &mut run.now);
                        book.store(l, run);
                        let r = Ok(run.result());
                        done(&mut args, &mut runs[l], r);
                    }
                    Err(e) => done(&mut args, &mut runs[l], Err(e)),
                }
            }
        }
        if live == 0 {
            return in_lanes;
        }
        kernel::step::<V, N>(
            &k,
            &mut runs,
            &present,
            &mut window,
            now,
            &t1,
            next_now,
            &mut readings,
        );
        let end = &*next_now;
        // A breakpoint's right limit that equals the left one needs no scalar
        // step.
        let same = k.right_limit_is_left(&now.t, &t1);
        let mut right_limit = [false; N];
        for l in 0..N {
            right_limit[l] = at_breakpoint[l] & !same[l];
        }
        let quiet = book.quiet(&t1, &right_limit, end);
        // The lanes whose runs went on after scalar code: their states are their
        // runs' (set after the swap below).
        let mut reset = [false; N];
        for l in 0..N {
            let Some((_, run)) = &mut runs[l] else {
                continue;
            };
            if quiet[l] {
                // `book.quiet` did the bookkeeping, the swap below moves the
                // state; only the delay line's node is the run's.
                let node = (t1[l], end.theta[l], end.omega[l], end.obs.alpha[l]);
                run.push_node(now.t[l], node, false);
                clock.quiet(l);
                continue;
            }
            // Scalar code from here: the run's own state and bookkeeping first.
            now.store(l, &mut run.now);
            book.store(l, run);
            clock.store(l, run);
            // (Its next step, if the run goes on, is the run's.)
            clock.off(l);
            let x1 = [end.inner[0][l], end.inner[1][l], end.inner[2][l]];
            let step = run.commit(t1[l], end.theta[l], end.omega[l], x1, end.obs.get(l));
            let r = match run.after_step((t1[l], at_breakpoint[l]), step) {
                Ok(true) => {
                    reset[l] = true;
                    book.load(l, run);
                    clock.load(l, run);
                    continue;
                }
                Ok(false) => Ok(run.result()),
                Err(e) => Err(e),
            };
            done(&mut args, &mut runs[l], r);
        }
        // The quiet lanes' states move to their step ends; the others take their
        // runs' (an emptied lane is set when it is refilled or idles). The
        // references swap, not the buffers.
        std::mem::swap(&mut now, &mut next_now);
        for l in 0..N {
            if let (true, Some((_, run))) = (reset[l], &runs[l]) {
                now.set(l, &run.now);
            }
        }
    }
}
