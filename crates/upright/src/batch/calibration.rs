//! Calibration: fitting scenario keys (usually `model.*`) to human observations.
//!
//! A [`Dataset`] is a list of [`Case`]s, each a scenario, what was observed in it (an
//! outcome, a foot-off time, a largest recoverable lean, a torque onset, peak or
//! rate, each ± SD), a weight, a role (fitted or only checked) and a citation. The
//! objective is the weighted sum of squared z-scores of the `fit` cases, plus a
//! Gaussian prior on each free key. It is minimised by argmin's Nelder–Mead from
//! several starts (the centre of the box and seeded random points), each key mapped
//! to its box `[lo, hi]` by a smooth bijection so that the search is unconstrained.
//! The whole fit is deterministic: the same dataset gives the same bits.

use crate::batch::release::{lean_release, static_lean_limit_rad};
use crate::files::scenario_file::{resolve_table, FileError, Override};
use crate::sim::error::SimulationError;
use crate::sim::outcome::Outcome;
use crate::sim::simulation::{simulate_in, RunOptions, StopRule, Workspace};
use argmin::core::{CostFunction, Error as ArgminError, Executor, State};
use argmin::solver::neldermead::NelderMead;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha12Rng;
use serde::Serialize;
use toml::{Table, Value};

/// SD of the hinge on an outcome observation: the share of the limit (CoP usage)
/// over which a wrong outcome costs one z-score. Our choice: 10 % of the foot.
pub const OUTCOME_MARGIN_SD: f64 = 0.1;

/// What was observed in a case.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Observable {
    /// The outcome: balanced (feet flat) or lost balance.
    Outcome,
    /// Foot-off time \[s\].
    FootOffS,
    /// Largest recoverable lean in lean-and-release \[deg\].
    LargestRecoverableLeanDeg,
    /// Static lean limit \[deg\].
    StaticLeanLimitDeg,
    /// Torque onset after release \[s\].
    TorqueOnsetS,
    /// Peak ankle torque in the recovery from the largest lean \[N·m\].
    PeakTorqueNm,
    /// Peak rate of rise of the ankle torque in that recovery \[N·m/s\].
    TorqueRateNmps,
}

/// All observables, with their names in dataset files.
pub const OBSERVABLES: [(&str, Observable); 7] = [
    ("outcome", Observable::Outcome),
    ("foot_off_s", Observable::FootOffS),
    (
        "largest_recoverable_lean_deg",
        Observable::LargestRecoverableLeanDeg,
    ),
    ("static_lean_limit_deg", Observable::StaticLeanLimitDeg),
    ("torque_onset_s", Observable::TorqueOnsetS),
    ("peak_torque_nm", Observable::PeakTorqueNm),
    ("torque_rate_nmps", Observable::TorqueRateNmps),
];

impl Observable {
    /// The name used in dataset files.
    pub fn name(self) -> &'static str {
        OBSERVABLES
            .iter()
            .find(|(_, o)| *o == self)
            .map(|(n, _)| *n)
            .expect("every observable is listed")
    }
}

/// Whether a case is fitted or only checked.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Role {
    /// In the objective.
    Fit,
    /// Reported, never fitted.
    Check,
}

/// One observation of a case.
#[derive(Debug, Clone, PartialEq)]
pub struct Case {
    /// Name.
    pub name: String,
    /// The merged scenario table (preset and overlay applied).
    pub scenario: Table,
    /// What was observed.
    pub observable: Observable,
    /// The observed value (for [`Observable::Outcome`]: 1 lost balance, 0 balanced).
    pub value: f64,
    /// Its SD (for an outcome, [`OUTCOME_MARGIN_SD`] unless given).
    pub sd: f64,
    /// Weight in the objective.
    pub weight: f64,
    /// Fitted or checked.
    pub role: Role,
    /// Where the observation comes from.
    pub citation: String,
}

/// A free key of the fit, its box and its prior.
#[derive(Debug, Clone, PartialEq)]
pub struct FreeKey {
    /// Dotted scenario key, e.g. `model.gain_per_mgl`.
    pub key: String,
    /// Lower end of the box.
    pub lo: f64,
    /// Upper end of the box.
    pub hi: f64,
    /// Prior (mean, SD); `None`: flat within the box.
    pub prior: Option<(f64, f64)>,
}

/// A calibration dataset.
#[derive(Debug, Clone, PartialEq)]
pub struct Dataset {
    /// The cases.
    pub cases: Vec<Case>,
    /// The free keys the dataset's own `[fit]` table names (a default for `--fit`).
    pub fit: Vec<FreeKey>,
    /// Number of Nelder–Mead starts.
    pub starts: usize,
    /// Seed of the random starts.
    pub seed: u64,
    /// Iteration cap per start.
    pub max_iters: u64,
}

