//! Muscle (active) controllers: a closed set, so an enum.
//!
//! Each controller owns its law, [`Controller::active_torque`]: the *active* ankle
//! torque \[N·m\] that the muscles demand, and the rate of the controller's internal
//! state ([`Inner`]). The passive spring-damper of [`crate::model::ankle::Ankle`] acts in
//! every case, and the sum is clamped by the ankle's strength limit (docs/model.md,
//! eq. M4); that and the body's response are `crate::sim::equations`.

use crate::model::human_model::HumanModel;
use crate::model::passenger::Passenger;
use crate::model::profile::{CompiledProfile, Side};
use crate::model::scenario::Scenario;
use crate::model::units::GRAVITY_MPS2;
use crate::sim::history::History;
use crate::sim::real::Real;
use serde::{Deserialize, Serialize};

/// The muscle controller.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Controller {
    /// No muscle torque: the passive ankle alone.
    None,
    /// Delayed proportional-derivative feedback on the body tilt.
    DelayedPd(DelayedPd),
    /// The report's muscle controller, made precise (see [`ReportController`]).
    Report(ReportController),
}

/// Delayed PD feedback with muscle activation dynamics and a leaning reference
/// posture (docs/model.md, eqs. M8, M10 and M11).
///
/// ```text
/// e(t)     = θ(t−d) − θ_ref(t)                               tilt error, sensed d ago
/// u(t)     = K_a·(1 + c·|e|)·e + D_a·ω(t−d) + K_acc·θ̈(t−d) − K·θ_ref(t)    (M8)
/// θ_ref(t) = w·r(t),  τ_lean·ṙ = atan(a_b(t−d)/g) − r         reference        (M10)
/// τ̈_a + 2ζω_a·τ̇_a + ω_a²·τ_a = ω_a²·u                         activation       (M11)
/// ```
///
/// for `t ≥ onset`; before the onset the command holds the initial active torque
/// (0 for a passenger at rest, the baseline torque in a lean-and-release test).
/// `r` is the gravito-inertial vertical atan(a_b/g), sensed with the same delay and
/// low-pass filtered with time constant `τ_lean`; `w` says how far the reference
/// posture follows it. The term −K·θ_ref is the muscle torque that holds the ankle's
/// passive spring (stiffness K) at the reference posture, so that with `w = 1` the
/// steady lean under a constant acceleration is exactly atan(a_b/g). `c` lets the
/// stiffness grow with the size of the error (Kim, Atkeson & Park 2012). Without
/// activation dynamics (`activation = None`) the torque follows the command at once.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DelayedPd {
    /// Proportional gain K_a \[N·m/rad\].
    pub gain_nm_per_rad: f64,
    /// Derivative gain D_a \[N·m·s/rad\].
    pub damping_nms_per_rad: f64,
    /// Feedback delay d \[s\]; 0 means no delay. The time step must not exceed it.
    pub delay_s: f64,
    /// Time \[s\] from which the controller acts (the initial active torque before).
    pub onset_s: f64,
    /// Lean weight w ∈ \[0, 1\]: how far the reference posture leans towards the
    /// (filtered) gravito-inertial vertical.
    pub lean_weight: f64,
    /// Time constant τ_lean \[s\] of the low-pass filter on the gravito-inertial
    /// vertical; 0 follows it at once.
    pub lean_time_constant_s: f64,
    /// Growth c \[1/rad\] of the stiffness with the tilt error: K_a·(1 + c·|e|).
    pub gain_growth_per_rad: f64,
    /// Acceleration feedback gain K_acc \[N·m·s²/rad\] on θ̈(t−d) (Welch & Ting 2009:
    /// delayed feedback of CoM acceleration, velocity and position); 0: none.
    pub accel_gain_nms2_per_rad: f64,
    /// Muscle activation dynamics; `None`: the torque follows the command at once.
    pub activation: Option<Activation>,
}

