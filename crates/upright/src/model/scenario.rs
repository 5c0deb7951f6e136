//! A scenario: everything one simulation needs, validated.

use crate::model::ankle::Ankle;
use crate::model::controller::{Controller, DelayedPd};
use crate::model::criteria::Criteria;
use crate::model::frontal::Frontal;
use crate::model::human_model::HumanModel;
use crate::model::passenger::{Facing, Passenger};
use crate::model::profile::{Profile, ProfilePreset};
use crate::sim::error::InvalidParameter;
use serde::{Deserialize, Serialize};

/// Default integration step \[s\]: 5 ms, or the feedback delay if that is shorter.
/// Our choice: at 5 ms the foot-off time agrees with a 500× finer reference to within
/// 1 µs on every reference case, clamped and report-controller cases included
/// (docs/validation.md), 1000× inside the 1 ms requirement, at a fifth of the cost of
/// 1 ms; 200 samples per second still draw smooth figures.
pub const TIME_STEP_DEFAULT_S: f64 = 0.005;
/// Shortest default run \[s\].
pub const DURATION_MIN_DEFAULT_S: f64 = 5.0;
/// Time simulated after the profile settles, by default \[s\].
pub const DURATION_AFTER_SETTLED_S: f64 = 2.0;
/// Most integration steps a run may take (10⁸ ≈ 28 h at 1 ms): protects against
/// an accidental `duration_s`.
pub const MAX_STEPS: f64 = 1.0e8;

/// Initial state of the pendulum.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct InitialState {
    /// θ(0) \[rad\].
    pub theta_rad: f64,
    /// ω(0) \[rad/s\].
    pub omega_radps: f64,
    /// Total ankle torque held until the controller's onset \[N·m\], e.g. the
    /// relaxed baseline torque of a tethered lean (31 N·m in Robinovitch et al.
    /// 2002). `None` (the default): no active torque before the onset.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ankle_torque_nm: Option<f64>,
    /// φ(0) \[rad\], the frontal tilt to the passenger's left (planar runs).
    #[serde(default)]
    pub phi_rad: f64,
    /// φ̇(0) \[rad/s\] (planar runs).
    #[serde(default)]
    pub phi_rate_radps: f64,
}

/// Everything one simulation needs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Scenario {
    /// The passenger.
    pub passenger: Passenger,
    /// Ankle and foot.
    pub ankle: Ankle,
    /// Muscle controller.
    pub controller: Controller,
    /// Balance criteria.
    pub criteria: Criteria,
    /// Vehicle acceleration along its forward axis.
    pub profile: Profile,
    /// Vehicle acceleration along its lateral axis, positive to the vehicle's left
    /// \[m/s²\]; `None`: none (docs/model.md, § "The planar model").
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lateral: Option<Profile>,
    /// The frontal plane's controller, for planar runs.
    #[serde(default)]
    pub frontal: Frontal,
    /// Simulated time \[s\].
    pub duration_s: f64,
    /// Integration step \[s\].
    pub time_step_s: f64,
    /// Initial state (upright and at rest by default).
    pub initial: InitialState,
}

/// Default integration step for a controller: [`TIME_STEP_DEFAULT_S`], shortened to
/// the feedback delay when that is shorter (`step_within_delay_s`).
pub fn default_time_step_s(controller: &Controller) -> f64 {
    step_within_delay_s(TIME_STEP_DEFAULT_S, controller)
}

/// The step `dt_s` \[s\], shortened to the controller's feedback delay when that is
/// shorter (the step must not exceed the delay).
pub fn step_within_delay_s(dt_s: f64, controller: &Controller) -> f64 {
    let d = controller.delay_s();
    if d > 0.0 {
        dt_s.min(d)
    } else {
        dt_s
    }
}

/// Default run length for a profile: at least 5 s, and 2 s past the time the
/// profile settles to its final value.
pub fn default_duration_s(profile: &Profile) -> f64 {
    (profile.settled_s() + DURATION_AFTER_SETTLED_S).max(DURATION_MIN_DEFAULT_S)
}

impl Scenario {
    /// A scenario with every default for this passenger and profile.
    pub fn new(passenger: Passenger, profile: Profile) -> Scenario {
        Scenario::of_model(&HumanModel::default(), passenger, profile)
    }

