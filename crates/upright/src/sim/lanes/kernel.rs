//! The lane kernel: one RK4 step of N runs at once, each lane with its own time,
//! step length and constants, the arithmetic of every lane exactly the scalar
//! engine's: the same shared functions, written over [`Real`], run on chunks of
//! lanes in vector registers ([`Chunk`]: no FMA, the `f64` comparisons, selects
//! for branches). What is not arithmetic stays scalar per lane: the delay-line
//! lookups that miss the window (see [`Delayed`]), and sin/cos for every lane of a
//! chunk in which some lane is past the short polynomials' range
//! (`dynamics::sin_cos`: the long polynomials, or the C library).

use crate::model::controller::{clamp, pd_command_nm, torque_acceleration_nmps2};
use crate::model::controller::{Activation, Controller};
use crate::model::profile::{trapezoid_mps2, CompiledProfile, Side};
use crate::sim::dynamics::{
    angular_acceleration_radps2, sin_cos, sin_cos_short, vertical_force_n, xcom_m, Body,
    POLY_SHORT_MAX_RAD,
};
use crate::sim::equations::{Model, Observation};
use crate::sim::history::{interpolate, History, Node, Reading};
use crate::sim::integrator::{midpoint, rk4_step};
use crate::sim::lanes::mask::{mask, select};
use crate::sim::lanes::vector::Chunk;
use crate::sim::lanes::window::{Segments, Window};
use crate::sim::simulation::{flush, State};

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
    activation: [u64; N],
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
            activation: [0; N],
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
        self.activation[l] = mask(pd.activation.is_some());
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
}

/// The lanes' delay lines, for what scalar code reads of them: the readings that
/// miss their windows, and the delayed θ̈ of acceleration feedback (most steps
/// neither: looked up lane by lane then, not gathered every step).
pub trait Lines {
    /// Lane `l`'s delay line, `None` for an empty lane (it reads nothing).
    fn line(&mut self, l: usize) -> Option<&mut History>;
}

/// What the delay line gives every lane at one time and side: whether the
/// controller is on, and the delayed (θ, ω) and θ̈ it reads (what
/// `DelayedPd::active_torque` reads, when it reads it); and the vehicle's
/// acceleration at that time. It depends on the time and side only, not on the
/// trial state, so a step reads it twice, in the order the scalar engine's stages
/// do: at its middle from the right (RK4's stages 2 and 3), and at its end from the
/// left (stage 4 and the end's model).
#[derive(Debug, Clone, Copy)]
struct Delayed<const N: usize> {
    /// t > onset (or at it from the right), a mask word per lane.
    on: [u64; N],
    /// Whether (θ, ω) are read from the delay line (else the trial state's own).
    read: [u64; N],
    theta: [f64; N],
    omega: [f64; N],
    /// The delayed θ̈ (acceleration feedback).
    alpha: [f64; N],
    /// The vehicle's acceleration there (it depends on the time only), and in
    /// the body's frame \[m/s²\].
    accel: [f64; N],
    accel_body: [f64; N],
}

impl<const N: usize> Default for Delayed<N> {
    fn default() -> Self {
        Delayed {
            on: [0; N],
            read: [0; N],
            theta: [0.0; N],
            omega: [0.0; N],
            alpha: [0.0; N],
            accel: [0.0; N],
            accel_body: [0.0; N],
        }
    }
}

/// A step's two [`Delayed`] readings (its middle's, its end's), kept by the engine
/// between steps instead of zeroed per step (28 vector stores a step at 16
/// lanes): each step writes every value whose result it keeps. A lane that does
/// not read the delay line keeps stale θ, ω (and θ̈ where acceleration feedback is
/// off or the controller not yet on); the model computes with them, and its
/// selects (`read`; `accel_gain ≠ 0`, then `on`) drop those results bit for bit
/// (an empty lane's results are not used at all).
#[derive(Debug, Clone, Default)]
pub struct Readings<const N: usize>([Delayed<N>; 2]);