/// The model's prediction for one case.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Prediction {
    /// Case name.
    pub name: String,
    /// Observable name.
    pub observable: &'static str,
    /// Observed value.
    pub observed: f64,
    /// Its SD.
    pub sd: f64,
    /// Predicted value (NaN where it does not exist, e.g. no foot-off).
    pub predicted: f64,
    /// Residual over SD (for outcomes, the hinge on the CoP margin).
    pub z: f64,
    /// Fitted or checked.
    pub role: Role,
    /// Weight.
    pub weight: f64,
}

/// Sets each key to its value on a merged scenario table and resolves it.
pub fn scenario_with(
    table: &Table,
    keys: &[FreeKey],
    values: &[f64],
) -> Result<crate::Scenario, FileError> {
    let mut t = table.clone();
    for (k, v) in keys.iter().zip(values) {
        Override {
            key: k.key.clone(),
            value: Value::Float(*v),
        }
        .apply(&mut t)?;
    }
    Ok(resolve_table(&t, None)?.scenario)
}

/// Evaluates one case at the given key values.
pub fn predict(
    ws: &mut Workspace,
    case: &Case,
    keys: &[FreeKey],
    values: &[f64],
) -> Result<Prediction, CalibrationError> {
    predict_cached(ws, &mut Vec::new(), case, keys, values)
}

/// Lean-and-release results already computed at this point, by resolved scenario:
/// several observations of one experiment share one run of the protocol.
type ReleaseCache = Vec<(crate::Scenario, crate::batch::release::ReleaseReport)>;

fn predict_cached(
    ws: &mut Workspace,
    cache: &mut ReleaseCache,
    case: &Case,
    keys: &[FreeKey],
    values: &[f64],
) -> Result<Prediction, CalibrationError> {
    let s = scenario_with(&case.scenario, keys, values)?;
    let predicted;
    let z;
    match case.observable {
        Observable::Outcome | Observable::FootOffS => {
            let options = RunOptions {
                record_trajectory: false,
                stop: StopRule::FootOff,
            };
            let r = simulate_in(ws, &s, &options)?;
            let foot_off = match r.outcome {
                Outcome::Balanced => None,
                Outcome::LostBalance { time_s, .. } | Outcome::Fell { time_s, .. } => Some(time_s),
            };
            if case.observable == Observable::Outcome {
                // The CoP (or whichever criterion) margin: usage 1 at the limit.
                let usage = r
                    .criteria
                    .iter()
                    .map(|c| c.usage_forward.max(c.usage_backward))
                    .fold(0.0, f64::max);
                // A loss of balance is past the limit by the share of the run that was
                // left: 1 at the end of the run, 2 at its start (continuous with the
                // balanced side's usage at 1).
                let usage = match foot_off {
                    Some(t) => 1.0 + ((s.duration_s - t) / s.duration_s).max(0.0),
                    None => usage,
                };
                predicted = if foot_off.is_some() { 1.0 } else { 0.0 };
                z = if case.value >= 0.5 {
                    (1.0 - usage).max(0.0) / case.sd
                } else {
                    (usage - 1.0).max(0.0) / case.sd
                };
            } else {
                // A run that keeps balance is as late as its end.
                let t = foot_off.unwrap_or(r.end_s);
                predicted = foot_off.unwrap_or(f64::NAN);
                z = (t - case.value) / case.sd;
            }
        }
        Observable::StaticLeanLimitDeg => {
            predicted = static_lean_limit_rad(&s).to_degrees();
            z = (predicted - case.value) / case.sd;
        }
        Observable::LargestRecoverableLeanDeg
        | Observable::TorqueOnsetS
        | Observable::PeakTorqueNm
        | Observable::TorqueRateNmps => {
            let r = match cache.iter().find(|(c, _)| *c == s) {
                Some((_, r)) => *r,
                None => {
                    let r = lean_release(&s)?;
                    cache.push((s.clone(), r));
                    r
                }
            };
            predicted = match case.observable {
                Observable::LargestRecoverableLeanDeg => {
                    r.largest_recoverable_lean_rad.to_degrees()
                }
                Observable::TorqueOnsetS => r.torque_onset_s,
                Observable::PeakTorqueNm => r.peak_torque_nm,
                _ => r.peak_torque_rate_nmps,
            };
            // An active torque that never passes the threshold has no onset: as late
            // as the run (a time, so only for the onset).
            let p = if case.observable == Observable::TorqueOnsetS && !predicted.is_finite() {
                s.duration_s
            } else {
                predicted
            };
            z = (p - case.value) / case.sd;
        }
    }
    Ok(Prediction {
        name: case.name.clone(),
        observable: case.observable.name(),
        observed: case.value,
        sd: case.sd,
        predicted,
        z,
        role: case.role,
        weight: case.weight,
    })
}