    /// A scenario of a human model, with every other default, for this passenger
    /// and profile.
    pub fn of_model(model: &HumanModel, passenger: Passenger, profile: Profile) -> Scenario {
        let controller = Controller::DelayedPd(DelayedPd::of_model(model, &passenger));
        Scenario {
            ankle: Ankle::of_model(model, &passenger),
            time_step_s: default_time_step_s(&controller),
            controller,
            criteria: Criteria::default(),
            duration_s: default_duration_s(&profile),
            initial: InitialState::default(),
            frontal: Frontal::of_model(model, &passenger),
            passenger,
            profile,
            lateral: None,
        }
    }

    /// The default run length of this scenario's input: [`default_duration_s`] of
    /// the longer of its two channels.
    pub fn default_duration(&self) -> f64 {
        let d = default_duration_s(&self.profile);
        self.lateral
            .as_ref()
            .map_or(d, |l| d.max(default_duration_s(l)))
    }

    /// The default step of this scenario's controllers: [`default_time_step_s`] of
    /// the sagittal controller, and of the frontal one in a planar run.
    pub fn default_time_step(&self) -> f64 {
        self.step_within_delays(TIME_STEP_DEFAULT_S)
    }

    /// The step `dt_s` \[s\] shortened to the feedback delay of the sagittal
    /// controller, and of the frontal one in a planar run, where shorter.
    pub fn step_within_delays(&self, dt_s: f64) -> f64 {
        let dt = step_within_delay_s(dt_s, &self.controller);
        if self.is_planar() {
            step_within_delay_s(dt, &self.frontal.controller_for(&self.controller))
        } else {
            dt
        }
    }

    /// Whether the run is planar: it has lateral input, a facing other than
    /// forward and backward, or an initial frontal tilt. A planar run has a frontal plane (two tilt angles, two
    /// feet); any other run is sagittal and takes the single-pendulum engine,
    /// unchanged (docs/model.md, § "The planar model").
    pub fn is_planar(&self) -> bool {
        self.lateral.is_some()
            || !self.passenger.facing.is_sagittal()
            || self.initial.phi_rad != 0.0
            || self.initial.phi_rate_radps != 0.0
    }

    /// The built-in default scenario: the 50th-percentile male, facing forward, in
    /// hard bus braking (`bus-brake-2.5`), every other part at its default.
    pub fn builtin_default() -> Scenario {
        let profile = ProfilePreset::find("bus-brake-2.5")
            .expect("built-in preset")
            .profile();
        Scenario::new(Passenger::male_50th(), profile)
    }

