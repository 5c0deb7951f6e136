//! Populations: Monte-Carlo passengers drawn from distributions, and the summary
//! of who loses balance.
//!
//! A population is a list of groups (sex × age, each with a share) and the
//! distributions of each passenger's stature, mass, ankle strength, neural delay,
//! controller gains, foot size and facing. The defaults, their sources, and which
//! of them are our assumptions are in [`Population::default`] and docs/sweeps.md.
//! A scenario file may change any of them in a `[population]` table:
//!
//! ```toml
//! [population]
//! facing_backward_share = 0.3
//! delay_s = { dist = "normal", mean = 0.12, sd = 0.02, min = 0.05, max = 0.3 }
//!
//! [population.groups."female-60+"]      # only the groups listed are drawn
//! share = 1.0
//! max_torque_nm = { dist = "normal", mean = 100, sd = 15, min = 40 }
//! ```
//!
//! Distributions: a plain number (fixed), or `{ dist = "normal", mean, sd }`,
//! `{ dist = "lognormal", median, sigma }`, `{ dist = "uniform", min, max }`; normal
//! and lognormal take optional `min` / `max` (truncation by redrawing).
//!
//! Passenger `i` of seed `s` is drawn from its own ChaCha12 stream (key from `s`,
//! stream number `i`), in a fixed order (group, facing, stature, mass, strength,
//! delay, gain, damping, foot), so a passenger does not depend on the thread count,
//! on the other passengers, or on how many are drawn.

use crate::files::scenario_file::{did_you_mean, FileError};
use crate::model::ankle::Ankle;
use crate::model::controller::{Controller, DelayedPd};
use crate::model::human_model::HumanModel;
use crate::model::passenger::{Facing, Passenger};
use crate::model::scenario::Scenario;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha12Rng;

/// A distribution of one parameter.
#[derive(Debug, Clone, PartialEq)]
pub enum Dist {
    /// Always this value.
    Fixed(f64),
    /// Normal, truncated to \[min, max\] by redrawing.
    Normal {
        /// Mean.
        mean: f64,
        /// Standard deviation.
        sd: f64,
        /// Lower bound.
        min: f64,
        /// Upper bound.
        max: f64,
    },
    /// Log-normal: exp(N(ln median, sigma²)), truncated to \[min, max\].
    LogNormal {
        /// Median.
        median: f64,
        /// Standard deviation of the logarithm.
        sigma: f64,
        /// Lower bound.
        min: f64,
        /// Upper bound.
        max: f64,
    },
    /// Uniform on \[min, max\].
    Uniform {
        /// Lower bound.
        min: f64,
        /// Upper bound.
        max: f64,
    },
}

