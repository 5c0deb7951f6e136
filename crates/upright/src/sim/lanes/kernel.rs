//! The lane kernel: one RK4 step of N runs at once, each lane with its own time,
//! step length and constants, the arithmetic of every lane exactly the scalar
//! engine's (the same shared functions, called lane by lane in loops the compiler
//! vectorises; no FMA, selects instead of min/max). What is not arithmetic stays
//! scalar per lane: the delay-line lookups (once per distinct stage time, see
//! [`Delayed`]) and the C library's sin/cos beyond the polynomials' range.

use crate::model::controller::{clamp, pd_command_nm, Activation, Controller, Inner};
use crate::model::profile::{trapezoid_mps2, CompiledProfile, Side};
use crate::sim::dynamics::{
    angular_acceleration_radps2, sin_cos_long, sin_cos_short, vertical_force_n, xcom_m, Body,
    POLY_SHORT_MAX_RAD, POLY_SIN_COS_MAX_RAD,
};
use crate::sim::equations::{Model, Observation};
use crate::sim::history::{interpolate, History, Node, Reading};
use crate::sim::integrator::{rk4_step, Real};
use crate::sim::lanes::window::{Segments, Window};
use crate::sim::simulation::{flush, State};
use std::ops::{Add, Div, Mul, Sub};

/// N numbers, one per lane; every operation is the `f64` one, lane by lane.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct L<const N: usize>(pub [f64; N]);

macro_rules! lane_op {
    ($tr:ident, $f:ident, $op:tt) => {
        impl<const N: usize> $tr for L<N> {
            type Output = L<N>;
            #[inline(always)]
            fn $f(self, o: L<N>) -> L<N> {
                let mut r = [0.0; N];
                for l in 0..N {
                    r[l] = self.0[l] $op o.0[l];
                }
                L(r)
            }
        }
    };
}
lane_op!(Add, add, +);
lane_op!(Sub, sub, -);
lane_op!(Mul, mul, *);
lane_op!(Div, div, /);

impl<const N: usize> Real for L<N> {
    #[inline(always)]
    fn splat(v: f64) -> L<N> {
        L([v; N])
    }
}

/// The constants of the runs in the lanes, one array per quantity: what
/// [`Model::torques`] reads, for the shape the lanes cover ([`covers`]).
#[derive(Debug, Clone)]
pub struct Consts<const N: usize> {
    mass: [f64; N],
    com_height: [f64; N],
    inertia: [f64; N],
    mgl: [f64; N],
    ml: [f64; N],
    inv_w0: [f64; N],
    damping: [f64; N],
    stiffness: [f64; N],
    gain: [f64; N],
    growth: [f64; N],
    pd_damping: [f64; N],
    delay: [f64; N],
    accel_gain: [f64; N],
    onset: [f64; N],
    hold: [f64; N],
    activation: [bool; N],
    act_frequency: [f64; N],
    act_damping: [f64; N],
    plantar: [f64; N],
    dorsi: [f64; N],
    facing: [f64; N],
    /// The trapezoid's four corners, one array per corner.
    corners: [[f64; N]; 4],
    slope: [f64; N],
    peak: [f64; N],
}

impl<const N: usize> Default for Consts<N> {
    fn default() -> Self {
        Consts {
            mass: [1.0; N],
            com_height: [1.0; N],
            inertia: [1.0; N],
            mgl: [1.0; N],
            ml: [1.0; N],
            inv_w0: [1.0; N],
            damping: [0.0; N],
            stiffness: [0.0; N],
            gain: [0.0; N],
            growth: [0.0; N],
            pd_damping: [0.0; N],
            delay: [0.0; N],
            accel_gain: [0.0; N],
            onset: [f64::INFINITY; N],
            hold: [0.0; N],
            activation: [false; N],
            act_frequency: [0.0; N],
            act_damping: [0.0; N],
            plantar: [f64::INFINITY; N],
            dorsi: [f64::INFINITY; N],
            facing: [1.0; N],
            corners: [[0.0; N]; 4],
            slope: [0.0; N],
            peak: [0.0; N],
        }
    }
}

/// Whether the lane kernel covers a (validated) scenario's model: a delayed-PD
/// controller without a lean reference (activation dynamics, gain growth and
/// acceleration feedback are covered), a trapezoid profile (presets included), the
/// flat foot not limiting the torque. Criteria, stop rules, facings and initial
/// states are all covered (they are the scalar bookkeeping's).
pub fn covers(model: &Model) -> bool {
    let pd = match model.controller {
        Controller::DelayedPd(pd) => pd,
        _ => return false,
    };
    pd.lean_weight == 0.0
        && !model.foot_limits_torque
        && matches!(model.plant.profile, CompiledProfile::Trapezoid { .. })
}