    /// Checks every value; the error names the field, the value and the fix.
    pub fn validate(&self) -> Result<(), InvalidParameter> {
        let p = &self.passenger;
        positive(
            "passenger.mass_kg",
            p.mass_kg,
            "a body mass in kg, e.g. 77.3",
        )?;
        positive(
            "passenger.com_height_m",
            p.com_height_m,
            "a centre-of-mass height in m, e.g. 1.0079",
        )?;
        positive(
            "passenger.stature_m",
            p.stature_m,
            "a stature in m, e.g. 1.753",
        )?;
        non_negative(
            "passenger.inertia_com_kgm2",
            p.inertia_com_kgm2,
            "omit it for the default M·L²/12",
        )?;
        // Each value finite, but their products can still overflow.
        if !p.gravity_stiffness_nm_per_rad().is_finite() {
            return Err(InvalidParameter::new(
                "passenger.mass_kg",
                num(p.mass_kg),
                &format!(
                    "with com_height_m = {}, makes M·g·L overflow",
                    num(p.com_height_m)
                ),
                "give a body mass in kg and a CoM height in m, e.g. 77.3 and 1.0079",
            ));
        }
        if !p.inertia_ankle_kgm2().is_finite() {
            return Err(InvalidParameter::new(
                "passenger.inertia_com_kgm2",
                num(p.inertia_com_kgm2),
                "makes the inertia about the ankle, M·L² + I_c, overflow",
                "give an inertia in kg·m², or omit it for the default M·L²/12",
            ));
        }

        let a = &self.ankle;
        non_negative(
            "ankle.passive_stiffness_nm_per_rad",
            a.passive_stiffness_nm_per_rad,
            "use 0 or more N·m/rad",
        )?;
        non_negative(
            "ankle.passive_damping_nms_per_rad",
            a.passive_damping_nms_per_rad,
            "use 0 or more N·m·s/rad",
        )?;
        for (key, limit) in [
            ("ankle.max_plantarflexion_nm", a.max_plantarflexion_nm),
            ("ankle.max_dorsiflexion_nm", a.max_dorsiflexion_nm),
        ] {
            if let Some(t) = limit {
                positive(
                    key,
                    t,
                    "a strength limit in N·m, e.g. 200, or \"none\" for no limit (omitting it keeps the model's)",
                )?;
            }
        }
        positive(
            "ankle.toe_m",
            a.toe_m,
            "the ankle-to-toe distance in m, e.g. 0.20",
        )?;
        positive(
            "ankle.heel_m",
            a.heel_m,
            "the ankle-to-heel distance in m, e.g. 0.05",
        )?;

        match &self.controller {
            Controller::None => {}
            Controller::DelayedPd(pd) => {
                non_negative(
                    "controller.gain_nm_per_rad",
                    pd.gain_nm_per_rad,
                    "use 0 or more N·m/rad",
                )?;
                non_negative(
                    "controller.damping_nms_per_rad",
                    pd.damping_nms_per_rad,
                    "use 0 or more N·m·s/rad",
                )?;
                non_negative(
                    "controller.delay_s",
                    pd.delay_s,
                    "a feedback delay in s, e.g. 0.1",
                )?;
                non_negative("controller.onset_s", pd.onset_s, "a time in s, 0 or later")?;
                non_negative(
                    "controller.accel_gain_nms2_per_rad",
                    pd.accel_gain_nms2_per_rad,
                    "use 0 (no acceleration feedback, the default) or more, in N·m·s²/rad",
                )?;
                finite(
                    "controller.lean_weight",
                    pd.lean_weight,
                    "a lean weight between 0 and 1",
                )?;
                if !(0.0..=1.0).contains(&pd.lean_weight) {
                    return Err(InvalidParameter::new(
                        "controller.lean_weight",
                        pd.lean_weight,
                        "must lie between 0 and 1",
                        "use 0 (vehicle vertical, the default) up to 1 (gravito-inertial vertical)",
                    ));
                }
                non_negative(
                    "model.lean_time_constant_s",
                    pd.lean_time_constant_s,
                    "a time constant in s, e.g. 1.0, or 0 to follow the gravito-inertial vertical at once",
                )?;
                non_negative(
                    "model.gain_growth_per_rad",
                    pd.gain_growth_per_rad,
                    "use 0 (constant gains) or more, in 1/rad",
                )?;
                if let Some(act) = &pd.activation {
                    positive(
                        "model.activation_radps",
                        act.natural_frequency_radps,
                        "an activation natural frequency in rad/s, e.g. 16.8, or \"none\"",
                    )?;
                    positive(
                        "model.activation_damping_ratio",
                        act.damping_ratio,
                        "an activation damping ratio, e.g. 0.99",
                    )?;
                }
                if pd.delay_s > 0.0 && self.time_step_s > pd.delay_s {
                    return Err(InvalidParameter::new(
                        "time_step_s",
                        self.time_step_s,
                        &format!(
                            "is longer than the feedback delay controller.delay_s = {}",
                            pd.delay_s
                        ),
                        &format!(
                            "use time_step_s ≤ {} (the delayed state must lie in the stored past)",
                            pd.delay_s
                        ),
                    ));
                }
            }
            Controller::Report(r) => {
                non_negative(
                    "controller.reaction_time_s",
                    r.reaction_time_s,
                    "a reaction time in s, e.g. 0.2",
                )?;
                non_negative(
                    "controller.proportional_gain_nm_per_rad2",
                    r.proportional_gain_nm_per_rad2,
                    "use 0 or more N·m/rad²",
                )?;
                non_negative(
                    "controller.predictive_gain_nm_per_rad2",
                    r.predictive_gain_nm_per_rad2,
                    "use 0 or more N·m/rad²",
                )?;
                non_negative(
                    "controller.horizon_s",
                    r.horizon_s,
                    "a prediction horizon in s, e.g. 0.1",
                )?;
            }
        }

        let c = &self.criteria;
        angle_limit("criteria.forward_limit_deg", c.forward_limit_rad)?;
        angle_limit("criteria.backward_limit_deg", c.backward_limit_rad)?;

        Self::validate_profile(&self.profile, "profile")?;
        if let Some(l) = &self.lateral {
            Self::validate_profile(l, "lateral")?;
        }

        positive("duration_s", self.duration_s, "a run length in s, e.g. 5")?;
        positive(
            "time_step_s",
            self.time_step_s,
            "an integration step in s, e.g. 0.001",
        )?;
        if self.time_step_s > self.duration_s {
            return Err(InvalidParameter::new(
                "time_step_s",
                self.time_step_s,
                &format!("is longer than duration_s = {}", self.duration_s),
                "use a step well below the run length, e.g. 0.001",
            ));
        }
        if self.duration_s / self.time_step_s > MAX_STEPS {
            return Err(InvalidParameter::new(
                "duration_s",
                num(self.duration_s),
                &format!(
                    "needs more than {MAX_STEPS:e} steps of {} s",
                    num(self.time_step_s)
                ),
                "shorten duration_s or lengthen time_step_s",
            ));
        }
        self.validate_profile_window(&self.profile, "profile")?;
        if let Some(l) = &self.lateral {
            self.validate_profile_window(l, "lateral")?;
        }
        self.validate_planar()?;
        finite(
            "initial.theta_rad",
            self.initial.theta_rad,
            "an initial tilt in rad, e.g. 0.0",
        )?;
        finite(
            "initial.omega_radps",
            self.initial.omega_radps,
            "an initial tilt rate in rad/s, e.g. 0.0",
        )?;
        finite(
            "initial.phi_rad",
            self.initial.phi_rad,
            "an initial frontal tilt in rad, e.g. 0.0",
        )?;
        finite(
            "initial.phi_rate_radps",
            self.initial.phi_rate_radps,
            "an initial frontal tilt rate in rad/s, e.g. 0.0",
        )?;
        if let Some(t) = self.initial.ankle_torque_nm {
            finite(
                "initial.ankle_torque_nm",
                t,
                "an ankle torque in N·m, e.g. 31, or omit it",
            )?;
        }
        Ok(())
    }