/// A draw of N(0, 1) by Box–Muller (one of the pair; two uniforms per draw).
fn standard_normal(rng: &mut ChaCha12Rng) -> f64 {
    // u1 in (0, 1]: ln(u1) is finite.
    let u1 = 1.0 - rng.random::<f64>();
    let u2: f64 = rng.random();
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

/// Redraws beyond this many are replaced by clamping (only for bounds far in a tail).
const MAX_REDRAWS: usize = 64;

impl Dist {
    pub(crate) fn normal(mean: f64, sd: f64, min: f64, max: f64) -> Dist {
        Dist::Normal { mean, sd, min, max }
    }

    /// Draws one value.
    pub fn sample(&self, rng: &mut ChaCha12Rng) -> f64 {
        match *self {
            Dist::Fixed(v) => v,
            Dist::Uniform { min, max } => min + (max - min) * rng.random::<f64>(),
            Dist::Normal { mean, sd, min, max } => {
                truncated(rng, min, max, |r| mean + sd * standard_normal(r))
            }
            Dist::LogNormal {
                median,
                sigma,
                min,
                max,
            } => truncated(rng, min, max, |r| {
                median * (sigma * standard_normal(r)).exp()
            }),
        }
    }

    /// The centre: the value, mean, median or midpoint.
    pub fn centre(&self) -> f64 {
        match *self {
            Dist::Fixed(v) => v,
            Dist::Normal { mean, .. } => mean,
            Dist::LogNormal { median, .. } => median,
            Dist::Uniform { min, max } => 0.5 * (min + max),
        }
    }

    /// A short description, e.g. `normal(1.753, 0.07)`.
    pub fn describe(&self) -> String {
        let bounds = |min: f64, max: f64| {
            let mut s = String::new();
            if min.is_finite() {
                s += &format!(", ≥ {min}");
            }
            if max.is_finite() {
                s += &format!(", ≤ {max}");
            }
            s
        };
        match *self {
            Dist::Fixed(v) => format!("{v}"),
            Dist::Normal { mean, sd, min, max } => {
                format!("normal(mean {mean}, sd {sd}{})", bounds(min, max))
            }
            Dist::LogNormal {
                median,
                sigma,
                min,
                max,
            } => format!(
                "lognormal(median {median}, sigma {sigma}{})",
                bounds(min, max)
            ),
            Dist::Uniform { min, max } => format!("uniform({min}, {max})"),
        }
    }
}

fn truncated(
    rng: &mut ChaCha12Rng,
    min: f64,
    max: f64,
    mut draw: impl FnMut(&mut ChaCha12Rng) -> f64,
) -> f64 {
    let mut x = draw(rng);
    for _ in 0..MAX_REDRAWS {
        if x >= min && x <= max {
            return x;
        }
        x = draw(rng);
    }
    x.clamp(min, max)
}

/// One group of passengers (sex × age).
#[derive(Debug, Clone, PartialEq)]
pub struct Group {
    /// Name, e.g. `female-60+`.
    pub name: String,
    /// Share of the population (normalised over the groups drawn).
    pub share: f64,
    /// Stature \[m\].
    pub stature_m: Dist,
    /// Body mass \[kg\].
    pub mass_kg: Dist,
    /// Plantarflexion strength, both legs \[N·m\] (towards the toe).
    pub max_plantarflexion_nm: Dist,
    /// Dorsiflexion strength, both legs \[N·m\] (towards the heel).
    pub max_dorsiflexion_nm: Dist,
    /// Feedback delay \[s\].
    pub delay_s: Dist,
}

/// A population: groups, and the distributions shared by every group.
#[derive(Debug, Clone, PartialEq)]
pub struct Population {
    /// The groups.
    pub groups: Vec<Group>,
    /// Proportional gain as a multiple of the passenger's M·g·L.
    pub gain_per_mgl: Dist,
    /// Derivative gain as a multiple of M·g·L \[s\].
    pub damping_per_mgl_s: Dist,
    /// Foot length per stature (toe 0.8, heel 0.2 of it, as the default ankle).
    pub foot_per_stature: Dist,
    /// Share of passengers facing backward (with [`FacingDraw::Sagittal`]).
    pub facing_backward_share: f64,
    /// How facings are drawn.
    pub facing: FacingDraw,
}

/// How a population's facings are drawn: a closed set.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum FacingDraw {
    /// Forward or backward, backward with [`Population::facing_backward_share`]
    /// (`population.facing = "sagittal"`, the default).
    #[default]
    Sagittal,
    /// Any angle, uniform in (−180°, 180°] (`"uniform"`): an **assumption**, since no
    /// distribution of standing passengers' facings in buses was found; every run
    /// is then planar.
    Uniform,
}

