//! One module per subcommand.

pub mod check;
pub mod envelope;
pub mod population;
pub mod presets;
pub mod reproduce;
pub mod simulate;
pub mod sweep;
