//! The lane kernel alone, for the benchmark `lanes_kernel` (benches/lanes.rs): one
//! step of 16 lanes of the built-in default scenario ([`kernel::step`]: the delay
//! line's two readings and RK4 with its four model evaluations), called again and
//! again on the same state, without the engine around it (no clock, no quiet test,
//! no peaks, no node push, no scalar bookkeeping). Every reading hits its window
//! after the first call, as most readings do in a run. What it costs against a
//! whole lane-step (`lanes_cases`) is what the bookkeeping around the kernel costs
//! (docs/performance.md, "The lane engine today").

use crate::model::scenario::Scenario;
use crate::sim::equations::Model;
use crate::sim::history::{History, Node};
use crate::sim::lanes::kernel::{self, Consts, Lines, Now, Readings};
use crate::sim::lanes::mask::mask;
use crate::sim::lanes::vector::{Chunk, L};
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

/// `steps` calls of [`kernel::step`] on 16 lanes on `lanes`' path (resolved:
/// [`Lanes::Off`] runs the portable kernel). Returns a sum of the results, so that
/// the work cannot be dropped.
#[doc(hidden)]
pub fn kernel_steps(lanes: Lanes, steps: u64) -> f64 {
    match lanes.resolve() {
        // SAFETY: `resolve` gives these only where the instruction set was found.
        #[cfg(target_arch = "x86_64")]
        Lanes::Avx512 => unsafe { avx512(steps) },
        #[cfg(target_arch = "x86_64")]
        Lanes::Avx2 => unsafe { avx2(steps) },
        _ => run::<L<N>>(steps),
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
unsafe fn avx512(steps: u64) -> f64 {
    run::<crate::sim::lanes::vector::Z8>(steps)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn avx2(steps: u64) -> f64 {
    run::<crate::sim::lanes::vector::Pair<crate::sim::lanes::vector::Y4>>(steps)
}

#[inline(always)]
fn run<V: Chunk>(steps: u64) -> f64 {
    let scenario = Scenario::builtin_default();
    let model = Model::new(&scenario);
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
            line.push(Node {
                t: ti,
                theta: 0.01 * ti,
                omega: 0.01,
                alpha_left: 0.0,
                alpha_right: 0.0,
                inv_h: 0.0,
            });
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
    let mut sum = 0.0;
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
        sum += end.theta[0] + end.theta[N - 1];
    }
    sum
}