/// Plantarflexion strength of women relative to men: 0.65 (Anderson, Madigan &
/// Nussbaum 2007: plantarflexion strength about 35 % lower in women).
pub const FEMALE_PLANTARFLEXION_FACTOR: f64 = 0.65;
/// Dorsiflexion strength of women relative to men: 0.66, the middle of the 62–70 %
/// reported for the ankle muscle groups (calibration-data.md, "Strength").
pub const FEMALE_DORSIFLEXION_FACTOR: f64 = 0.66;
/// Plantarflexion strength at 60+ relative to 20–49: 80/132 = 0.61 (Simoneau et al.:
/// men aged 77 vs 24). The group spans 60 to over 80 years; the 77-year value is
/// applied to all of it (our choice, the only older value in our references).
pub const OLDER_PLANTARFLEXION_FACTOR: f64 = 80.0 / 132.0;
/// Dorsiflexion strength at 60+ relative to 20–49: 42/45 = 0.93 (Simoneau et al.).
pub const OLDER_DORSIFLEXION_FACTOR: f64 = 42.0 / 45.0;
/// Extra feedback delay at 60+ \[s\]: 0.02. ASSUMPTION (no source in our references).
pub const OLDER_EXTRA_DELAY_S: f64 = 0.02;

pub(crate) fn builtin_group(name: &str, model: &HumanModel) -> Option<Group> {
    let (male, older) = match name {
        "male-20-49" => (true, false),
        "female-20-49" => (false, false),
        "male-60+" => (true, true),
        "female-60+" => (false, true),
        _ => return None,
    };
    // Medians: UMTRI 50th percentiles (Schneider et al. 1983). Spreads: assumptions.
    let (stature, stature_sd, mass) = if male {
        (1.753, 0.07, 77.3)
    } else {
        (1.618, 0.065, 62.3)
    };
    // The model's strengths are those of young men (Simoneau et al.), scaled by sex
    // and age; sd 15 % of the mean (assumption).
    let strength = |young_male: Option<f64>, female: f64, old: f64| -> Dist {
        let Some(v) = young_male else {
            return Dist::Fixed(f64::INFINITY);
        };
        let v = v * if male { 1.0 } else { female } * if older { old } else { 1.0 };
        Dist::normal(v, 0.15 * v, 0.4 * v, 1.6 * v)
    };
    let delay = model.delay_s + if older { OLDER_EXTRA_DELAY_S } else { 0.0 };
    Some(Group {
        name: name.to_string(),
        share: 0.25,
        stature_m: Dist::normal(
            stature,
            stature_sd,
            stature - 4.0 * stature_sd,
            stature + 4.0 * stature_sd,
        ),
        mass_kg: Dist::LogNormal {
            median: mass,
            sigma: 0.15,
            min: 0.55 * mass,
            max: 2.0 * mass,
        },
        max_plantarflexion_nm: strength(
            model.max_plantarflexion_nm,
            FEMALE_PLANTARFLEXION_FACTOR,
            OLDER_PLANTARFLEXION_FACTOR,
        ),
        max_dorsiflexion_nm: strength(
            model.max_dorsiflexion_nm,
            FEMALE_DORSIFLEXION_FACTOR,
            OLDER_DORSIFLEXION_FACTOR,
        ),
        delay_s: Dist::normal(delay, 0.015, 0.05, 0.25),
    })
}

/// The built-in groups, in order.
pub const BUILTIN_GROUPS: [&str; 4] = ["male-20-49", "female-20-49", "male-60+", "female-60+"];

impl Default for Population {
    /// The documented defaults around the default human model.
    fn default() -> Self {
        Population::of_model(&HumanModel::default())
    }
}

impl Population {
    /// The documented defaults (docs/sweeps.md has the table with sources), centred
    /// on a human model's gains, delay and strengths.
    pub fn of_model(model: &HumanModel) -> Population {
        let (g, d) = (model.gain_per_mgl, model.damping_per_mgl_s);
        Population {
            groups: BUILTIN_GROUPS
                .iter()
                .map(|n| builtin_group(n, model).expect("built-in"))
                .collect(),
            // sd 7.6 % of the mean: half the difference of two identifications
            // (1.55, 1.33 M·g·L) relative to their mean; bounds as 1.15–2.0 of 1.44.
            gain_per_mgl: Dist::normal(g, 0.076 * g, 0.8 * g, 1.39 * g),
            // sd 26 %: the same for the two damping identifications (0.51, 0.87 s).
            damping_per_mgl_s: Dist::normal(d, 0.26 * d, 0.29 * d, 2.17 * d),
            // Winter's 0.152; sd: assumption.
            foot_per_stature: Dist::normal(
                crate::model::ankle::FOOT_LENGTH_PER_STATURE,
                0.006,
                0.13,
                0.175,
            ),
            // Assumption.
            facing_backward_share: 0.5,
            facing: FacingDraw::Sagittal,
        }
    }
}

