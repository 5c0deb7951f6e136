//! Balance criteria: when does the passenger lose balance? A closed set, so an enum.
//!
//! Each criterion is a pair of *signals*, one per direction, that are negative while
//! the passenger keeps balance and cross zero when the criterion fires
//! (docs/criteria.md). Zero crossings are located inside the step, not rounded to it.

use serde::{Deserialize, Serialize};

/// A balance criterion.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Criterion {
    /// The report's rule: the tilt reaches a forward or backward angle limit.
    Angle,
    /// The foot can no longer transmit the ankle torque: the centre of pressure
    /// reaches the toe or the heel, and the foot starts to rotate.
    Cop,
    /// The extrapolated centre of mass (Hof 2005), in the accelerating floor's frame,
    /// leaves the base of support.
    Xcom,
    /// The total ankle torque demanded reaches the strength limit.
    Torque,
}

/// All criteria, in the order upright reports them.
pub const ALL_CRITERIA: [Criterion; 4] = [
    Criterion::Angle,
    Criterion::Cop,
    Criterion::Xcom,
    Criterion::Torque,
];

impl Criterion {
    /// Name used in files and output.
    pub fn name(self) -> &'static str {
        match self {
            Criterion::Angle => "angle",
            Criterion::Cop => "cop",
            Criterion::Xcom => "xcom",
            Criterion::Torque => "torque",
        }
    }

    /// Parses a name as written in scenario files.
    pub fn from_name(name: &str) -> Option<Criterion> {
        ALL_CRITERIA.iter().copied().find(|c| c.name() == name)
    }

    /// Index into per-criterion arrays (the order of [`ALL_CRITERIA`]).
    pub fn index(self) -> usize {
        self as usize
    }
}

/// Direction of a balance loss, relative to the way the passenger faces.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Direction {
    /// Towards the toes.
    Forward,
    /// Towards the heels.
    Backward,
}

impl Direction {
    /// Name used in files and output.
    pub fn name(self) -> &'static str {
        match self {
            Direction::Forward => "forward",
            Direction::Backward => "backward",
        }
    }
}

/// The report's forward angle limit, 10° (its §3.3).
pub const REPORT_FORWARD_LIMIT_DEG: f64 = 10.0;
/// The report's backward angle limit, 8° (its §3.3).
pub const REPORT_BACKWARD_LIMIT_DEG: f64 = 8.0;

/// Which criteria are enabled, and the angle limits.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Criteria {
    /// Enabled criteria, sorted, without repeats.
    pub enabled: Vec<Criterion>,
    /// Forward angle limit \[rad\] for [`Criterion::Angle`].
    pub forward_limit_rad: f64,
    /// Backward angle limit \[rad\] for [`Criterion::Angle`] (a positive number).
    pub backward_limit_rad: f64,
}

impl Criteria {
    /// The given criteria with the report's angle limits.
    pub fn new(enabled: &[Criterion]) -> Criteria {
        let mut enabled = enabled.to_vec();
        enabled.sort();
        enabled.dedup();
        Criteria {
            enabled,
            forward_limit_rad: REPORT_FORWARD_LIMIT_DEG.to_radians(),
            backward_limit_rad: REPORT_BACKWARD_LIMIT_DEG.to_radians(),
        }
    }

    /// Whether a criterion is enabled.
    pub fn has(&self, criterion: Criterion) -> bool {
        self.enabled.contains(&criterion)
    }
}

impl Default for Criteria {
    /// The physically grounded criterion (the foot starts to rotate: `cop`) together
    /// with the report's angle limits (`angle`), as the engine issue asks.
    fn default() -> Self {
        Criteria::new(&[Criterion::Angle, Criterion::Cop])
    }
}