    /// A sampled profile must overlap the run \[0, duration\]: a log that starts at or
    /// after the end (epoch-millisecond timestamps with a short `duration_s`) would
    /// be a silent zero profile, one that ends before 0 its last value held.
    fn validate_profile_window(
        &self,
        profile: &Profile,
        key: &str,
    ) -> Result<(), InvalidParameter> {
        let Profile::Samples(s) = profile else {
            return Ok(());
        };
        const FIX: &str = "count the times from the start of the run, t = 0 (for timestamps such as epoch milliseconds, subtract the first one), or change duration_s";
        let (first, last) = (s.time_s[0], s.time_s[s.time_s.len() - 1]);
        if first >= self.duration_s {
            return Err(InvalidParameter::new(
                &format!("{key}.time_s"),
                format!("{} s", num(first)),
                &format!(
                    "is the first sample's time, at or after the end of the run (duration_s = {} s): the run would see no acceleration at all",
                    num(self.duration_s)
                ),
                FIX,
            ));
        }
        if last < 0.0 {
            return Err(InvalidParameter::new(
                &format!("{key}.time_s"),
                format!("{} s", num(last)),
                "is the last sample's time, before the run starts at t = 0: the run would see only the last acceleration, held",
                FIX,
            ));
        }
        Ok(())
    }