impl<const N: usize> Consts<N> {
    /// Lane `l` gets the constants of `model`, which [`covers`] must accept.
    pub fn load(&mut self, l: usize, model: &Model) {
        let Controller::DelayedPd(pd) = model.controller else {
            unreachable!("covers() checked the controller")
        };
        let CompiledProfile::Trapezoid {
            corners,
            slope,
            peak,
        } = model.plant.profile
        else {
            unreachable!("covers() checked the profile")
        };
        let (b, p) = (&model.body, &model.plant);
        self.mass[l] = b.mass_kg;
        self.com_height[l] = b.com_height_m;
        self.inertia[l] = b.inertia_kgm2;
        self.mgl[l] = b.mgl_nm;
        self.ml[l] = b.ml_kgm;
        self.inv_w0[l] = b.inv_w0_s;
        self.damping[l] = model.damping;
        self.stiffness[l] = p.passive_stiffness_nm_per_rad;
        self.gain[l] = pd.gain_nm_per_rad;
        self.growth[l] = pd.gain_growth_per_rad;
        self.pd_damping[l] = pd.damping_nms_per_rad;
        self.delay[l] = pd.delay_s;
        self.accel_gain[l] = pd.accel_gain_nms2_per_rad;
        self.onset[l] = p.onset_s;
        self.hold[l] = p.hold_nm;
        self.activation[l] = pd.activation.is_some();
        let act = pd.activation.unwrap_or(Activation {
            natural_frequency_radps: 0.0,
            damping_ratio: 0.0,
        });
        self.act_frequency[l] = act.natural_frequency_radps;
        self.act_damping[l] = act.damping_ratio;
        self.plantar[l] = p.max_plantar_nm;
        self.dorsi[l] = p.max_dorsi_nm;
        self.facing[l] = p.facing_sign;
        for (c, &v) in self.corners.iter_mut().zip(&corners) {
            c[l] = v;
        }
        self.slope[l] = slope;
        self.peak[l] = peak;
    }

    /// The lanes whose model at a step's end `t1`, from `t0`, is the same from
    /// the right as from the left, to the bit, for the shape the lanes cover: the
    /// trapezoid does not depend on the side, nor does the delay line's reading at
    /// `t1 − d` (θ, ω, and θ̈ for acceleration feedback) when it lies strictly
    /// before the step's start (the delay line's last node; the scalar engine's
    /// `Model::observe` from the right reads it after the step's node is pushed,
    /// which changes only readings at or after `t0`: at `t0` itself θ̈ is the
    /// node's left value before the push and its right value after, hence `<`,
    /// not `≤`), so only the controller's onset does (`Plant::on`: from the right
    /// at the onset itself). At such a breakpoint `Run::after_step` would redo the
    /// quiet step's bookkeeping on the same values (the signals held again, the
    /// peaks widened by the same values, `alpha_right` set to the value it has,
    /// the fall tested on the same model; `Watch::restart_at` also fires a NaN
    /// signal, which `Watch::step` does not, but a quiet step has none: `Book::quiet`
    /// requires finite demand, ground force and XCoM, and the limits are finite or
    /// an infinite strength, whose signal is −∞), so the step may be quiet. Every
    /// breakpoint of a trapezoid asks for its right limit (its corners are listed
    /// as jumps), so this is what makes its breakpoint steps quiet.
    #[inline(always)]
    pub fn right_limit_is_left(&self, t0: &[f64; N], t1: &[f64; N]) -> [bool; N] {
        let mut same = [false; N];
        for l in 0..N {
            // (With no delay the trial state is read, and `t1 − 0 < t0` fails.)
            let reads_before = t1[l] - self.delay[l] < t0[l];
            same[l] = reads_before & (t1[l] != self.onset[l]);
        }
        same
    }

    #[inline(always)]
    fn body(&self, l: usize) -> Body {
        Body {
            mass_kg: self.mass[l],
            com_height_m: self.com_height[l],
            inertia_kgm2: self.inertia[l],
            mgl_nm: self.mgl[l],
            ml_kgm: self.ml[l],
            inv_w0_s: self.inv_w0[l],
        }
    }
}

/// A lane's delay line, or `None` for an empty lane (it reads nothing).
pub type Lines<'h, const N: usize> = [Option<&'h mut History>; N];