impl Population {
    pub(crate) fn normalise(&mut self) -> Result<(), String> {
        let total: f64 = self.groups.iter().map(|g| g.share).sum();
        if total.is_nan() || total <= 0.0 {
            return Err("the shares add up to 0".into());
        }
        for g in &mut self.groups {
            g.share /= total;
        }
        Ok(())
    }

    /// Keeps only the named groups (for `--group`), shares renormalised.
    pub fn select(&mut self, names: &[String]) -> Result<(), FileError> {
        if names.is_empty() {
            return Ok(());
        }
        let known: Vec<String> = self.groups.iter().map(|g| g.name.clone()).collect();
        for n in names {
            if !known.contains(n) {
                let hint = did_you_mean(n, known.iter().map(String::as_str))
                    .map(|h| format!("did you mean `{h}`? "))
                    .unwrap_or_default();
                return Err(FileError {
                    file: None,
                    line: None,
                    key: None,
                    message: format!("--group {n}: no such group"),
                    fix: format!("{hint}the groups are: {}", known.join(", ")),
                });
            }
        }
        self.groups.retain(|g| names.contains(&g.name));
        self.normalise().map_err(|m| FileError {
            file: None,
            line: None,
            key: None,
            message: format!("--group: {m}"),
            fix: "select groups whose share is > 0".into(),
        })
    }

    /// Draws passenger `index` of `seed`.
    pub fn draw(&self, seed: u64, index: u64) -> Person {
        let mut rng = case_rng(seed, index);
        let u: f64 = rng.random();
        let mut acc = 0.0;
        let mut group = self.groups.len() - 1;
        for (k, g) in self.groups.iter().enumerate() {
            acc += g.share;
            if u < acc {
                group = k;
                break;
            }
        }
        let g = &self.groups[group];
        // One number either way, so the later draws do not depend on the mode.
        let u: f64 = rng.random();
        let facing = match self.facing {
            FacingDraw::Sagittal if u < self.facing_backward_share => Facing::Backward,
            FacingDraw::Sagittal => Facing::Forward,
            FacingDraw::Uniform => Facing::from_deg(180.0 - 360.0 * u).unwrap_or(Facing::Forward),
        };
        Person {
            group,
            facing,
            stature_m: g.stature_m.sample(&mut rng),
            mass_kg: g.mass_kg.sample(&mut rng),
            max_plantarflexion_nm: g.max_plantarflexion_nm.sample(&mut rng),
            max_dorsiflexion_nm: g.max_dorsiflexion_nm.sample(&mut rng),
            delay_s: g.delay_s.sample(&mut rng),
            gain_per_mgl: self.gain_per_mgl.sample(&mut rng),
            damping_per_mgl_s: self.damping_per_mgl_s.sample(&mut rng),
            foot_per_stature: self.foot_per_stature.sample(&mut rng),
        }
    }

    /// Group names, in order.
    pub fn group_names(&self) -> Vec<String> {
        self.groups.iter().map(|g| g.name.clone()).collect()
    }
}

pub(crate) fn set_field(g: &mut Group, k: &str, d: Dist) {
    match k {
        "stature_m" => g.stature_m = d,
        "mass_kg" => g.mass_kg = d,
        "max_plantarflexion_nm" => g.max_plantarflexion_nm = d,
        "max_dorsiflexion_nm" => g.max_dorsiflexion_nm = d,
        "delay_s" => g.delay_s = d,
        _ => unreachable!("GROUP_KEYS"),
    }
}