/// Second-order muscle activation dynamics (eq. M11): the active torque follows the
/// neural command through `ω_a²/(s² + 2ζω_a·s + ω_a²)`, so it cannot jump.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Activation {
    /// Natural frequency ω_a \[rad/s\].
    pub natural_frequency_radps: f64,
    /// Damping ratio ζ \[-\].
    pub damping_ratio: f64,
}

/// Activation natural frequency: 16.8 rad/s, identified by Pasma et al. 2017 (Front
/// Comput Neurosci 11:99, table 1).
pub const ACTIVATION_FREQUENCY_RADPS: f64 = 16.8;
/// Activation damping ratio: 0.99, Pasma et al. 2017.
pub const ACTIVATION_DAMPING_RATIO: f64 = 0.99;

impl Default for Activation {
    /// Pasma et al. 2017: ω_a = 16.8 rad/s, ζ = 0.99.
    fn default() -> Self {
        Activation {
            natural_frequency_radps: ACTIVATION_FREQUENCY_RADPS,
            damping_ratio: ACTIVATION_DAMPING_RATIO,
        }
    }
}

impl Activation {
    /// d(τ̇_a)/dt \[N·m/s²\] for the command `u`, the active torque and its rate
    /// (eq. M11).
    #[inline(always)]
    pub fn torque_acceleration(&self, command_nm: f64, torque_nm: f64, rate_nmps: f64) -> f64 {
        let (w, zeta) = (self.natural_frequency_radps, self.damping_ratio);
        torque_acceleration_nmps2((w, zeta), command_nm, torque_nm, rate_nmps)
    }
}

/// [`Activation::torque_acceleration`] from (ω_a, ζ_a), on any [`Real`]: shared
/// with the lane engine.
#[inline(always)]
pub(crate) fn torque_acceleration_nmps2<R: Real>(
    (w, damping_ratio): (R, R),
    command_nm: R,
    torque_nm: R,
    rate_nmps: R,
) -> R {
    w * w * (command_nm - torque_nm) - R::splat(2.0) * damping_ratio * w * rate_nmps
}

impl DelayedPd {
    /// Plain delayed PD: these gains and delay, acting from t = 0, without
    /// activation dynamics, lean reference, gain growth or acceleration feedback.
    pub fn plain(gain_nm_per_rad: f64, damping_nms_per_rad: f64, delay_s: f64) -> DelayedPd {
        DelayedPd {
            gain_nm_per_rad,
            damping_nms_per_rad,
            delay_s,
            onset_s: 0.0,
            lean_weight: 0.0,
            lean_time_constant_s: 0.0,
            gain_growth_per_rad: 0.0,
            accel_gain_nms2_per_rad: 0.0,
            activation: None,
        }
    }

    /// The controller of a human model for a passenger: gains scaled to the
    /// passenger's M·g·L, acting from t = 0 (the delay alone sets when it first
    /// responds).
    pub fn of_model(model: &HumanModel, passenger: &Passenger) -> DelayedPd {
        let mgl = passenger.gravity_stiffness_nm_per_rad();
        DelayedPd {
            gain_nm_per_rad: model.gain_per_mgl * mgl,
            damping_nms_per_rad: model.damping_per_mgl_s * mgl,
            delay_s: model.delay_s,
            onset_s: 0.0,
            lean_weight: model.lean_weight,
            lean_time_constant_s: model.lean_time_constant_s,
            gain_growth_per_rad: model.gain_growth_per_rad,
            accel_gain_nms2_per_rad: model.accel_gain_per_mgl_s2 * mgl,
            activation: model.activation,
        }
    }

    /// The neural command u \[N·m\] (eq. M8) from the delayed tilt and rate, the
    /// reference posture θ_ref \[rad\] and the passive stiffness K \[N·m/rad\].
    #[inline]
    pub fn command_nm(
        &self,
        (theta_delayed_rad, omega_delayed_radps): (f64, f64),
        reference_rad: f64,
        passive_stiffness_nm_per_rad: f64,
    ) -> f64 {
        pd_command_nm(
            (
                self.gain_nm_per_rad,
                self.gain_growth_per_rad,
                self.damping_nms_per_rad,
            ),
            (theta_delayed_rad, omega_delayed_radps),
            reference_rad,
            passive_stiffness_nm_per_rad,
        )
    }
}