/// A calibration that cannot run.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CalibrationError {
    /// A case or key is wrong.
    #[error("{0}")]
    File(#[from] FileError),
    /// A case could not be simulated.
    #[error("{0}")]
    Simulation(#[from] SimulationError),
    /// A lean-and-release case could not be evaluated (no lean recovers, or the
    /// scenario is not a release test).
    #[error("{0}")]
    Release(#[from] crate::batch::release::ReleaseError),
    /// The optimiser failed.
    #[error("the optimiser failed: {0}")]
    Optimiser(String),
}

/// The objective's parts at a point.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Score {
    /// Σ w·z² over the fit cases.
    pub fit: f64,
    /// Σ ((x − μ)/σ)² over the keys with a prior.
    pub prior: f64,
    /// RMS z over the fit cases.
    pub fit_rms_z: f64,
    /// RMS z over the check cases (NaN with none).
    pub check_rms_z: f64,
}

/// Predictions and score of every case at `values`.
pub fn evaluate(
    cases: &[Case],
    keys: &[FreeKey],
    values: &[f64],
) -> Result<(Vec<Prediction>, Score), CalibrationError> {
    let mut ws = Workspace::default();
    let mut cache = ReleaseCache::new();
    let predictions = cases
        .iter()
        .map(|c| predict_cached(&mut ws, &mut cache, c, keys, values))
        .collect::<Result<Vec<_>, _>>()?;
    let rms = |role: Role| {
        let z: Vec<f64> = predictions
            .iter()
            .filter(|p| p.role == role)
            .map(|p| p.z)
            .collect();
        if z.is_empty() {
            f64::NAN
        } else {
            (z.iter().map(|z| z * z).sum::<f64>() / z.len() as f64).sqrt()
        }
    };
    let fit = predictions
        .iter()
        .filter(|p| p.role == Role::Fit)
        .map(|p| p.weight * p.z * p.z)
        .sum();
    let prior = keys
        .iter()
        .zip(values)
        .filter_map(|(k, v)| k.prior.map(|(m, s)| ((v - m) / s).powi(2)))
        .sum();
    let score = Score {
        fit,
        prior,
        fit_rms_z: rms(Role::Fit),
        check_rms_z: rms(Role::Check),
    };
    Ok((predictions, score))
}

/// The box bijection: an unconstrained u maps to lo + (hi − lo)·(1 + tanh u)/2.
fn to_box(k: &FreeKey, u: f64) -> f64 {
    k.lo + (k.hi - k.lo) * 0.5 * (1.0 + u.tanh())
}

fn from_box(k: &FreeKey, x: f64) -> f64 {
    let s = ((x - k.lo) / (k.hi - k.lo) * 2.0 - 1.0).clamp(-0.999_999, 0.999_999);
    s.atanh()
}

struct Objective<'a> {
    cases: &'a [Case],
    keys: &'a [FreeKey],
    evaluations: &'a std::sync::atomic::AtomicU64,
}

impl CostFunction for Objective<'_> {
    type Param = Vec<f64>;
    type Output = f64;

    fn cost(&self, u: &Vec<f64>) -> Result<f64, ArgminError> {
        self.evaluations
            .fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        let x: Vec<f64> = self
            .keys
            .iter()
            .zip(u)
            .map(|(k, u)| to_box(k, *u))
            .collect();
        // `cases` holds the fit cases only (filtered once, by `fit`).
        match evaluate(self.cases, self.keys, &x) {
            Ok((_, s)) if (s.fit + s.prior).is_finite() => Ok(s.fit + s.prior),
            // A point the model cannot run is as bad as can be, not an error.
            _ => Ok(f64::MAX),
        }
    }
}

/// The result of a fit.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Fit {
    /// The fitted value of each free key, in order.
    pub values: Vec<(String, f64)>,
    /// The objective at the best point.
    pub objective: f64,
    /// Every case's prediction there.
    pub predictions: Vec<Prediction>,
    /// Its score.
    pub score: Score,
    /// Objective evaluations in all.
    pub evaluations: u64,
}

