//! Physical constants.
//!
//! Inside upright every quantity is SI `f64` with its unit in its name
//! (`mass_kg`, `delay_s`); degrees, g and km/h appear only where users type
//! or read numbers, converted there (`f64::to_radians`, `profile_csv`).

/// Standard gravity \[m/s²\]. The report and the issue use 9.81 m/s².
pub const GRAVITY_MPS2: f64 = 9.81;
