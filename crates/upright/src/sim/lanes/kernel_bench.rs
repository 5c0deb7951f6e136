//! The lane kernel alone, for the benchmark `lanes_kernel` (benches/lanes.rs): one
//! step of 16 lanes of the built-in default scenario (`kernel::step`: the delay
//! line's two readings and RK4 with its four model evaluations), called again and
//! again on the same state, without the engine around it (no clock, no quiet test,
//! no peaks, no node push, no scalar bookkeeping). Every reading hits its window
//! after the first one, as most readings do in a run (in a run a lane's window is
//! refilled by the scalar search about every third step: that is not in here, but in
//! the engine around the kernel). What it costs against a
//! whole lane-step (`lanes_cases`) is what the bookkeeping around the kernel costs
//! (docs/performance.md, "The lane engine today").

use crate::model::scenario::Scenario;
use crate::sim::equations::Model;
use crate::sim::history::{History, Node};
use crate::sim::lanes::kernel::{self, Consts, Lines, Now, Readings};
use crate::sim::lanes::mask::mask;
use crate::sim::lanes::vector::{Chunk, L};
#[cfg(target_arch = "x86_64")]
use crate::sim::lanes::vector::{Pair, Y4, Z8};
use crate::sim::lanes::window::Window;
use crate::sim::lanes::Lanes;

/// The lanes of the benchmark.
const N: usize = 16;

/// One delay line per lane.
struct Histories(Vec<History>);

impl Lines for Histories {
    fn line(&mut self, l: usize) -> Option<&mut History> {
        self.0.get_mut(l)
    }
}

/// `steps` calls of `kernel::step` on 16 lanes on `lanes`' path (resolved:
/// [`Lanes::Off`] runs the portable kernel), after a set-up of about 20 µs (the
/// scenario, the delay lines, the first call's search). Every call's results are
/// handed to `black_box`, so none of its work can be dropped.
#[doc(hidden)]
pub fn kernel_steps(lanes: Lanes, steps: u64) {
    match lanes.resolve() {
        // SAFETY: `resolve` gives `Avx512` only where AVX-512F was detected.
        #[cfg(target_arch = "x86_64")]
        Lanes::Avx512 => unsafe { avx512(steps) },
        // SAFETY: `resolve` gives `Avx2` only where AVX2 was detected.
        #[cfg(target_arch = "x86_64")]
        Lanes::Avx2 => unsafe { avx2(steps) },
        _ => run::<L<N>>(steps),
    }
}

/// [`run`] compiled for AVX-512F, on `Z8` chunks (as `drive_avx512` runs 16 lanes).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
unsafe fn avx512(steps: u64) {
    run::<Z8>(steps)
}

/// [`run`] compiled for AVX2, on `Pair<Y4>` chunks (as `drive_avx2` runs 16 lanes).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn avx2(steps: u64) {
    run::<Pair<Y4>>(steps)
}

/// The benchmark on chunks `V`: the lanes set up, then `steps` kernel steps.
#[inline(always)]
fn run<V: Chunk>(steps: u64) {
    let scenario = Scenario::builtin_default();
    let model = Model::new(&scenario);
    debug_assert!(kernel::covers(&model), "the lanes cover the default model");
    let h = scenario.time_step_s;
    let mut k = Consts::<N>::default();
    let mut lines = Histories(Vec::new());
    let mut now = Now::<N>::default();
    // One second on the grid, past the profile's onset and the controller's
    // delay: every lane reads its delay line between two nodes.
    let t = 200.0 * h;
    for l in 0..N {
        k.load(l, &model);
        let mut line = History::default();
        for i in 0..=200 {
            let ti = i as f64 * h;
            // (Without the cached 1/h, as the lane engine pushes.)
            line.push_with(
                Node {
                    t: ti,
                    theta: 0.01 * ti,
                    omega: 0.01,
                    alpha_left: 0.0,
                    alpha_right: 0.0,
                    inv_h: 0.0,
                },
                false,
            );
        }
        lines.0.push(line);
        now.t[l] = t;
        now.theta[l] = 0.01 * t;
        now.omega[l] = 0.01;
    }
    let t1 = [t + h; N];
    let present = [mask(true); N];
    let mut window = Window::<N>::default();
    let mut readings = Readings::<N>::default();
    let mut end = Now::<N>::default();
    for _ in 0..steps {
        kernel::step::<V, N>(
            &k,
            &mut lines,
            &present,
            &mut window,
            std::hint::black_box(&now),
            &t1,
            &mut end,
            &mut readings,
        );
        // (Every lane's results are used: with only two of them read, the
        // compiler kept only those lanes' arithmetic.)
        std::hint::black_box((&mut end, &mut readings));
    }
}