/// [`DelayedPd::command_nm`] from the gains (K_a, c, D_a): shared with the lane
/// engine, which evaluates it lane-wise.
#[inline(always)]
pub(crate) fn pd_command_nm<R: Real>(
    (gain_nm_per_rad, growth_per_rad, damping_nms_per_rad): (R, R, R),
    (theta_delayed_rad, omega_delayed_radps): (R, R),
    reference_rad: R,
    passive_stiffness_nm_per_rad: R,
) -> R {
    let zero = R::splat(0.0);
    let error = theta_delayed_rad - reference_rad;
    let gain = R::pick(
        growth_per_rad.differs(zero),
        #[inline(always)]
        || gain_nm_per_rad * (R::splat(1.0) + growth_per_rad * error.abs()),
        #[inline(always)]
        || gain_nm_per_rad,
    );
    let u = gain * error + damping_nms_per_rad * omega_delayed_radps;
    R::pick(
        reference_rad.differs(zero),
        #[inline(always)]
        || u - passive_stiffness_nm_per_rad * reference_rad,
        #[inline(always)]
        || u,
    )
}

/// `f64::clamp` (`lo ≤ hi`) as two selects in its order, without its assertion, so
/// lanes run it too; the same bits (−0.0 kept, NaN passed through).
#[inline(always)]
pub(crate) fn clamp<R: Real>(v: R, lo: R, hi: R) -> R {
    let v = R::select(v.less(lo), lo, v);
    R::select(v.greater(hi), hi, v)
}

/// The report's muscle controller (its §3.2.1, §4.3.2 and §4.3.5), made precise.
///
/// The report describes, without formulas, a muscle torque that starts after a
/// reaction time and whose gain has a *proportional* part that grows with the error
/// and a *predictive* part that extrapolates θ ahead and raises the gain when θ is
/// heading away from upright. upright's version (docs/model.md, eq. M5):
///
/// ```text
/// t_on  = t_perturbation + reaction_time_s
/// ĥ     = max(0, |θ + T_h·ω| − |θ|)           (predicted growth of the error)
/// G     = k_p·|θ| + k_h·ĥ                      [N·m/rad]
/// τ_a   = G·θ   for t ≥ t_on, 0 before
/// ```
///
/// `t_perturbation` is the first instant the vehicle acceleration is non-zero. The
/// gain acts on the current state: the report models no feedback delay, only the
/// reaction time. The effective stiffness K_eff = (τ − B·ω)/θ (the report's eq. 4.15)
/// is then K + G.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ReportController {
    /// Reaction time \[s\] after the perturbation starts before the muscles act.
    pub reaction_time_s: f64,
    /// k_p \[N·m/rad²\]: gain added per radian of tilt (the proportional part).
    pub proportional_gain_nm_per_rad2: f64,
    /// k_h \[N·m/rad²\]: gain added per radian of predicted growth of the tilt.
    pub predictive_gain_nm_per_rad2: f64,
    /// T_h \[s\]: how far ahead the predictive part extrapolates θ.
    pub horizon_s: f64,
}

/// Default reaction time of the report controller \[s\]: 0.2 s. The report gives no
/// value; our choice, after Hof et al. 2010 (the ankle strategy acts with ≈ 200 ms
/// mechanical delay).
pub const REPORT_REACTION_TIME_S: f64 = 0.2;

impl Default for ReportController {
    /// Gains that double the report's 50 N·m/deg spring at 5° of tilt (k_p) or at a
    /// predicted growth of 5° (k_h), 0.1 s horizon: our choice, since the report
    /// publishes no gains.
    fn default() -> Self {
        ReportController {
            reaction_time_s: REPORT_REACTION_TIME_S,
            proportional_gain_nm_per_rad2: 32_800.0,
            predictive_gain_nm_per_rad2: 32_800.0,
            horizon_s: 0.1,
        }
    }
}