/// The delay line's readings of every lane at (t, side) into `out` (the segment
/// search in scalar code, the Hermite interpolation lane-wise). (In place: a
/// returned `Delayed` was a libc `memcpy` per stage time.)
#[inline(always)]
fn read_delayed<V: Chunk, const N: usize>(
    k: &Consts<N>,
    lines: &mut impl Lines,
    window: &mut Window<N>,
    present: &[u64; N],
    t: &[f64; N],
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
    let mut tq = [0.0; N];
    let zero = V::splat(0.0);
    let right = if right {
        zero.equal(zero)
    } else {
        zero.differs(zero)
    };
    for c in (0..N).step_by(V::LANES) {
        let (t, onset, d): (V, V, V) = (ld(t, c), ld(&k.onset, c), ld(&k.delay, c));
        let on_c = t.greater(onset) | (t.equal(onset) & right);
        V::store_mask(on_c, &mut on[c..]);
        // (An empty lane reads nothing.)
        V::store_mask(
            on_c & d.greater(zero) & V::mask(&present[c..]),
            &mut read[c..],
        );
        st(t - d, &mut tq, c);
    }
    // The segment of each lane's query: in its window (most), else found by the
    // scalar search, which refills the window. (A lane that reads a held node
    // keeps `between` clear.)
    let (hit, mut seg) = window.find(&tq);
    let mut between = [0u64; N];
    // The lanes that need the scalar delay line (a window's miss, the delayed
    // θ̈), one bit each: most steps none, so no loop over every lane's `Option`.
    const { assert!(N <= 64, "a lane mask is one u64") };
    let mut scalar = 0u64;
    for c in (0..N).step_by(V::LANES) {
        let (read, hit) = (V::mask(&read[c..]), V::mask(&hit[c..]));
        let alpha = V::mask(&on[c..]) & ld::<V, N>(&k.accel_gain, c).differs(zero);
        V::store_mask(read & hit, &mut between[c..]);
        let need = (read & !hit) | (alpha & V::mask(&present[c..]));
        scalar |= V::bits(need) << c;
    }
    while scalar != 0 {
        let l = scalar.trailing_zeros() as usize;
        scalar &= scalar - 1;
        let Some(h) = lines.line(l) else {
            continue;
        };
        if read[l] & !hit[l] != 0 {
            match h.reading_ahead(tq[l]) {
                (Reading::Held(a, b), _) => (dth[l], dom[l]) = (a, b),
                (Reading::Between(a, b), ahead) => {
                    between[l] = mask(true);
                    (seg.a_t[l], seg.a_theta[l], seg.a_omega[l]) = (a.t, a.theta, a.omega);
                    (seg.a_alpha[l], seg.a_inv_h[l]) = (a.alpha_right, a.inv_h);
                    (seg.b_t[l], seg.b_theta[l], seg.b_omega[l]) = (b.t, b.theta, b.omega);
                    seg.b_alpha[l] = b.alpha_left;
                    window.fill(l, ahead);
                }
            }
        }
        if (on[l] != 0) & (k.accel_gain[l] != 0.0) {
            dalpha[l] = h.alpha_at(t[l] - k.delay[l]);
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
        dth[l] = select(between[l], a, dth[l]);
        dom[l] = select(between[l], b, dom[l]);
    }
    // `Model::torques`' input, once per time, chunk by chunk.
    for c in (0..N).step_by(V::LANES) {
        let kc = &k.corners;
        let corners: [V; 4] = [ld(&kc[0], c), ld(&kc[1], c), ld(&kc[2], c), ld(&kc[3], c)];
        let a: V = trapezoid_mps2(corners, ld(&k.slope, c), ld(&k.peak, c), ld(t, c));
        st(a, accel, c);
        st(ld::<V, N>(&k.facing, c) * a, accel_body, c);
    }
}

/// What the model reads of one chunk of lanes (the lanes from `c`): the run
/// constants ([`Consts`]) and the delay line's readings ([`Delayed`]), loaded once
/// per step.
#[derive(Clone, Copy)]
struct ChunkModel<V: Chunk> {
    body: Body<V>,
    damping: V,
    stiffness: V,
    gain: V,
    growth: V,
    pd_damping: V,
    accel_gain: V,
    hold: V,
    activation: V::Mask,
    act_frequency: V,
    act_damping: V,
    plantar: V,
    dorsi: V,
}

impl<V: Chunk> ChunkModel<V> {
    #[inline(always)]
    fn load<const N: usize>(k: &Consts<N>, c: usize) -> Self {
        ChunkModel {
            body: Body {
                mass_kg: ld(&k.mass, c),
                com_height_m: ld(&k.com_height, c),
                inertia_kgm2: ld(&k.inertia, c),
                mgl_nm: ld(&k.mgl, c),
                ml_kgm: ld(&k.ml, c),
                inv_w0_s: ld::<V, N>(&k.inv_w0, c),
            },
            damping: ld(&k.damping, c),
            stiffness: ld(&k.stiffness, c),
            gain: ld(&k.gain, c),
            growth: ld(&k.growth, c),
            pd_damping: ld(&k.pd_damping, c),
            accel_gain: ld(&k.accel_gain, c),
            hold: ld(&k.hold, c),
            activation: V::mask(&k.activation[c..]),
            act_frequency: ld(&k.act_frequency, c),
            act_damping: ld(&k.act_damping, c),
            plantar: ld(&k.plantar, c),
            dorsi: ld(&k.dorsi, c),
        }
    }
}

/// [`Delayed`] of one chunk of lanes.
#[derive(Clone, Copy)]
struct ChunkDelayed<V: Chunk> {
    on: V::Mask,
    read: V::Mask,
    theta: V,
    omega: V,
    alpha: V,
    accel: V,
    accel_body: V,
}

impl<V: Chunk> ChunkDelayed<V> {
    #[inline(always)]
    fn load<const N: usize>(d: &Delayed<N>, c: usize) -> Self {
        ChunkDelayed {
            on: V::mask(&d.on[c..]),
            read: V::mask(&d.read[c..]),
            theta: ld(&d.theta, c),
            omega: ld(&d.omega, c),
            alpha: ld(&d.alpha, c),
            accel: ld(&d.accel, c),
            accel_body: ld(&d.accel_body, c),
        }
    }
}

/// [`Observation`] of one chunk of lanes.
#[derive(Clone, Copy)]
struct ChunkObs<V> {
    accel: V,
    accel_body: V,
    passive: V,
    active_demand: V,
    demand: V,
    muscle: V,
    ankle: V,
    alpha: V,
    fz: V,
    xcom: V,
    rate: [V; 3],
}

/// The model of one chunk of lanes in state (θ, ω, x), with the delay line's
/// readings `d` at the stage's time and side: [`Model::torques`], with
/// `DelayedPd::active_torque` for no lean reference, on the chunk; with `full`
/// also the ground force and the XCoM ([`Model::observe`]; 0 otherwise).
#[inline(always)]
fn model<V: Chunk>(
    m: &ChunkModel<V>,
    d: &ChunkDelayed<V>,
    (theta, omega): (V, V),
    x: &[V; 3],
    full: bool,
) -> ChunkObs<V> {
    let zero = V::splat(0.0);
    // sin/cos: the short polynomials, unless a lane needs the long ones or the
    // C library (`dynamics::sin_cos`' branches: mostly no lane does); then
    // `sin_cos` lane by lane, which takes the short ones where they apply.
    // (`!(<)`: a NaN leaves them, as in `sin_cos`.)
    let (mut s, mut c) = sin_cos_short(theta);
    if V::any(!theta.abs().less(V::splat(POLY_SHORT_MAX_RAD))) {
        let (mut th, mut sl, mut cl) = ([0.0; 16], [0.0; 16], [0.0; 16]);
        theta.store(&mut th);
        for l in 0..V::LANES {
            (sl[l], cl[l]) = sin_cos(th[l]);
        }
        (s, c) = (V::load(&sl), V::load(&cl));
    }
    let (dth, dom) = (
        V::select(d.read, d.theta, theta),
        V::select(d.read, d.omega, omega),
    );
    let passive = m.stiffness * theta + m.damping * omega;
    let u = pd_command_nm(
        (m.gain, m.growth, m.pd_damping),
        (dth, dom),
        zero,
        m.stiffness,
    );
    let u = V::select(m.accel_gain.differs(zero), u + m.accel_gain * d.alpha, u);
    let command = V::select(d.on, u, m.hold);
    // The activation dynamics where the lane has them (else the command acts at
    // once, and the internal state stays at rest).
    let act = (m.act_frequency, m.act_damping);
    let rate = torque_acceleration_nmps2(act, clamp(command, -m.dorsi, m.plantar), x[0], x[1]);
    let active_demand = V::select(m.activation, x[0], command);
    let rate = [
        V::select(m.activation, x[1], zero),
        V::select(m.activation, rate, zero),
        zero,
    ];
    let demand = passive + active_demand;
    let muscle = clamp(demand, -m.dorsi, m.plantar);
    let ankle = muscle;
    let alpha = angular_acceleration_radps2(&m.body, (s, c), d.accel_body, ankle);
    let (fz, xcom) = if full {
        (
            vertical_force_n(&m.body, (s, c), omega, alpha),
            xcom_m(&m.body, (s, c), omega, d.accel_body),
        )
    } else {
        (zero, zero)
    };
    ChunkObs {
        accel: d.accel,
        accel_body: d.accel_body,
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

/// One step of every lane, from its state `now` to its `t1`, into `end`: RK4 (the
/// scalar engine's [`rk4_step`], on chunks of lanes), the flush of subnormal
/// values, and the model's left limit at `t1`, as `Run::advance` does before it
/// commits the step. (`end` is the lanes' next state buffer: the engine swaps it
/// with `now` after the step, so a quiet lane's state moves without a copy;
/// `readings` the delay line's readings, kept between steps: [`Readings`];
/// `present` a mask word per lane, set where the lane holds a run.)
#[inline(always)]
#[allow(clippy::too_many_arguments)] // (the lanes' state, each part its own type)
pub fn step<V: Chunk, const N: usize>(
    k: &Consts<N>,
    lines: &mut impl Lines,
    present: &[u64; N],
    window: &mut Window<N>,
    now: &Now<N>,
    t1: &[f64; N],
    end: &mut Now<N>,
    readings: &mut Readings<N>,
) {
    // (Known at compile time; `drive_avx512` and `drive_avx2` instantiate the
    // chunks they do not take too, so this cannot be a `const` assertion.)
    assert!(
        N.is_multiple_of(V::LANES) && V::LANES <= 16,
        "whole chunks of lanes"
    );
    // The delay line's two readings, in the scalar engine's order: the middle
    // (RK4's `midpoint`, to the bit) from the right, then the end from the left.
    let mut tm = [0.0; N];
    for l in 0..N {
        tm[l] = midpoint(now.t[l], t1[l]);
    }
    let Readings([mid, at_end]) = readings;
    read_delayed::<V, N>(k, lines, window, present, &tm, true, mid);
    read_delayed::<V, N>(k, lines, window, present, t1, false, at_end);
    for c in (0..N).step_by(V::LANES) {
        chunk_step::<V, N>(k, (mid, at_end), now, t1, end, c);
    }
}

/// The chunk of lanes from `c` of `a`. (Functions, not closures: a closure was
/// not inlined, so its vector instructions became calls.)
#[inline(always)]
fn ld<V: Chunk, const N: usize>(a: &[f64; N], c: usize) -> V {
    V::load(&a[c..])
}

/// [`ld`] of three quantities.
#[inline(always)]
fn ld3<V: Chunk, const N: usize>(a: &[[f64; N]; 3], c: usize) -> [V; 3] {
    [ld(&a[0], c), ld(&a[1], c), ld(&a[2], c)]
}

/// `v` into the chunk of lanes from `c` of `a`.
#[inline(always)]
fn st<V: Chunk, const N: usize>(v: V, a: &mut [f64; N], c: usize) {
    v.store(&mut a[c..]);
}

/// [`step`] for the chunk of lanes from `c`.
#[inline(always)]
fn chunk_step<V: Chunk, const N: usize>(
    k: &Consts<N>,
    (mid, at_end): (&Delayed<N>, &Delayed<N>),
    now: &Now<N>,
    t1: &[f64; N],
    end: &mut Now<N>,
    c: usize,
) {
    let m = ChunkModel::<V>::load(k, c);
    let (dm, de) = (ChunkDelayed::load(mid, c), ChunkDelayed::load(at_end, c));
    let (th1, om1, x1) = rk4_step(
        ld(&now.t, c),
        ld(t1, c),
        (ld(&now.theta, c), ld(&now.omega, c)),
        ld3(&now.inner, c),
        (ld(&now.obs.alpha, c), ld3(&now.obs.rate, c)),
        // (The stages from the right are the middle's, the one from the left the
        // end's.)
        #[inline(always)]
        |_, side, th, om, x| {
            let d = if side == Side::Right { &dm } else { &de };
            let o = model(&m, d, (th, om), x, false);
            (o.alpha, o.rate)
        },
    );
    let (th1, om1) = (flush(th1), flush(om1));
    let x1 = [flush(x1[0]), flush(x1[1]), flush(x1[2])];
    let o = model(&m, &de, (th1, om1), &x1, true);
    st(ld::<V, N>(t1, c), &mut end.t, c);
    st(th1, &mut end.theta, c);
    st(om1, &mut end.omega, c);
    for (i, (x, r)) in x1.into_iter().zip(o.rate).enumerate() {
        st(x, &mut end.inner[i], c);
        st(r, &mut end.obs.rate[i], c);
    }
    let e = &mut end.obs;
    st(o.accel, &mut e.accel, c);
    st(o.accel_body, &mut e.accel_body, c);
    st(o.passive, &mut e.passive, c);
    st(o.active_demand, &mut e.active_demand, c);
    st(o.demand, &mut e.demand, c);
    st(o.muscle, &mut e.muscle, c);
    st(o.ankle, &mut e.ankle, c);
    st(o.alpha, &mut e.alpha, c);
    st(o.fz, &mut e.fz, c);
    st(o.xcom, &mut e.xcom, c);
}
