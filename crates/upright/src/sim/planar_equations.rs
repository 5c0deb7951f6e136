//! The planar problem: one planar scenario's equations, evaluated at an instant.
//!
//! The body tilts in two planes (θ forward, φ to the passenger's left) about the
//! point midway between the ankles; the floor moves in the vehicle's plane, rotated
//! into the passenger's frame (docs/model.md, § "The planar model", eqs. P1–P6).
//! The sagittal plane keeps its controller, strength limits and criteria
//! ([`Model`]); the frontal plane has its own controller
//! ([`crate::model::Frontal`]) and the two-foot criteria (`unload`, `edge`).
//!
//! The state integrated besides (θ, ω) is [`PlanarInner`]: φ, φ̇, then the sagittal
//! and the frontal controller's internal states.

use crate::model::controller::{Controller, Inner, PlaneInput, Plant, Sensed};
use crate::model::criteria::Criterion;
use crate::model::profile::{same_clock, CompiledProfile, Samples, Side};
use crate::model::scenario::Scenario;
use crate::sim::breakpoints::{Breakpoints, Corners, Shifts};
use crate::sim::dynamics::{self, PlanarBody};
use crate::sim::equations::{Model, Observation};
use crate::sim::history::History;

/// φ, φ̇, the sagittal controller's [`Inner`] and the frontal one's.
pub type PlanarInner = [f64; 8];
/// Index of φ in [`PlanarInner`].
pub const PHI: usize = 0;
/// Index of φ̇.
pub const PHI_RATE: usize = 1;
/// Where the sagittal controller's internal state starts.
const SAGITTAL: usize = 2;
/// Where the frontal controller's internal state starts.
const FRONTAL: usize = 5;

/// Everything the planar model computes at one instant.
#[derive(Debug, Clone, Copy)]
pub struct PlanarObservation {
    /// The sagittal plane, as the sagittal engine sees it (with the planar ground
    /// force and extrapolated CoM).
    pub sagittal: Observation,
    /// Vehicle lateral acceleration \[m/s²\], positive to its left.
    pub lateral_mps2: f64,
    /// Moment of the ground about the forward axis M_x = F_z·p_y \[N·m\] (eq. P6).
    pub moment_x_nm: f64,
    /// φ̈ \[rad/s²\].
    pub phi_accel_radps2: f64,
    /// Rate of the [`PlanarInner`] state.
    pub rate: PlanarInner,
}

impl PlanarObservation {
    /// The centre of pressure towards the passenger's left, p_y \[m\].
    pub fn cop_lateral_m(&self) -> f64 {
        self.moment_x_nm / self.sagittal.fz_n
    }
}

/// The scenario turned into the constants the planar loop needs.
#[derive(Debug, Clone)]
pub struct PlanarModel<'a> {
    /// The sagittal plane's constants, criteria signals and usage.
    pub sagittal: Model<'a>,
    body: PlanarBody,
    controller_s: &'a Controller,
    controller_f: Controller,
    plant_s: Plant<'a>,
    plant_f: Plant<'a>,
    damping_s: f64,
    stiffness_f: f64,
    damping_f: f64,
    longitudinal: CompiledProfile<'a>,
    lateral: Option<CompiledProfile<'a>>,
    /// Both channels are samples on one clock ([`same_clock`]): one search serves both.
    shared_clock: bool,
    /// (cos ψ, sin ψ) of the facing angle.
    cos_sin: (f64, f64),
    /// Half the stance width: p_y where one foot unloads \[m\].
    unload_m: f64,
    /// The outer edge of a foot, p_y where the body tips over it \[m\].
    edge_m: f64,
    /// The last [`PlanarModel::floor`] query, (t's bits, side), and its value. A
    /// step evaluates the model twice at its midpoint and twice at its end's left
    /// limit; the repeats take the floor from here (a scan's floor is two sampled
    /// channels: the search and the interpolation were 13 % of a population scan).
    last_floor: std::cell::Cell<Option<((u64, Side), Floor)>>,
    /// The shared clock's last [`Samples::after`] index: a run's queries move
    /// forward a sample interval at a time, so the next one is usually in the same
    /// interval or the one after it.
    last_sample: std::cell::Cell<usize>,
}

/// The floor acceleration in the passenger's frame (a_s, a_l) and the vehicle's
/// two channels (a_x, a_y) \[m/s²\].
type Floor = ((f64, f64), (f64, f64));