pub(crate) fn apply_common(g: &mut Group, common: &[(&str, Dist)]) {
    for (k, d) in common {
        set_field(g, k, d.clone());
    }
}

/// The RNG of case `index` under `seed`: ChaCha12 keyed from the seed, stream
/// number `index` (independent streams; no case shares draws with another).
pub fn case_rng(seed: u64, index: u64) -> ChaCha12Rng {
    let mut rng = ChaCha12Rng::seed_from_u64(seed);
    rng.set_stream(index);
    rng
}

/// One drawn passenger.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Person {
    /// Index into [`Population::groups`].
    pub group: usize,
    /// Facing direction.
    pub facing: Facing,
    /// Stature \[m\].
    pub stature_m: f64,
    /// Mass \[kg\].
    pub mass_kg: f64,
    /// Plantarflexion strength \[N·m\] (∞: unlimited).
    pub max_plantarflexion_nm: f64,
    /// Dorsiflexion strength \[N·m\] (∞: unlimited).
    pub max_dorsiflexion_nm: f64,
    /// Feedback delay \[s\].
    pub delay_s: f64,
    /// Proportional gain / M·g·L.
    pub gain_per_mgl: f64,
    /// Derivative gain / M·g·L \[s\].
    pub damping_per_mgl_s: f64,
    /// Foot length / stature.
    pub foot_per_stature: f64,
}

impl Person {
    /// The scenario of this passenger: `base` (profile, criteria, run length,
    /// initial state, controller onset) with the passenger, ankle and controller
    /// replaced. The passive ankle takes the default ratios of M·g·L; CoM at
    /// 0.575·stature; the time step is the base's, shortened to the delay if longer
    /// (a delay of 0 keeps the base's step: no delay line to resolve).
    pub fn scenario(&self, base: &Scenario) -> Scenario {
        let mut passenger = Passenger::from_stature(self.stature_m, self.mass_kg);
        passenger.facing = self.facing;
        let mgl = passenger.gravity_stiffness_nm_per_rad();
        let foot = self.foot_per_stature * self.stature_m;
        let limit = |v: f64| v.is_finite().then_some(v);
        // The base's passive ankle, as multiples of its passenger's M·g·L, and its
        // foot limit carry over.
        let base_mgl = base.passenger.gravity_stiffness_nm_per_rad();
        let ankle = Ankle {
            passive_stiffness_nm_per_rad: base.ankle.passive_stiffness_nm_per_rad / base_mgl * mgl,
            passive_damping_nms_per_rad: base.ankle.passive_damping_nms_per_rad / base_mgl * mgl,
            max_plantarflexion_nm: limit(self.max_plantarflexion_nm),
            max_dorsiflexion_nm: limit(self.max_dorsiflexion_nm),
            foot_limits_torque: base.ankle.foot_limits_torque,
            toe_m: crate::model::ankle::TOE_SHARE_OF_FOOT * foot,
            heel_m: (1.0 - crate::model::ankle::TOE_SHARE_OF_FOOT) * foot,
            foot_width_m: crate::model::ankle::FOOT_WIDTH_PER_STATURE * self.stature_m,
        };
        // The base's frontal plane, gains as multiples of its passenger's M·g·L; a
        // frontal delay equal to the base's sagittal one follows the passenger's.
        let mut frontal = base.frontal.clone();
        frontal.passive_stiffness_nm_per_rad *= mgl / base_mgl;
        frontal.passive_damping_nms_per_rad *= mgl / base_mgl;
        if let Some(f) = &mut frontal.controller {
            f.gain_nm_per_rad *= mgl / base_mgl;
            f.damping_nms_per_rad *= mgl / base_mgl;
            if f.delay_s == base.controller.delay_s() {
                f.delay_s = self.delay_s;
            }
        }
        passenger.stance_width_m = base.passenger.stance_width_m;
        // The base's delayed-PD onset, lean, gain growth and activation carry over,
        // and its acceleration gain as a multiple of its passenger's M·g·L; gains
        // and delay are the passenger's own.
        let shared = match &base.controller {
            Controller::DelayedPd(pd) => pd.clone(),
            _ => DelayedPd::of_model(&HumanModel::quiet_stance(), &passenger),
        };
        Scenario {
            passenger,
            ankle,
            controller: Controller::DelayedPd(DelayedPd {
                gain_nm_per_rad: self.gain_per_mgl * mgl,
                damping_nms_per_rad: self.damping_per_mgl_s * mgl,
                delay_s: self.delay_s,
                accel_gain_nms2_per_rad: shared.accel_gain_nms2_per_rad / base_mgl * mgl,
                ..shared
            }),
            time_step_s: if self.delay_s > 0.0 {
                base.time_step_s.min(self.delay_s)
            } else {
                base.time_step_s
            },
            criteria: base.criteria.clone(),
            profile: base.profile.clone(),
            lateral: base.lateral.clone(),
            frontal,
            duration_s: base.duration_s,
            initial: base.initial,
        }
    }
}