impl ReportController {
    /// The controller gain G(θ, ω) \[N·m/rad\] (eq. M5), once it acts.
    pub fn gain_nm_per_rad(&self, theta_rad: f64, omega_radps: f64) -> f64 {
        let heading_away =
            ((theta_rad + self.horizon_s * omega_radps).abs() - theta_rad.abs()).max(0.0);
        self.proportional_gain_nm_per_rad2 * theta_rad.abs()
            + self.predictive_gain_nm_per_rad2 * heading_away
    }
}

impl Controller {
    /// Name used in scenario files (`controller.kind`).
    pub fn kind(&self) -> &'static str {
        match self {
            Controller::None => "none",
            Controller::DelayedPd(_) => "delayed-pd",
            Controller::Report(_) => "report",
        }
    }

    /// Feedback delay \[s\] (0 for controllers without one).
    pub fn delay_s(&self) -> f64 {
        match self {
            Controller::DelayedPd(pd) => pd.delay_s,
            _ => 0.0,
        }
    }

    /// How many delayed copies of a sampled input's corner (t + d, t + 2d) the
    /// steps also end on, beside the corner itself (docs/model.md, "Numerical
    /// method"; the measurements are those of `tests/accuracy.rs`):
    /// - 2 for a law that reads the delayed input itself (the lean reference's
    ///   a(t − d), eq. M8/M10) or the delayed θ̈ (the acceleration feedback, M9): a
    ///   corner of a(t) reaches the torque as a corner at t + d, and reappears at
    ///   t + 2d;
    /// - 1 for a law that feeds the delayed θ and ω straight into the torque
    ///   (delayed PD without activation dynamics): without the copy a 100 Hz log
    ///   is 1.6e-8 s off at 5 ms instead of 1.2e-10 s;
    /// - 0 for delayed PD with activation dynamics (the calibrated default), which
    ///   filters the delayed command twice before it becomes torque. The copies
    ///   make such a run more accurate at a given step (on the validation log,
    ///   docs/validation.md: 7–16× at 1, 2 and 10 ms, not at 5 ms), for one more
    ///   step per sample. At the steps in use that does not pay: at the default
    ///   5 ms they add a third of the steps and gain nothing (2.1e-9 s with them,
    ///   9.5e-10 s without); at 10 ms they add half the steps on that log (and
    ///   double them on a scan's 100 Hz log, whose samples lie on the grid), where
    ///   5 ms without them costs the same and is more accurate (9.5e-10 s against
    ///   3.6e-9 s). At 2 ms and below they would pay (2 ms with them: 8.0e-11 s;
    ///   1 ms without, 1.6× the steps: 6.9e-11 s), but such runs are far inside
    ///   the 1 ms requirement either way. Our choice: a fleet scan runs 1.6× fewer
    ///   instructions (docs/scan.md).
    /// - 1 for the other laws (without a delay no copies are made).
    pub fn corner_copies(&self) -> u8 {
        match self {
            Controller::DelayedPd(pd)
                if pd.lean_weight != 0.0 || pd.accel_gain_nms2_per_rad != 0.0 =>
            {
                2
            }
            Controller::DelayedPd(pd) if pd.activation.is_some() => 0,
            _ => 1,
        }
    }
}

/// The controller's internal state: the active torque τ_a \[N·m\] and its rate
/// \[N·m/s\] (activation dynamics, eq. M11), and the lean filter's output r \[rad\]
/// (eq. M10). All zero, and constant, for a controller without them. It is
/// integrated with θ and ω by the same RK4.
pub type Inner = [f64; 3];
/// Index of τ_a in [`Inner`].
pub const ACT: usize = 0;
/// Index of τ̇_a in [`Inner`].
pub const ACT_RATE: usize = 1;
/// Index of the lean filter's output r in [`Inner`].
pub const LEAN: usize = 2;

