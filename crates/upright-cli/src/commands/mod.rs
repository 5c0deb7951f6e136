//! One module per subcommand.

pub mod check;
pub mod presets;
pub mod reproduce;
pub mod simulate;
