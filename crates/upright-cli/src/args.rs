//! Command-line arguments (clap derive). Every flag has help text and an example.

use clap::{Parser, Subcommand};
use std::path::PathBuf;

/// upright: predicts when a standing bus or tram passenger loses balance.
#[derive(Debug, Parser)]
#[command(name = "upright", version, about, long_about = None, propagate_version = true)]
pub struct Cli {
    /// What to do.
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Simulate one scenario (the built-in default when no file is given).
    ///
    /// Example: upright simulate scenarios/default.toml --set passenger.facing=backward --plot figs
    Simulate(SimulateArgs),
    /// Reproduce a published study's cases with its model, and compare.
    ///
    /// Example: upright reproduce report-2021 --plot report-figs
    Reproduce(ReproduceArgs),
    /// List the built-in passengers, profiles and scenarios.
    Presets,
    /// Validate a scenario file without running it.
    ///
    /// Example: upright check scenarios/default.toml
    Check(CheckArgs),
}

/// Arguments of `upright simulate`.
#[derive(Debug, clap::Args)]
pub struct SimulateArgs {
    /// Scenario file (TOML). Without one, the built-in default scenario
    /// (scenarios/default.toml) is run.
    pub scenario: Option<PathBuf>,
    /// Print the summary as one JSON object on stdout, and nothing else there.
    #[arg(long)]
    pub json: bool,
    /// Write the trajectory as CSV. Example: --trajectory out/run.csv
    #[arg(long, value_name = "FILE.csv")]
    pub trajectory: Option<PathBuf>,
    /// Write the figures (SVG and PNG) into this directory. Example: --plot figs
    #[arg(long, value_name = "DIR")]
    pub plot: Option<PathBuf>,
    /// Override a scenario key; repeatable. Example: --set passenger.facing=backward --set profile.peak_mps2=-2.0
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    /// Take the acceleration from a CSV file (columns time_s and accel_mps2, or
    /// accel_g / accel_kmh_per_s). Example: --profile-csv logs/bus.csv
    #[arg(long, value_name = "FILE")]
    pub profile_csv: Option<PathBuf>,
}

/// Arguments of `upright reproduce`.
#[derive(Debug, clap::Args)]
pub struct ReproduceArgs {
    /// Which study. Only `report-2021` (Gurram, Gebel & Poojary 2021, Table 5.1).
    #[arg(value_parser = ["report-2021"])]
    pub study: String,
    /// Directory for the figures of each case.
    #[arg(long, value_name = "DIR", default_value = "upright-report-2021")]
    pub plot: PathBuf,
    /// Do not write figures.
    #[arg(long)]
    pub no_plot: bool,
    /// Print the table as JSON instead.
    #[arg(long)]
    pub json: bool,
}

/// Arguments of `upright check`.
#[derive(Debug, clap::Args)]
pub struct CheckArgs {
    /// Scenario file (TOML).
    pub scenario: PathBuf,
    /// Override a scenario key; repeatable (checked as `simulate` would apply it).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
}