/// The constants of the loop a controller closes around one scenario, fixed for a
/// run: when it starts, what it holds before, what it senses and what bounds it.
#[derive(Debug, Clone)]
pub struct Plant<'a> {
    /// When the controller starts to act \[s\] (∞: never).
    pub onset_s: f64,
    /// The active torque before the onset \[N·m\].
    pub hold_nm: f64,
    /// Passive stiffness K \[N·m/rad\] (the reference posture is held against it).
    pub passive_stiffness_nm_per_rad: f64,
    /// Strength towards the toe \[N·m\] (the activation's command is clamped to it).
    pub max_plantar_nm: f64,
    /// Strength towards the heel \[N·m\].
    pub max_dorsi_nm: f64,
    /// +1 facing forward, −1 backward (a_b = f·a, eq. M2).
    pub facing_sign: f64,
    /// The vehicle acceleration, which the lean reference senses with the delay.
    pub profile: CompiledProfile<'a>,
    /// In a planar run, what the lean reference of this plane senses instead of
    /// `facing_sign · profile`: both channels, rotated into the plane (eq. P1).
    pub planar: Option<PlaneInput<'a>>,
}

/// The floor acceleration along one of the passenger's axes in a planar run:
/// `a = c_x·a_x + c_y·a_y` from the vehicle's longitudinal (`a_x`, the plant's
/// profile) and lateral (`a_y`) channels (docs/model.md, eq. P1).
#[derive(Debug, Clone)]
pub struct PlaneInput<'a> {
    /// The vehicle's lateral acceleration (0 throughout when it has none).
    pub lateral: Option<CompiledProfile<'a>>,
    /// Weight of the longitudinal channel c_x.
    pub along_x: f64,
    /// Weight of the lateral channel c_y.
    pub along_y: f64,
}

impl PlaneInput<'_> {
    /// `c_x·a_x(t) + c_y·a_y(t)` \[m/s²\], with `a_x` from `longitudinal`.
    #[inline]
    pub fn accel_mps2(&self, longitudinal: &CompiledProfile, t: f64, side: Side) -> f64 {
        let ay = self.lateral.as_ref().map_or(0.0, |l| l.accel_mps2(t, side));
        self.along_x * longitudinal.accel_mps2(t, side) + self.along_y * ay
    }
}

impl<'a> Plant<'a> {
    /// The loop of a (validated) scenario.
    pub fn of(s: &'a Scenario) -> Plant<'a> {
        let onset_s = match &s.controller {
            Controller::None => f64::INFINITY,
            // A held start (a tethered lean) is released at the onset, and the
            // release is sensed one delay later.
            Controller::DelayedPd(pd) if s.initial.ankle_torque_nm.is_some() => {
                pd.onset_s + pd.delay_s
            }
            Controller::DelayedPd(pd) => pd.onset_s,
            Controller::Report(r) => s
                .profile
                .start_s()
                .map_or(f64::INFINITY, |t0| t0 + r.reaction_time_s),
        };
        let (max_plantar_nm, max_dorsi_nm) = s.ankle.strength_nm();
        Plant {
            onset_s,
            hold_nm: s.initial.ankle_torque_nm.map_or(0.0, |t| {
                t - (s.ankle.passive_stiffness_nm_per_rad * s.initial.theta_rad
                    + s.ankle.passive_damping_nms_per_rad * s.initial.omega_radps)
            }),
            passive_stiffness_nm_per_rad: s.ankle.passive_stiffness_nm_per_rad,
            max_plantar_nm,
            max_dorsi_nm,
            facing_sign: s.passenger.facing.sign(),
            profile: s.profile.compile(),
            planar: None,
        }
    }

    /// Whether the controller acts at `t` (one-sided limit `side`).
    #[inline]
    fn on(&self, t: f64, side: Side) -> bool {
        t > self.onset_s || (t == self.onset_s && side == Side::Right)
    }

    /// The gravito-inertial vertical atan(a_b/g) \[rad\] at `t` (eq. M10's input).
    #[inline]
    fn gravito_inertial_vertical_rad(&self, t: f64, side: Side) -> f64 {
        let a_b = match &self.planar {
            None => self.facing_sign * self.profile.accel_mps2(t, side),
            Some(p) => p.accel_mps2(&self.profile, t, side),
        };
        (a_b / GRAVITY_MPS2).atan()
    }
}

/// What a controller reads of the body at one instant (its delayed past is in the
/// [`History`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sensed {
    /// Time \[s\].
    pub t: f64,
    /// Which one-sided limit of the input at `t`.
    pub side: Side,
    /// θ \[rad\].
    pub theta_rad: f64,
    /// ω \[rad/s\].
    pub omega_radps: f64,
}

