//! Physical constants and unit conversions used at the edges.
//!
//! Inside upright every quantity is SI `f64` with its unit in its name
//! (`mass_kg`, `delay_s`); degrees, g and km/h appear only where users type
//! or read numbers.

/// Standard gravity \[m/s²\]. The report and the issue use 9.81 m/s².
pub const GRAVITY_MPS2: f64 = 9.81;

/// Converts degrees to radians.
pub fn deg_to_rad(deg: f64) -> f64 {
    deg.to_radians()
}

/// Converts radians to degrees.
pub fn rad_to_deg(rad: f64) -> f64 {
    rad.to_degrees()
}