    fn validate_profile(profile: &Profile, key: &str) -> Result<(), InvalidParameter> {
        match profile {
            // The keys are formatted only for a bad value: a batch validates every
            // case. (The same tests as `finite`, `positive` and `non_negative`.)
            Profile::Trapezoid(t)
                if t.onset_s.is_finite()
                    && t.jerk_mps3.is_finite()
                    && t.jerk_mps3 > 0.0
                    && t.peak_mps2.is_finite()
                    && t.hold_s.is_finite()
                    && t.hold_s >= 0.0 => {}
            Profile::Trapezoid(t) => {
                finite(&format!("{key}.onset_s"), t.onset_s, FIX_TIME)?;
                positive(
                    &format!("{key}.jerk_mps3"),
                    t.jerk_mps3,
                    "a jerk magnitude in m/s³, e.g. 1.0",
                )?;
                finite(&format!("{key}.peak_mps2"), t.peak_mps2, FIX_ACCEL)?;
                non_negative(
                    &format!("{key}.hold_s"),
                    t.hold_s,
                    "a hold time in s, 0 or more",
                )?;
            }
            Profile::Step(s)
                if s.onset_s.is_finite()
                    && s.accel_mps2.is_finite()
                    && s.duration_s.is_none_or(|d| d.is_finite() && d >= 0.0) => {}
            Profile::Step(s) => {
                finite(&format!("{key}.onset_s"), s.onset_s, FIX_TIME)?;
                finite(&format!("{key}.accel_mps2"), s.accel_mps2, FIX_ACCEL)?;
                if let Some(d) = s.duration_s {
                    non_negative(
                        &format!("{key}.duration_s"),
                        d,
                        "a step length in s, or omit it for a step that lasts",
                    )?;
                }
            }
            Profile::Samples(s) => {
                if s.time_s.len() != s.accel_mps2.len() {
                    return Err(InvalidParameter::new(
                        &format!("{key}.accel_mps2"),
                        format!("{} values", s.accel_mps2.len()),
                        &format!(
                            "does not match the {} values of {key}.time_s",
                            s.time_s.len()
                        ),
                        "give one acceleration per time",
                    ));
                }
                if s.time_s.len() < 2 {
                    return Err(InvalidParameter::new(
                        &format!("{key}.time_s"),
                        format!("{} value(s)", s.time_s.len()),
                        "needs at least two samples",
                        "give at least two (time_s, accel_mps2) points, or use kind = \"step\"",
                    ));
                }
                // Checked once per log (every clone shares the answer); the keys
                // are formatted only for a bad sample: a log has millions.
                if s.time_s.checks().increasing && s.accel_mps2.checks().finite {
                    return Ok(());
                }
                for (i, (&t, &a)) in s.time_s.iter().zip(&s.accel_mps2).enumerate() {
                    if !t.is_finite() {
                        finite(&format!("{key}.time_s[{i}]"), t, FIX_TIME)?;
                    }
                    if !a.is_finite() {
                        finite(&format!("{key}.accel_mps2[{i}]"), a, FIX_ACCEL)?;
                    }
                    if i > 0 && t <= s.time_s[i - 1] {
                        return Err(InvalidParameter::new(
                            &format!("{key}.time_s[{i}]"),
                            t,
                            &format!("is not after the previous time {}", s.time_s[i - 1]),
                            "times must increase strictly; remove duplicated or out-of-order samples",
                        ));
                    }
                }
            }
        }
        Ok(())
    }
    /// The frontal plane's values; checked for every scenario (a sweep may turn a
    /// run planar), and planar runs refuse what only the sagittal engine has.
    fn validate_planar(&self) -> Result<(), InvalidParameter> {
        let c = &self.criteria.enabled;
        if c.windows(2).any(|w| w[0] >= w[1]) {
            return Err(InvalidParameter::new(
                "criteria.use",
                format!("{c:?}"),
                "is not sorted without repeats",
                "build the criteria with Criteria::new",
            ));
        }
        positive(
            "passenger.stance_width_m",
            self.passenger.stance_width_m,
            "the distance between the feet's centre lines in m, e.g. 0.17",
        )?;
        positive(
            "ankle.foot_width_m",
            self.ankle.foot_width_m,
            "the width of a foot in m, e.g. 0.096",
        )?;
        if let Facing::Degrees(d) = self.passenger.facing {
            if !(d > -180.0 && d < 180.0) || d == 0.0 {
                return Err(InvalidParameter::new(
                    "passenger.facing_deg",
                    num(d),
                    "is not a normalised angle in (-180, 180) other than 0 (0 is Forward, 180 Backward)",
                    "build the facing with Facing::from_deg",
                ));
            }
        }
        let f = &self.frontal;
        non_negative(
            "frontal.passive_stiffness_nm_per_rad",
            f.passive_stiffness_nm_per_rad,
            "use 0 or more N·m/rad",
        )?;
        non_negative(
            "frontal.passive_damping_nms_per_rad",
            f.passive_damping_nms_per_rad,
            "use 0 or more N·m·s/rad",
        )?;
        if let Some(g) = &f.controller {
            non_negative(
                "frontal.gain_nm_per_rad",
                g.gain_nm_per_rad,
                "use 0 or more N·m/rad",
            )?;
            non_negative(
                "frontal.damping_nms_per_rad",
                g.damping_nms_per_rad,
                "use 0 or more N·m·s/rad",
            )?;
            non_negative(
                "frontal.delay_s",
                g.delay_s,
                "a feedback delay in s, e.g. 0.1",
            )?;
            if g.delay_s > 0.0 && self.is_planar() && self.time_step_s > g.delay_s {
                return Err(InvalidParameter::new(
                    "time_step_s",
                    self.time_step_s,
                    &format!(
                        "is longer than the frontal feedback delay frontal.delay_s = {}",
                        g.delay_s
                    ),
                    &format!("use time_step_s ≤ {}", g.delay_s),
                ));
            }
        }
        if self.is_planar() && self.ankle.foot_limits_torque {
            return Err(InvalidParameter::new(
                "ankle.foot_limits_torque",
                "true",
                "is not in the planar model (lateral input or a facing angle)",
                "set ankle.foot_limits_torque = false, or run sagittally (no [lateral], facing forward or backward)",
            ));
        }
        Ok(())
    }
}