impl Controller {
    /// The controller's law: the active torque τ_a \[N·m\] it delivers at `now`, in
    /// internal state `x`, and the rate of `x` (docs/model.md, M5, M8, M10, M11).
    /// `history` supplies the delayed state. Inlined: a planar step calls it eight
    /// times, and the call passed its state through memory.
    #[inline(always)]
    pub(crate) fn active_torque(
        &self,
        plant: &Plant,
        now: Sensed,
        x: &Inner,
        history: &mut History,
    ) -> (f64, Inner) {
        let on = plant.on(now.t, now.side);
        match self {
            Controller::None => (plant.hold_nm, [0.0; 3]),
            Controller::Report(r) => {
                let torque = if on {
                    r.gain_nm_per_rad(now.theta_rad, now.omega_radps) * now.theta_rad
                } else {
                    plant.hold_nm
                };
                (torque, [0.0; 3])
            }
            Controller::DelayedPd(pd) => pd.active_torque(plant, now, on, x, history),
        }
    }

    /// The internal state at t = 0: the active torque at its hold value, at rest, and
    /// the lean filter settled on the gravito-inertial vertical of the start.
    pub(crate) fn initial_state(&self, plant: &Plant) -> Inner {
        let mut x = [0.0; 3];
        if let Controller::DelayedPd(pd) = self {
            if pd.activation.is_some() {
                x[ACT] = plant.hold_nm;
            }
            if pd.lean_weight != 0.0 && pd.lean_time_constant_s > 0.0 {
                x[LEAN] = plant.gravito_inertial_vertical_rad(-pd.delay_s, Side::Right);
            }
        }
        x
    }
}

impl DelayedPd {
    /// The law of [`Controller::active_torque`] for delayed PD: the reference posture
    /// (M10), the delayed command (M8) once `on`, and the activation (M11).
    #[inline(always)]
    fn active_torque(
        &self,
        plant: &Plant,
        now: Sensed,
        on: bool,
        x: &Inner,
        history: &mut History,
    ) -> (f64, Inner) {
        let Sensed {
            t,
            side,
            theta_rad: theta,
            omega_radps: omega,
        } = now;
        let mut rate = [0.0; 3];
        // The gravito-inertial vertical, sensed with the delay (eq. M10).
        let reference = if self.lean_weight == 0.0 {
            0.0
        } else if self.lean_time_constant_s > 0.0 {
            rate[LEAN] = (plant.gravito_inertial_vertical_rad(t - self.delay_s, side) - x[LEAN])
                / self.lean_time_constant_s;
            self.lean_weight * x[LEAN]
        } else {
            self.lean_weight * plant.gravito_inertial_vertical_rad(t - self.delay_s, side)
        };
        let command = if on {
            let delayed = if self.delay_s > 0.0 {
                history.at(t - self.delay_s)
            } else {
                (theta, omega)
            };
            let u = self.command_nm(delayed, reference, plant.passive_stiffness_nm_per_rad);
            if self.accel_gain_nms2_per_rad != 0.0 {
                u + self.accel_gain_nms2_per_rad * history.alpha_at(t - self.delay_s)
            } else {
                u
            }
        } else {
            plant.hold_nm
        };
        match &self.activation {
            None => (command, rate),
            Some(act) => {
                let command = command.clamp(-plant.max_dorsi_nm, plant.max_plantar_nm);
                rate[ACT] = x[ACT_RATE];
                rate[ACT_RATE] = act.torque_acceleration(command, x[ACT], x[ACT_RATE]);
                (x[ACT], rate)
            }
        }
    }
}
