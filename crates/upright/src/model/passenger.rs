//! The passenger: mass, centre-of-mass height, inertia and facing direction.
//!
//! See `docs/parameters.md` for every default and its source.

use crate::model::units::GRAVITY_MPS2;
use serde::{Deserialize, Serialize};

/// Ratio of centre-of-mass height to stature, 0.575 (the report's eq. 3.1, after
/// Aftab, Robert & Wieber 2016).
pub const COM_HEIGHT_PER_STATURE: f64 = 0.575;

/// Which way the passenger faces relative to the vehicle's travel direction.
///
/// The body-frame floor acceleration is `a_b = f·a` with `f = +1` for
/// [`Facing::Forward`] and `f = −1` for [`Facing::Backward`] (docs/model.md, eq. M2).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Facing {
    /// Facing the travel direction: braking tips the passenger forward.
    Forward,
    /// Facing against the travel direction: braking tips the passenger backward.
    Backward,
}

impl Facing {
    /// The sign `f` in `a_b = f·a`.
    pub fn sign(self) -> f64 {
        match self {
            Facing::Forward => 1.0,
            Facing::Backward => -1.0,
        }
    }

    /// The lower-case name used in files and output.
    pub fn name(self) -> &'static str {
        match self {
            Facing::Forward => "forward",
            Facing::Backward => "backward",
        }
    }
}

/// A standing passenger modelled as a single inverted pendulum about the ankle.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Passenger {
    /// Body mass M \[kg\].
    pub mass_kg: f64,
    /// Height of the centre of mass above the floor, the pendulum length L \[m\].
    pub com_height_m: f64,
    /// Stature \[m\]; used only to default the foot geometry.
    pub stature_m: f64,
    /// Moment of inertia about the centre of mass I_c \[kg·m²\]. Default M·L²/12
    /// (the report's rod term), so that I = M·L² + I_c = 13/12·M·L².
    pub inertia_com_kgm2: f64,
    /// Facing direction relative to travel.
    pub facing: Facing,
}

/// A named built-in passenger.
#[derive(Debug, Clone, Copy)]
pub struct PassengerPreset {
    /// Name used in scenario files (`passenger.preset`).
    pub name: &'static str,
    /// Stature \[m\].
    pub stature_m: f64,
    /// Centre-of-mass height \[m\].
    pub com_height_m: f64,
    /// Mass \[kg\].
    pub mass_kg: f64,
    /// Where the numbers come from.
    pub source: &'static str,
}

/// The built-in passengers.
pub const PASSENGER_PRESETS: &[PassengerPreset] = &[
    PassengerPreset {
        name: "male-50th",
        stature_m: 1.753,
        com_height_m: 1.0079,
        mass_kg: 77.3,
        source: "50th percentile male, UMTRI (Schneider et al. 1983); the report's Table 3.1",
    },
    PassengerPreset {
        name: "female-50th",
        stature_m: 1.618,
        com_height_m: 0.9303,
        mass_kg: 62.3,
        source: "50th percentile female, UMTRI (Schneider et al. 1983); the report's Table 3.1",
    },
    PassengerPreset {
        name: "report-2021",
        stature_m: 0.98 / COM_HEIGHT_PER_STATURE,
        com_height_m: 0.98,
        mass_kg: 77.8,
        source: "the report's simulation case (§5.1): L = 0.98 m, M = 77.8 kg; stature = L/0.575",
    },
];

impl PassengerPreset {
    /// Looks a preset up by name.
    pub fn find(name: &str) -> Option<&'static PassengerPreset> {
        PASSENGER_PRESETS.iter().find(|p| p.name == name)
    }

    /// The passenger this preset describes, facing forward, default inertia.
    pub fn passenger(&self) -> Passenger {
        Passenger::from_mass_and_com(self.mass_kg, self.com_height_m, self.stature_m)
    }
}

impl Passenger {
    /// A forward-facing passenger with the default inertia M·L²/12.
    pub fn from_mass_and_com(mass_kg: f64, com_height_m: f64, stature_m: f64) -> Passenger {
        Passenger {
            mass_kg,
            com_height_m,
            stature_m,
            inertia_com_kgm2: mass_kg * com_height_m * com_height_m / 12.0,
            facing: Facing::Forward,
        }
    }

    /// A forward-facing passenger from stature and mass, CoM at 0.575·stature.
    pub fn from_stature(stature_m: f64, mass_kg: f64) -> Passenger {
        Passenger::from_mass_and_com(mass_kg, COM_HEIGHT_PER_STATURE * stature_m, stature_m)
    }

    /// The 50th-percentile male (the default passenger).
    pub fn male_50th() -> Passenger {
        PASSENGER_PRESETS[0].passenger()
    }

    /// Moment of inertia about the ankle, I = M·L² + I_c \[kg·m²\].
    pub fn inertia_ankle_kgm2(&self) -> f64 {
        self.mass_kg * self.com_height_m * self.com_height_m + self.inertia_com_kgm2
    }

    /// Gravitational stiffness M·g·L \[N·m/rad\], the stiffness an ankle spring needs
    /// to hold the pendulum upright on its own ("mgh" in the literature).
    pub fn gravity_stiffness_nm_per_rad(&self) -> f64 {
        self.mass_kg * GRAVITY_MPS2 * self.com_height_m
    }
}

impl Default for Passenger {
    fn default() -> Self {
        Passenger::male_50th()
    }
}
