//! The method: classic fixed-step fourth-order Runge–Kutta for the pendulum state
//! (θ, ω) and the controller's internal state (activation, lean filter). Events
//! inside a step are `crate::sim::events`; the step schedule is `crate::sim::simulation`.
//!
//! The input and the delayed state are evaluated at every stage time (holding them
//! over a step would act like half a step of extra delay). The last stage takes the
//! left limit of the input, the first stage (passed in) its right limit, so that a
//! step that ends on a profile jump integrates the input on its own side only.

use crate::model::profile::Side;
use crate::sim::real::Real;

/// The time of RK4's middle stages between `t0` and `t1` (to the bit: the lane
/// engine reads its delay lines there before the step).
#[inline(always)]
pub(crate) fn midpoint<R: Real>(t0: R, t1: R) -> R {
    t0 + R::splat(0.5) * (t1 - t0)
}

/// One RK4 step from `(θ0, ω0)` and the controller's internal state `x0` at `t0` to
/// `t1`, given `(alpha0, dx0)` = (θ̈, ẋ) at `t0⁺`. The last stage is evaluated at
/// exactly `t1` (not `t0 + h`, which can differ from it by an ulp), so a breakpoint
/// at `t1` is sampled from its left side.
///
/// `f(t, side, θ, ω, x)` returns (θ̈, ẋ) for a trial state at a stage time. θ and ω
/// are combined exactly as in a two-state RK4, so a model whose internal state
/// stays at zero gives the same bits as one without it.
#[inline(always)]
pub fn rk4_step<R: Real, const N: usize>(
    t0: R,
    t1: R,
    (theta0, omega0): (R, R),
    x0: [R; N],
    (alpha0, dx0): (R, [R; N]),
    mut f: impl FnMut(R, Side, R, R, &[R; N]) -> (R, [R; N]),
) -> (R, R, [R; N]) {
    let two = R::splat(2.0);
    let h = t1 - t0;
    let half = R::splat(0.5) * h;
    let tm = midpoint(t0, t1);
    // (A function and loops, not a closure and `std::array::from_fn`: on lanes
    // they were not inlined, so they ran outside the lanes' `#[target_feature]`
    // function, with copies.)
    #[inline(always)]
    fn along<R: Real, const N: usize>(x0: &[R; N], dx: &[R; N], s: R) -> [R; N] {
        let mut x = *x0;
        for i in 0..N {
            x[i] = x0[i] + s * dx[i];
        }
        x
    }
    let (k1t, k1w, k1x) = (omega0, alpha0, dx0);
    let (k2t, k2w, k2x) = {
        let (th, om) = (theta0 + half * k1t, omega0 + half * k1w);
        let (a, dx) = f(tm, Side::Right, th, om, &along(&x0, &k1x, half));
        (om, a, dx)
    };
    let (k3t, k3w, k3x) = {
        let (th, om) = (theta0 + half * k2t, omega0 + half * k2w);
        let (a, dx) = f(tm, Side::Right, th, om, &along(&x0, &k2x, half));
        (om, a, dx)
    };
    let (k4t, k4w, k4x) = {
        let (th, om) = (theta0 + h * k3t, omega0 + h * k3w);
        let (a, dx) = f(t1, Side::Left, th, om, &along(&x0, &k3x, h));
        (om, a, dx)
    };
    let sixth = h / R::splat(6.0);
    let mut x1 = x0;
    for i in 0..N {
        x1[i] = x0[i] + sixth * (k1x[i] + two * k2x[i] + two * k3x[i] + k4x[i]);
    }
    (
        theta0 + sixth * (k1t + two * k2t + two * k3t + k4t),
        omega0 + sixth * (k1w + two * k2w + two * k3w + k4w),
        x1,
    )
}