/// Wilson score interval for `k` successes in `n` trials at normal quantile `z`.
pub fn wilson(k: u64, n: u64, z: f64) -> (f64, f64) {
    if n == 0 {
        return (0.0, 1.0);
    }
    let n_f = n as f64;
    let p = k as f64 / n_f;
    let z2 = z * z;
    let denom = 1.0 + z2 / n_f;
    let centre = (p + z2 / (2.0 * n_f)) / denom;
    let half = z * (p * (1.0 - p) / n_f + z2 / (4.0 * n_f * n_f)).sqrt() / denom;
    ((centre - half).max(0.0), (centre + half).min(1.0))
}

/// z for a two-sided 95 % interval.
pub const Z_95: f64 = 1.959_963_984_540_054;

/// Resolution of the foot-off quantiles \[s\]: times are counted in bins this wide.
pub const QUANTILE_BIN_S: f64 = 1e-4;

/// Bins of the dense part of a foot-off histogram: the first 5 s (400 kB per group
/// at most). Our choice: nearly every foot-off of a braking or a turn falls there,
/// and a counter per bin is 40× cheaper to add to than a `BTreeMap` entry (2.5 % of
/// a one-thread population run, on the thread that writes the rows).
const DENSE_BINS: usize = 50_000;

/// Counts of one group, with a histogram of foot-off times: dense for the first
/// [`DENSE_BINS`] 0.1 ms bins (grown up to the last bin hit), sparse beyond (only
/// occupied bins are stored), so memory is bounded by [`DENSE_BINS`] and the number
/// of passengers, never by the foot-off time.
#[derive(Debug, Clone, Default)]
struct Counts {
    n: u64,
    lost: u64,
    invalid: u64,
    dense: Vec<u64>,
    sparse: std::collections::BTreeMap<u64, u64>,
}

impl Counts {
    fn add(&mut self, foot_off: Option<Option<f64>>) {
        self.n += 1;
        match foot_off {
            None => self.invalid += 1,
            Some(None) => {}
            Some(Some(t)) => {
                self.lost += 1;
                let b = (t.max(0.0) / QUANTILE_BIN_S) as u64;
                match usize::try_from(b) {
                    Ok(i) if i < DENSE_BINS => {
                        if i >= self.dense.len() {
                            self.dense.resize(i + 1, 0);
                        }
                        self.dense[i] += 1;
                    }
                    _ => *self.sparse.entry(b).or_insert(0) += 1,
                }
            }
        }
    }

    fn quantile(&self, q: f64) -> Option<f64> {
        if self.lost == 0 {
            return None;
        }
        let target = ((q * self.lost as f64).ceil() as u64).clamp(1, self.lost);
        let mut acc = 0;
        // (The sparse bins all lie after the dense ones.)
        let dense = self.dense.iter().enumerate().map(|(b, &c)| (b as u64, c));
        for (b, c) in dense.chain(self.sparse.iter().map(|(&b, &c)| (b, c))) {
            acc += c;
            if acc >= target {
                return Some((b as f64 + 0.5) * QUANTILE_BIN_S);
            }
        }
        None
    }
}

