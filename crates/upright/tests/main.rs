//! upright's integration tests: one binary, one module per concern.
//!
//! - `physics`: closed-form limits, conservation laws and symmetries the model must
//!   obey whatever its parameters (these cannot be tuned to pass).
//! - `accuracy`: convergence order and agreement with a much finer reference.
//! - `behaviour`: controllers, criteria, profiles and outputs do what their docs say.
//! - `validation`: bad input is refused with the field, the value and the fix.
//! - `faults`: inputs that used to give silently wrong or misleading results.

mod accuracy;
mod agreement;
mod behaviour;
mod calibration;
mod common;
mod faults;
mod physics;
mod physiology;
mod properties;
mod registry;
mod sweep;
mod validation;