/// What the delay line gives every lane at one stage time and side: whether the
/// controller is on, and the delayed (θ, ω) and θ̈ it reads (what
/// `DelayedPd::active_torque` reads, when it reads it); and the vehicle's
/// acceleration at that time. It depends on the time and
/// side only, not on the trial state, so the two stages at the step's middle share
/// one, and so do the last stage and the step end's model (both at `t1`, left).
#[derive(Debug, Clone, Copy)]
struct Delayed<const N: usize> {
    /// The time it was read at, and the side.
    t: L<N>,
    right: bool,
    /// t > onset (or at it from the right).
    on: [bool; N],
    /// Whether (θ, ω) are read from the delay line (else the trial state's own).
    read: [bool; N],
    theta: [f64; N],
    omega: [f64; N],
    /// The delayed θ̈ (acceleration feedback), 0 when not read.
    alpha: [f64; N],
    /// The vehicle's acceleration there (it depends on the time only), and in
    /// the body's frame \[m/s²\].
    accel: [f64; N],
    accel_body: [f64; N],
}

impl<const N: usize> Delayed<N> {
    /// Whether `self` was read at `t` (every lane's time to the bit) on `side`.
    #[inline(always)]
    fn at(&self, t: L<N>, right: bool) -> bool {
        let mut same = self.right == right;
        for l in 0..N {
            same &= self.t.0[l].to_bits() == t.0[l].to_bits();
        }
        same
    }
}

/// The delay line's readings of every lane at (t, side) into `out` (the segment
/// search in scalar code, the Hermite interpolation lane-wise). (In place: a
/// returned `Delayed` was a libc `memcpy` per stage time.)
#[inline(always)]
fn read_delayed<const N: usize>(
    k: &Consts<N>,
    lines: &mut Lines<N>,
    window: &mut Window<N>,
    t: L<N>,
    right: bool,
    out: &mut Delayed<N>,
) {
    let Delayed {
        on,
        read,
        theta: dth,
        omega: dom,
        alpha: dalpha,
        accel,
        accel_body,
        ..
    } = out;
    let (mut tq, mut present) = ([0.0; N], [false; N]);
    for l in 0..N {
        (dth[l], dom[l], dalpha[l]) = (0.0, 0.0, 0.0);
        let (t, onset, d) = (t.0[l], k.onset[l], k.delay[l]);
        on[l] = t > onset || (t == onset && right);
        // (An empty lane reads nothing.)
        present[l] = lines[l].is_some();
        read[l] = on[l] & (d > 0.0) & present[l];
        tq[l] = t - d;
    }
    // The segment of each lane's query: in its window (most), else found by the
    // scalar search, which refills the window. (A lane that reads a held node
    // keeps `between` false.)
    let (hit, mut seg) = window.find(&tq);
    let mut between = [false; N];
    // The lanes that need the scalar delay line (a window's miss, the delayed
    // θ̈), one bit each: most steps none, so no loop over every lane's `Option`.
    const { assert!(N <= 64, "a lane mask is one u64") };
    let mut scalar = 0u64;
    for l in 0..N {
        between[l] = read[l] & hit[l];
        let alpha = on[l] & (k.accel_gain[l] != 0.0) & present[l];
        scalar |= u64::from((read[l] & !hit[l]) | alpha) << l;
    }
    while scalar != 0 {
        let l = scalar.trailing_zeros() as usize;
        scalar &= scalar - 1;
        let Some(h) = lines[l].as_deref_mut() else {
            continue;
        };
        if read[l] & !hit[l] {
            match h.reading_ahead(tq[l]) {
                (Reading::Held(a, b), _) => (dth[l], dom[l]) = (a, b),
                (Reading::Between(a, b), ahead) => {
                    between[l] = true;
                    (seg.a_t[l], seg.a_theta[l], seg.a_omega[l]) = (a.t, a.theta, a.omega);
                    (seg.a_alpha[l], seg.a_inv_h[l]) = (a.alpha_right, a.inv_h);
                    (seg.b_t[l], seg.b_theta[l], seg.b_omega[l]) = (b.t, b.theta, b.omega);
                    seg.b_alpha[l] = b.alpha_left;
                    window.fill(l, ahead);
                }
            }
        }
        if on[l] & (k.accel_gain[l] != 0.0) {
            dalpha[l] = h.alpha_at(t.0[l] - k.delay[l]);
        }
    }
    let Segments {
        a_t,
        a_theta,
        a_omega,
        a_alpha,
        a_inv_h,
        b_t,
        b_theta,
        b_omega,
        b_alpha,
    } = seg;
    // `History::at`'s interpolation, lane-wise.
    for l in 0..N {
        let a = Node {
            t: a_t[l],
            theta: a_theta[l],
            omega: a_omega[l],
            alpha_left: 0.0,
            alpha_right: a_alpha[l],
            inv_h: a_inv_h[l],
        };
        let b = Node {
            t: b_t[l],
            theta: b_theta[l],
            omega: b_omega[l],
            alpha_left: b_alpha[l],
            alpha_right: 0.0,
            inv_h: 0.0,
        };
        let (a, b) = interpolate(&a, &b, tq[l]);
        if between[l] {
            (dth[l], dom[l]) = (a, b);
        }
    }
    // `Model::torques`' input, once per time.
    for l in 0..N {
        let c = &k.corners;
        let corners = [c[0][l], c[1][l], c[2][l], c[3][l]];
        accel[l] = trapezoid_mps2(corners, k.slope[l], k.peak[l], t.0[l]);
        accel_body[l] = k.facing[l] * accel[l];
    }
    (out.t, out.right) = (t, right);
}

