//! The `upright` command's glue: argument types, scenario loading, output writing
//! and figures. No physics here; it all lives in the `upright` library crate.

pub mod atomic;
pub mod plot;