/// One line of a population summary.
#[derive(Debug, Clone, PartialEq)]
pub struct GroupSummary {
    /// Group name, or `all`.
    pub group: String,
    /// Passengers drawn.
    pub n: u64,
    /// Passengers who lost balance.
    pub lost: u64,
    /// Cases that could not be simulated (counted in `n`, not in `lost`).
    pub invalid: u64,
    /// lost / (n − invalid).
    pub share_lost: f64,
    /// 95 % Wilson interval of the share.
    pub ci_95: (f64, f64),
    /// Foot-off time quantiles 5, 25, 50, 75, 95 % among those who lost balance
    /// \[s\], to [`QUANTILE_BIN_S`].
    pub foot_off_quantiles_s: [Option<f64>; 5],
}

/// The quantiles reported.
pub const QUANTILES: [f64; 5] = [0.05, 0.25, 0.5, 0.75, 0.95];

/// Accumulates a population run (in case order, or any order: it only counts).
#[derive(Debug, Clone)]
pub struct Summary {
    names: Vec<String>,
    groups: Vec<Counts>,
    all: Counts,
}

impl Summary {
    /// An empty summary for these groups.
    pub fn new(names: Vec<String>) -> Summary {
        Summary {
            groups: vec![Counts::default(); names.len()],
            names,
            all: Counts::default(),
        }
    }

    /// Adds one passenger: `None` if the case could not be simulated, else its
    /// foot-off time (`None` when balanced).
    pub fn add(&mut self, group: usize, foot_off: Option<Option<f64>>) {
        self.groups[group].add(foot_off);
        self.all.add(foot_off);
    }

    /// One line per group that was drawn, then `all`.
    pub fn lines(&self) -> Vec<GroupSummary> {
        let line = |name: &str, c: &Counts| {
            let valid = c.n - c.invalid;
            GroupSummary {
                group: name.to_string(),
                n: c.n,
                lost: c.lost,
                invalid: c.invalid,
                share_lost: if valid > 0 {
                    c.lost as f64 / valid as f64
                } else {
                    f64::NAN
                },
                ci_95: wilson(c.lost, valid, Z_95),
                foot_off_quantiles_s: QUANTILES.map(|q| c.quantile(q)),
            }
        };
        let mut out: Vec<GroupSummary> = self
            .names
            .iter()
            .zip(&self.groups)
            .filter(|(_, c)| c.n > 0)
            .map(|(n, c)| line(n, c))
            .collect();
        out.push(line("all", &self.all));
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The histogram's quantiles are the order statistics' bins, whether the
    /// foot-off times fall in its dense part, its sparse part or both (the sparse
    /// bins follow the dense ones), and the non-lost and invalid cases count in `n`
    /// only.
    #[test]
    fn quantiles_are_the_order_statistics_bins_across_dense_and_sparse() {
        let times = [0.0, 0.93, 0.93, 1.2, 4.99995, 5.0, 7.25, 0.31, 1e6, 3.0];
        let mut c = Counts::default();
        for &t in &times {
            c.add(Some(Some(t)));
        }
        c.add(Some(None));
        c.add(None);
        assert_eq!((c.n, c.lost, c.invalid), (12, 10, 1));
        assert!(!c.dense.is_empty() && c.sparse.len() == 3);
        let mut bins: Vec<u64> = times.iter().map(|&t| (t / QUANTILE_BIN_S) as u64).collect();
        bins.sort();
        for q in [0.0, 0.05, 0.1, 0.25, 0.5, 0.75, 0.9, 0.95, 1.0] {
            let rank = ((q * 10.0_f64).ceil() as usize).clamp(1, 10);
            let want = (bins[rank - 1] as f64 + 0.5) * QUANTILE_BIN_S;
            assert_eq!(c.quantile(q), Some(want), "q = {q}");
        }
        assert_eq!(Counts::default().quantile(0.5), None);
    }
}