/// The model of every lane at (t, side) in state (θ, ω, x), with the delay line's
/// readings `delayed` there ([`read_delayed`]): [`Model::torques`] lane by lane,
/// with `full` also the ground force and the XCoM ([`Model::observe`]).
#[inline(always)]
fn model_at<const N: usize>(
    k: &Consts<N>,
    delayed: &Delayed<N>,
    (th, om): (L<N>, L<N>),
    x: &[L<N>; 3],
    full: bool,
) -> Obs<N> {
    // sin/cos: the polynomials lane-wise (the long one only when a lane needs
    // it: mostly none does), the C library for a lane beyond them.
    let (mut s, mut c) = ([0.0; N], [0.0; N]);
    let (mut long, mut libm) = (false, false);
    for l in 0..N {
        let v = th.0[l];
        (s[l], c[l]) = sin_cos_short(v);
        // (`!(<)`: a NaN takes the long branch, as in `dynamics::sin_cos`.)
        #[allow(clippy::neg_cmp_op_on_partial_ord)]
        let needs_long = !(v.abs() < POLY_SHORT_MAX_RAD);
        long |= needs_long;
        libm |= v.abs() >= POLY_SIN_COS_MAX_RAD;
    }
    if long {
        for l in 0..N {
            let v = th.0[l];
            let long = sin_cos_long(v);
            (s[l], c[l]) = if v.abs() < POLY_SHORT_MAX_RAD {
                (s[l], c[l])
            } else {
                long
            };
        }
    }
    if libm {
        for l in 0..N {
            let v = th.0[l];
            if v.abs() >= POLY_SIN_COS_MAX_RAD {
                (s[l], c[l]) = v.sin_cos();
            }
        }
    }
    // Every field written lane by lane below (no `Default`: its zeroing was a
    // libc `memset` per call).
    let (mut accel, mut accel_body, mut passive) = ([0.0; N], [0.0; N], [0.0; N]);
    let (mut active_demand, mut demand, mut muscle) = ([0.0; N], [0.0; N], [0.0; N]);
    let (mut ankle, mut alpha, mut fz, mut xcom) = ([0.0; N], [0.0; N], [0.0; N], [0.0; N]);
    let mut rate = [[0.0; N]; 3];
    for l in 0..N {
        let (theta, omega) = (th.0[l], om.0[l]);
        let x: Inner = [x[0].0[l], x[1].0[l], x[2].0[l]];
        let (dth, dom) = if delayed.read[l] {
            (delayed.theta[l], delayed.omega[l])
        } else {
            (theta, omega)
        };
        // `Model::torques`, with `DelayedPd::active_torque` for no lean reference.
        let (accel_mps2, accel_body_mps2) = (delayed.accel[l], delayed.accel_body[l]);
        let passive_nm = k.stiffness[l] * theta + k.damping[l] * omega;
        let gains = (k.gain[l], k.growth[l], k.pd_damping[l]);
        let u = pd_command_nm(gains, (dth, dom), 0.0, k.stiffness[l]);
        let u = if k.accel_gain[l] != 0.0 {
            u + k.accel_gain[l] * delayed.alpha[l]
        } else {
            u
        };
        let command = if delayed.on[l] { u } else { k.hold[l] };
        let (active_demand_nm, inner_rate) = if k.activation[l] {
            let act = Activation {
                natural_frequency_radps: k.act_frequency[l],
                damping_ratio: k.act_damping[l],
            };
            let command = clamp(command, -k.dorsi[l], k.plantar[l]);
            let rate = act.torque_acceleration(command, x[0], x[1]);
            (x[0], [x[1], rate, 0.0])
        } else {
            (command, [0.0; 3])
        };
        let demand_nm = passive_nm + active_demand_nm;
        let muscle_nm = clamp(demand_nm, -k.dorsi[l], k.plantar[l]);
        let sc = (s[l], c[l]);
        let body = k.body(l);
        let ankle_nm = muscle_nm;
        let alpha_radps2 = angular_acceleration_radps2(&body, sc, accel_body_mps2, ankle_nm);
        accel[l] = accel_mps2;
        accel_body[l] = accel_body_mps2;
        passive[l] = passive_nm;
        active_demand[l] = active_demand_nm;
        demand[l] = demand_nm;
        muscle[l] = muscle_nm;
        ankle[l] = ankle_nm;
        alpha[l] = alpha_radps2;
        if full {
            fz[l] = vertical_force_n(&body, sc, omega, alpha_radps2);
            xcom[l] = xcom_m(&body, sc, omega, accel_body_mps2);
        }
        for (i, r) in inner_rate.into_iter().enumerate() {
            rate[i][l] = r;
        }
    }
    Obs {
        accel,
        accel_body,
        passive,
        active_demand,
        demand,
        muscle,
        ankle,
        alpha,
        fz,
        xcom,
        rate,
    }
}