/// Fits the free keys to the dataset's fit cases (`cases` overrides which).
pub fn fit(
    data: &Dataset,
    cases: &[Case],
    keys: &[FreeKey],
    progress: impl Fn(usize, usize) + Sync,
) -> Result<Fit, CalibrationError> {
    use rayon::prelude::*;
    let n = keys.len();
    let starts = data.starts.max(1);
    // The starts, drawn in order from the seed: start 0 at the prior means (or the
    // box centres), later ones at random inside the box.
    let mut rng = ChaCha12Rng::seed_from_u64(data.seed);
    let x0s: Vec<Vec<f64>> = (0..starts)
        .map(|start| {
            keys.iter()
                .map(|k| {
                    if start == 0 {
                        k.prior
                            .map_or(0.5 * (k.lo + k.hi), |(m, _)| m.clamp(k.lo, k.hi))
                    } else {
                        k.lo + (k.hi - k.lo) * (0.1 + 0.8 * rng.random::<f64>())
                    }
                })
                .collect()
        })
        .collect();
    let fit_cases: Vec<Case> = cases
        .iter()
        .filter(|c| c.role == Role::Fit)
        .cloned()
        .collect();
    let evaluations = std::sync::atomic::AtomicU64::new(0);
    let done = std::sync::atomic::AtomicUsize::new(0);
    progress(0, starts);
    // Each start is independent: they run on the thread pool, and the best is chosen
    // in start order, so the result does not depend on the thread count.
    let results: Vec<Result<(f64, Vec<f64>), CalibrationError>> = x0s
        .par_iter()
        .map(|x0| {
            let u0: Vec<f64> = keys.iter().zip(x0).map(|(k, x)| from_box(k, *x)).collect();
            // The initial simplex: u0 and one step of 0.5 (a quarter of the box near
            // its centre) along each axis.
            let mut simplex = vec![u0.clone()];
            for i in 0..n {
                let mut v = u0.clone();
                v[i] += if v[i] > 0.0 { -0.5 } else { 0.5 };
                simplex.push(v);
            }
            let solver = NelderMead::new(simplex)
                .with_sd_tolerance(1e-9)
                .map_err(|e| CalibrationError::Optimiser(e.to_string()))?;
            let objective = Objective {
                cases: &fit_cases,
                keys,
                evaluations: &evaluations,
            };
            let result = Executor::new(objective, solver)
                .configure(|s| s.max_iters(data.max_iters))
                .run()
                .map_err(|e| CalibrationError::Optimiser(e.to_string()))?;
            let state = result.state();
            let cost = state.get_best_cost();
            let u = state.get_best_param().cloned().unwrap_or(u0);
            let k = done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
            progress(k, starts);
            Ok((cost, u))
        })
        .collect();
    let mut best: Option<(f64, Vec<f64>)> = None;
    for r in results {
        let (cost, u) = r?;
        if best.as_ref().is_none_or(|(c, _)| cost < *c) {
            best = Some((cost, u));
        }
    }
    let (objective, u) = best.expect("at least one start");
    let x: Vec<f64> = keys.iter().zip(&u).map(|(k, u)| to_box(k, *u)).collect();
    let (predictions, score) = evaluate(cases, keys, &x)?;
    Ok(Fit {
        values: keys.iter().map(|k| k.key.clone()).zip(x).collect(),
        objective,
        predictions,
        score,
        evaluations: evaluations.into_inner(),
    })
}

/// Leave-one-out: each fit case is left out in turn, the rest refitted, and the
/// left-out case predicted. Returns one prediction per fit case.
pub fn cross_validate(
    data: &Dataset,
    keys: &[FreeKey],
    mut progress: impl FnMut(usize, usize),
) -> Result<Vec<Prediction>, CalibrationError> {
    let fit_idx: Vec<usize> = (0..data.cases.len())
        .filter(|&i| data.cases[i].role == Role::Fit)
        .collect();
    let mut out = Vec::new();
    for (j, &i) in fit_idx.iter().enumerate() {
        progress(j, fit_idx.len());
        let rest: Vec<Case> = data
            .cases
            .iter()
            .enumerate()
            .filter(|(k, c)| *k != i && c.role == Role::Fit)
            .map(|(_, c)| c.clone())
            .collect();
        let f = fit(data, &rest, keys, |_, _| {})?;
        let x: Vec<f64> = f.values.iter().map(|(_, v)| *v).collect();
        out.push(predict(
            &mut Workspace::default(),
            &data.cases[i],
            keys,
            &x,
        )?);
    }
    progress(fit_idx.len(), fit_idx.len());
    Ok(out)
}