impl<'a> PlanarModel<'a> {
    /// Precomputes the model of a (validated) planar scenario.
    pub fn new(s: &'a Scenario) -> PlanarModel<'a> {
        let (c, sn) = s.passenger.facing.cos_sin();
        let lateral = s.lateral.as_ref().map(|l| l.compile());
        let mut plant_s = Plant::of(s);
        plant_s.planar = Some(PlaneInput {
            lateral,
            along_x: c,
            along_y: sn,
        });
        let f = &s.frontal;
        let controller_f = f.controller_for(&s.controller);
        let plant_f = Plant {
            onset_s: match &controller_f {
                Controller::DelayedPd(pd) => pd.onset_s,
                _ => f64::INFINITY,
            },
            hold_nm: 0.0,
            passive_stiffness_nm_per_rad: f.passive_stiffness_nm_per_rad,
            max_plantar_nm: f64::INFINITY,
            max_dorsi_nm: f64::INFINITY,
            facing_sign: 1.0,
            profile: s.profile.compile(),
            planar: Some(PlaneInput {
                lateral,
                along_x: -sn,
                along_y: c,
            }),
        };
        let half = 0.5 * s.passenger.stance_width_m;
        PlanarModel {
            sagittal: Model::new(s),
            body: PlanarBody::of(&s.passenger),
            controller_s: &s.controller,
            controller_f,
            plant_s,
            plant_f,
            damping_s: s.ankle.passive_damping_nms_per_rad,
            stiffness_f: f.passive_stiffness_nm_per_rad,
            damping_f: f.passive_damping_nms_per_rad,
            longitudinal: s.profile.compile(),
            lateral,
            shared_clock: s
                .lateral
                .as_ref()
                .is_some_and(|l| same_clock(&s.profile, l)),
            cos_sin: (c, sn),
            unload_m: half,
            edge_m: half + 0.5 * s.ankle.foot_width_m,
            last_floor: std::cell::Cell::new(None),
            last_sample: std::cell::Cell::new(0),
        }
    }

    /// The internal state at t = 0 (φ, φ̇ from the scenario's initial state).
    pub fn initial_inner(&self, s: &Scenario) -> PlanarInner {
        let xs = self.controller_s.initial_state(&self.plant_s);
        let xf = self.controller_f.initial_state(&self.plant_f);
        let mut x = [0.0; 8];
        x[PHI] = s.initial.phi_rad;
        x[PHI_RATE] = s.initial.phi_rate_radps;
        x[SAGITTAL..FRONTAL].copy_from_slice(&xs);
        x[FRONTAL..].copy_from_slice(&xf);
        x
    }

    /// The floor acceleration in the passenger's frame, (a_s forward, a_l left)
    /// \[m/s²\], and the vehicle's two channels (a_x, a_y) (eq. P1).
    #[inline]
    fn floor(&self, t: f64, side: Side) -> Floor {
        let key = (t.to_bits(), side);
        if let Some((k, floor)) = self.last_floor.get() {
            if k == key {
                return floor;
            }
        }
        let floor = self.floor_at(t, side);
        self.last_floor.set(Some((key, floor)));
        floor
    }

    /// [`PlanarModel::floor`], computed.
    #[inline]
    fn floor_at(&self, t: f64, side: Side) -> Floor {
        let (ax, ay) = match (&self.longitudinal, &self.lateral) {
            (CompiledProfile::Samples(x), Some(CompiledProfile::Samples(y)))
                if self.shared_clock =>
            {
                let i = self.after(x, t, side);
                (x.value(i, t), y.value(i, t))
            }
            (x, y) => (
                x.accel_mps2(t, side),
                y.as_ref().map_or(0.0, |l| l.accel_mps2(t, side)),
            ),
        };
        let (c, sn) = self.cos_sin;
        ((c * ax + sn * ay, -sn * ax + c * ay), (ax, ay))
    }

    /// [`Samples::after`]`(t, side)` of the shared clock, tried first at the last
    /// query's interval and the next one: `i` is the answer when
    /// `ts[i - 1] ≤ t < ts[i]`, unless t is the first sample approached from the
    /// left (before the profile: `None`; hence `i > 1 || t > ts[0]`). Any other
    /// query (past the last sample, NaN) takes [`Samples::after`].
    #[inline]
    fn after(&self, x: &Samples, t: f64, side: Side) -> Option<usize> {
        let ts = &x.time_s;
        let h = self.last_sample.get();
        for i in [h, h + 1] {
            if i >= 1 && i < ts.len() && ts[i - 1] <= t && t < ts[i] && (i > 1 || t > ts[0]) {
                self.last_sample.set(i);
                return Some(i);
            }
        }
        let i = x.after(t, side);
        if let Some(i) = i {
            self.last_sample.set(i);
        }
        i
    }

    /// Evaluates the model at time `t` (one-sided limit `side`) in state (θ, ω, x);
    /// `histories` supply the delayed sagittal and frontal states.
    #[inline]
    pub fn observe(
        &self,
        t: f64,
        side: Side,
        theta: f64,
        omega: f64,
        x: &PlanarInner,
        histories: (&mut History, &mut History),
    ) -> PlanarObservation {
        self.evaluate::<true>(t, side, theta, omega, x, histories)
    }

    /// (θ̈, the rate of x) at a stage of a step: [`PlanarModel::observe`] without
    /// the ground force, the moment and the extrapolated CoM, which only the step
    /// ends need.
    #[inline]
    pub fn stage(
        &self,
        t: f64,
        side: Side,
        theta: f64,
        omega: f64,
        x: &PlanarInner,
        histories: (&mut History, &mut History),
    ) -> (f64, PlanarInner) {
        let o = self.evaluate::<false>(t, side, theta, omega, x, histories);
        (o.sagittal.alpha_radps2, o.rate)
    }

    /// The model at an instant; with `FULL` false the ground force, the moment and
    /// the extrapolated CoM are left NaN (not computed).
    #[inline(always)]
    fn evaluate<const FULL: bool>(
        &self,
        t: f64,
        side: Side,
        theta: f64,
        omega: f64,
        x: &PlanarInner,
        (hs, hf): (&mut History, &mut History),
    ) -> PlanarObservation {
        let ((a_s, a_l), (ax, ay)) = self.floor(t, side);
        let (phi, phi_rate) = (x[PHI], x[PHI_RATE]);
        // Sagittal: as the sagittal engine (eqs. M3, M4, M8–M11).
        let xs: Inner = [x[SAGITTAL], x[SAGITTAL + 1], x[SAGITTAL + 2]];
        let p = &self.plant_s;
        let passive_nm = p.passive_stiffness_nm_per_rad * theta + self.damping_s * omega;
        let now = Sensed {
            t,
            side,
            theta_rad: theta,
            omega_radps: omega,
        };
        let (active_demand_nm, rate_s) = self.controller_s.active_torque(p, now, &xs, hs);
        let demand_nm = passive_nm + active_demand_nm;
        let muscle_nm = demand_nm.clamp(-p.max_dorsi_nm, p.max_plantar_nm);
        // Frontal: the same laws about φ, without a strength limit.
        let xf: Inner = [x[FRONTAL], x[FRONTAL + 1], x[FRONTAL + 2]];
        let now_f = Sensed {
            t,
            side,
            theta_rad: phi,
            omega_radps: phi_rate,
        };
        let (active_f, rate_f) = self
            .controller_f
            .active_torque(&self.plant_f, now_f, &xf, hf);
        let frontal_nm = self.stiffness_f * phi + self.damping_f * phi_rate + active_f;
        let sc_t = dynamics::sin_cos(theta);
        let sc_p = dynamics::sin_cos(phi);
        let (alpha, phi_accel) = dynamics::planar_accelerations_radps2(
            &self.body,
            sc_t,
            sc_p,
            omega,
            phi_rate,
            (a_s, a_l),
            (muscle_nm, frontal_nm),
        );
        let b = &self.body.body;
        let (fz_n, xcom_m, moment_x_nm) = if FULL {
            (
                dynamics::planar_vertical_force_n(
                    b,
                    sc_t,
                    sc_p,
                    (omega, phi_rate),
                    (alpha, phi_accel),
                ),
                dynamics::planar_xcom_m(b, sc_t, sc_p, (omega, phi_rate), a_s),
                dynamics::planar_moment_x_nm(
                    &self.body,
                    sc_t,
                    sc_p,
                    (omega, phi_rate),
                    alpha,
                    a_s,
                    frontal_nm,
                ),
            )
        } else {
            (f64::NAN, f64::NAN, f64::NAN)
        };
        let mut rate = [0.0; 8];
        rate[PHI] = phi_rate;
        rate[PHI_RATE] = phi_accel;
        rate[SAGITTAL..FRONTAL].copy_from_slice(&rate_s);
        rate[FRONTAL..].copy_from_slice(&rate_f);
        PlanarObservation {
            sagittal: Observation {
                accel_mps2: ax,
                accel_body_mps2: a_s,
                passive_nm,
                active_demand_nm,
                demand_nm,
                muscle_nm,
                ankle_nm: muscle_nm,
                alpha_radps2: alpha,
                fz_n,
                xcom_m,
                inner_rate: rate_s,
            },
            lateral_mps2: ay,
            moment_x_nm,
            phi_accel_radps2: phi_accel,
            rate,
        }
    }

    /// The criterion's two signals, negative while balanced: (forward, backward)
    /// for the sagittal criteria (as [`Model::signals`]), (left, right) for the
    /// frontal ones (docs/criteria.md, C5 and C6), in torque form: M_x against
    /// F_z times the lateral limit.
    #[inline]
    pub fn signals(&self, criterion: Criterion, theta: f64, o: &PlanarObservation) -> (f64, f64) {
        let limit = match criterion {
            Criterion::Unload => self.unload_m,
            Criterion::Edge => self.edge_m,
            c => return self.sagittal.signals(c, theta, &o.sagittal),
        };
        let m = o.moment_x_nm;
        let bound = o.sagittal.fz_n * limit;
        (m - bound, -m - bound)
    }

    /// Share of each limit a criterion has used at the peaks (1 = at the limit).
    pub fn usage(&self, criterion: Criterion, peaks: &crate::sim::outcome::Peaks) -> (f64, f64) {
        let limit = match criterion {
            Criterion::Unload => self.unload_m,
            Criterion::Edge => self.edge_m,
            c => return self.sagittal.usage(c, peaks),
        };
        match &peaks.cop_lateral_m {
            Some(r) => (
                (r.max.value / limit).max(0.0),
                (-r.min.value / limit).max(0.0),
            ),
            None => (0.0, 0.0),
        }
    }

    /// The planar run's breakpoints: both channels' corners and jumps and both
    /// controllers' onsets, with their copies one and two delays later for each
    /// plane's delay (as [`Model::breakpoints_into`]).
    pub(crate) fn breakpoints_into<'s>(
        &self,
        s: &'s Scenario,
        out: &mut Breakpoints,
    ) -> Corners<'s> {
        let all = &mut out.jumps;
        all.clear();
        s.profile.jumps_into(all);
        // Exact repeats are dropped before merging: the merged list is the same
        // (settling keeps one of equal times), and a scan's two channels share one
        // clock, so this halves the work.
        let lateral = s.lateral.as_ref().filter(|l| !same_clock(&s.profile, l));
        if let Some(l) = lateral {
            l.jumps_into(all);
        }
        for onset in [self.plant_s.onset_s, self.plant_f.onset_s] {
            if onset.is_finite() {
                all.push(onset);
            }
        }
        let (d_s, d_f) = (s.controller.delay_s(), s.frontal.delay_s());
        let mut copies = Shifts::default();
        copies.add(d_s, 2);
        copies.add(d_f, 2);
        copies.push_copies(all);
        let mut shifts = Shifts::default();
        shifts.add(d_s, self.controller_s.corner_copies());
        shifts.add(d_f, self.controller_f.corner_copies());
        Corners {
            lists: [s.profile.kinks(), lateral.map_or(&[][..], |l| l.kinks())],
            shifts,
        }
    }

    /// One trajectory row (the sagittal columns, then the lateral acceleration, φ,
    /// φ̇ and the lateral centre of pressure; [`crate::sim::TRAJECTORY_COLUMNS`]).
    #[inline]
    pub fn trajectory_row(
        &self,
        t: f64,
        theta: f64,
        omega: f64,
        x: &PlanarInner,
        o: &PlanarObservation,
    ) -> crate::sim::trajectory::Row {
        let mut row = self.sagittal.trajectory_row(t, theta, omega, &o.sagittal);
        let n = crate::sim::trajectory::SAGITTAL_COLUMNS;
        row[n] = o.lateral_mps2;
        row[n + 1] = x[PHI];
        row[n + 2] = x[PHI_RATE];
        row[n + 3] = o.cop_lateral_m();
        row
    }
}