/// [`Observation`]s of every lane, one array per field.
#[derive(Debug, Clone, Copy)]
pub struct Obs<const N: usize> {
    pub(super) accel: [f64; N],
    pub(super) accel_body: [f64; N],
    pub(super) passive: [f64; N],
    pub(super) active_demand: [f64; N],
    pub(super) demand: [f64; N],
    pub(super) muscle: [f64; N],
    pub(super) ankle: [f64; N],
    pub(super) alpha: [f64; N],
    pub(super) fz: [f64; N],
    pub(super) xcom: [f64; N],
    pub(super) rate: [[f64; N]; 3],
}

impl<const N: usize> Default for Obs<N> {
    fn default() -> Self {
        Obs {
            accel: [0.0; N],
            accel_body: [0.0; N],
            passive: [0.0; N],
            active_demand: [0.0; N],
            demand: [0.0; N],
            muscle: [0.0; N],
            ankle: [0.0; N],
            alpha: [0.0; N],
            fz: [0.0; N],
            xcom: [0.0; N],
            rate: [[0.0; N]; 3],
        }
    }
}

impl<const N: usize> Obs<N> {
    /// Lane `l` takes the observation `o`.
    #[inline(always)]
    pub fn set(&mut self, l: usize, o: &Observation) {
        self.accel[l] = o.accel_mps2;
        self.accel_body[l] = o.accel_body_mps2;
        self.passive[l] = o.passive_nm;
        self.active_demand[l] = o.active_demand_nm;
        self.demand[l] = o.demand_nm;
        self.muscle[l] = o.muscle_nm;
        self.ankle[l] = o.ankle_nm;
        self.alpha[l] = o.alpha_radps2;
        self.fz[l] = o.fz_n;
        self.xcom[l] = o.xcom_m;
        for i in 0..3 {
            self.rate[i][l] = o.inner_rate[i];
        }
    }

    /// Lane `l`'s observation.
    #[inline(always)]
    pub fn get(&self, l: usize) -> Observation {
        Observation {
            accel_mps2: self.accel[l],
            accel_body_mps2: self.accel_body[l],
            passive_nm: self.passive[l],
            active_demand_nm: self.active_demand[l],
            demand_nm: self.demand[l],
            muscle_nm: self.muscle[l],
            ankle_nm: self.ankle[l],
            alpha_radps2: self.alpha[l],
            fz_n: self.fz[l],
            xcom_m: self.xcom[l],
            inner_rate: [self.rate[0][l], self.rate[1][l], self.rate[2][l]],
        }
    }
}