const FIX_TIME: &str = "a time in s, e.g. 0.5";
const FIX_ACCEL: &str = "an acceleration in m/s², negative for braking, e.g. -2.5";

/// A value for a message: plain, or in exponent form when very large or small (so
/// 1e300 is not printed as 301 digits).
pub(crate) fn num(v: f64) -> String {
    if v.is_finite() && v != 0.0 && !(1e-6..1e9).contains(&v.abs()) {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}

/// NaN and ±∞ are refused everywhere (TOML allows `nan` and `inf`).
// The checks are inlined and their errors built out of line: a batch validates
// every case's scenario, and only a bad value needs its message.
#[inline]
fn finite(field: &str, v: f64, fix: &str) -> Result<(), InvalidParameter> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(not_finite(field, v, fix))
    }
}

#[cold]
#[inline(never)]
fn not_finite(field: &str, v: f64, fix: &str) -> InvalidParameter {
    InvalidParameter::new(
        field,
        v,
        "is not a finite number",
        &format!("give a finite number: {fix}"),
    )
}

#[inline]
fn positive(field: &str, v: f64, fix: &str) -> Result<(), InvalidParameter> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(not_positive(field, v, fix))
    }
}

#[cold]
#[inline(never)]
fn not_positive(field: &str, v: f64, fix: &str) -> InvalidParameter {
    if v.is_finite() {
        InvalidParameter::new(field, num(v), "must be greater than 0", fix)
    } else {
        not_finite(field, v, fix)
    }
}

#[inline]
fn non_negative(field: &str, v: f64, fix: &str) -> Result<(), InvalidParameter> {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        Err(negative(field, v, fix))
    }
}

#[cold]
#[inline(never)]
fn negative(field: &str, v: f64, fix: &str) -> InvalidParameter {
    if v.is_finite() {
        InvalidParameter::new(field, num(v), "must not be negative", fix)
    } else {
        not_finite(field, v, fix)
    }
}

fn angle_limit(field: &str, rad: f64) -> Result<(), InvalidParameter> {
    let deg = rad.to_degrees();
    // Show the degrees the user wrote: 120, not 119.99999999999999 after deg → rad → deg.
    let shown = if (deg - deg.round()).abs() < 1e-9 {
        deg.round()
    } else {
        deg
    };
    if deg.is_finite() && deg > 0.0 && deg < 90.0 {
        Ok(())
    } else {
        Err(InvalidParameter::new(
            field,
            num(shown),
            "must lie strictly between 0° and 90°",
            "give an angle in degrees, e.g. 10",
        ))
    }
}