/// The lanes' states at their last step ends, one array per quantity: while a run
/// is in a lane, the authoritative copy of its `Run::now` (which may be stale: the
/// lane engine writes it back with [`Now::store`] before scalar code reads it, and
/// takes it again with [`Now::set`] after scalar code changed it).
#[derive(Debug, Clone, Copy)]
pub struct Now<const N: usize> {
    /// t.
    pub t: [f64; N],
    /// θ.
    pub theta: [f64; N],
    /// ω.
    pub omega: [f64; N],
    /// The controller's internal state.
    pub inner: [[f64; N]; 3],
    /// The model there (its right limit at a breakpoint).
    pub obs: Obs<N>,
}

impl<const N: usize> Default for Now<N> {
    fn default() -> Self {
        Now {
            t: [0.0; N],
            theta: [0.0; N],
            omega: [0.0; N],
            inner: [[0.0; N]; 3],
            obs: Obs::default(),
        }
    }
}

impl<const N: usize> Now<N> {
    /// Lane `l` at rest at t = 0 (an empty lane: finite, and not subnormal).
    #[inline(always)]
    pub fn set_idle(&mut self, l: usize) {
        self.set(
            l,
            &State {
                t: 0.0,
                theta: 0.0,
                omega: 0.0,
                inner: [0.0; 3],
                obs: Obs::<1>::default().get(0),
            },
        );
    }

    /// Lane `l` takes `s`.
    #[inline(always)]
    pub fn set(&mut self, l: usize, s: &State) {
        self.t[l] = s.t;
        self.theta[l] = s.theta;
        self.omega[l] = s.omega;
        for i in 0..3 {
            self.inner[i][l] = s.inner[i];
        }
        self.obs.set(l, &s.obs);
    }

    /// Lane `l`'s state into `s`.
    #[inline(always)]
    pub fn store(&self, l: usize, s: &mut State) {
        s.t = self.t[l];
        s.theta = self.theta[l];
        s.omega = self.omega[l];
        s.inner = [self.inner[0][l], self.inner[1][l], self.inner[2][l]];
        s.obs = self.obs.get(l);
    }
}

/// Three quantities' lanes as lane numbers (not `[T; 3]::map`: on lanes its
/// closure was not inlined, so it ran outside the lanes' `#[target_feature]`
/// function, with copies).
#[inline(always)]
fn lanes3<const N: usize>(a: &[[f64; N]; 3]) -> [L<N>; 3] {
    [L(a[0]), L(a[1]), L(a[2])]
}

/// One step of every lane, from its state `now` to its `t1`, into `end`: RK4 (the
/// scalar engine's [`rk4_step`], on lanes), the flush of subnormal values, and the
/// model's left limit at `t1`, as `Run::advance` does before it commits the step.
/// (`end` is the lanes' next state buffer: the engine swaps it with `now` after the
/// step, so a quiet lane's state moves without a copy.)
#[inline(always)]
pub fn step<const N: usize>(
    k: &Consts<N>,
    lines: &mut Lines<N>,
    window: &mut Window<N>,
    now: &Now<N>,
    t1: L<N>,
    end: &mut Now<N>,
) {
    // The readings of the last time and side read (a NaN time: none yet).
    let mut delayed = Delayed {
        t: L([f64::NAN; N]),
        right: false,
        on: [false; N],
        read: [false; N],
        theta: [0.0; N],
        omega: [0.0; N],
        alpha: [0.0; N],
        accel: [0.0; N],
        accel_body: [0.0; N],
    };
    let (th1, om1, x1) = rk4_step(
        L(now.t),
        t1,
        (L(now.theta), L(now.omega)),
        lanes3(&now.inner),
        (L(now.obs.alpha), lanes3(&now.obs.rate)),
        #[inline(always)]
        |tt, side, th, om, x| {
            let right = side == Side::Right;
            if !delayed.at(tt, right) {
                read_delayed(k, lines, window, tt, right, &mut delayed);
            }
            let o = model_at(k, &delayed, (th, om), x, false);
            (L(o.alpha), lanes3(&o.rate))
        },
    );
    let fl = |v: L<N>| {
        let mut r = v.0;
        for x in &mut r {
            *x = flush(*x);
        }
        L(r)
    };
    let (th1, om1) = (fl(th1), fl(om1));
    let x1 = [fl(x1[0]), fl(x1[1]), fl(x1[2])];
    // The last stage read the delay line at (t1, left) already; nothing was
    // pushed to it since.
    if !delayed.at(t1, false) {
        read_delayed(k, lines, window, t1, false, &mut delayed);
    }
    end.obs = model_at(k, &delayed, (th1, om1), &x1, true);
    (end.t, end.theta, end.omega) = (t1.0, th1.0, om1.0);
    end.inner = [x1[0].0, x1[1].0, x1[2].0];
}
