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
    /// Example: upright simulate crates/upright/presets/default.toml --set passenger.facing=backward --plot figs
    Simulate(SimulateArgs),
    /// Reproduce a published study's cases with its model, and compare.
    ///
    /// Example: upright reproduce report-2021 --plot report-figs
    Reproduce(ReproduceArgs),
    /// List the built-in passengers, profiles and scenarios.
    Presets,
    /// List every scenario key: type, unit, valid range, default, source and meaning.
    ///
    /// Example: upright keys --section profile
    Keys(KeysArgs),
    /// Validate a scenario file, with its `--set` overrides applied as `simulate`
    /// would apply them, without running it.
    ///
    /// Example: upright check crates/upright/presets/default.toml
    Check(CheckArgs),
    /// Run a full grid over scenario keys; one CSV row per case (on the built-in
    /// default scenario without a file).
    ///
    /// Example: upright sweep crates/upright/presets/default.toml --vary profile.peak_mps2=-1:-3:21 --vary controller.delay_s=0.08,0.1,0.15 --output sweep.csv --plot figs
    Sweep(SweepArgs),
    /// Monte-Carlo passengers from the scenario's `[population]` table (or the
    /// documented defaults; the built-in default scenario without a file): per-case
    /// rows and the share who lose balance, by group.
    ///
    /// Example: upright population crates/upright/presets/default.toml --n 100000 --seed 1 --output people.csv
    Population(PopulationArgs),
    /// The safe operating envelope: for each jerk, the largest peak braking and
    /// acceleration (facing forward and backward) that keeps balance.
    /// The scenario's profile must be a trapezoid or a preset pulse (the built-in
    /// default scenario without a file).
    ///
    /// Example: upright envelope crates/upright/presets/default.toml --jerk 1:12:12 --population 0.95 --group female-60+ --plot figs
    Envelope(EnvelopeArgs),
    /// The lean-and-release test (Robinovitch et al. 2002): the largest forward lean
    /// a released passenger recovers from with the ankles alone, and the torque's
    /// onset, peak and rate there. Without a file, the built-in `lean-release`
    /// preset; a file without a held start (`initial.ankle_torque_nm`) has its
    /// `[model]` run in that preset.
    ///
    /// Example: upright release --set passenger.preset=female-50th --json
    Release(ReleaseArgs),
    /// Fit scenario keys (the human model) to a calibration dataset; prints the
    /// per-case table and scores, and writes the fitted model as a scenario overlay.
    ///
    /// Example: upright calibrate data/calibration/default.toml --output calibrated.toml
    Calibrate(CalibrateArgs),
    /// Scan fleet logs (telematics CSV, one or many vehicles): find the events where
    /// the acceleration departs from its running baseline, simulate standing
    /// passengers through each, and rank vehicles, drivers and routes by the events
    /// per hour that would throw more than a share of them (docs/scan.md).
    ///
    /// Example: upright scan day/*.csv --output events.csv --summary ranked.csv --report report.html --population 1000
    Scan(ScanArgs),
}

/// Overrides of scenario keys, shared by every command that loads a scenario.
#[derive(Debug, Clone, Default, clap::Args)]
pub struct SetArgs {
    /// Override a scenario key (`upright keys` lists them); repeatable. Read as TOML
    /// (`2.5`, `"x"`, `["cop"]`, `true`), a bare word otherwise. Example: --set passenger.facing=backward --set profile.peak_mps2=-2.0
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
}

/// The scenario a command starts from: an optional file and overrides of its keys.
#[derive(Debug, Clone, Default, clap::Args)]
pub struct ScenarioArgs {
    /// Scenario file (TOML). Without one, the command's built-in scenario (its
    /// description says which; usually crates/upright/presets/default.toml).
    #[arg(id = "scenario", value_name = "SCENARIO")]
    pub file: Option<PathBuf>,
    #[command(flatten)]
    pub overrides: SetArgs,
}

/// Arguments of `upright keys`.
#[derive(Debug, clap::Args)]
pub struct KeysArgs {
    /// Only the keys of this section (`passenger`, `profile`, …; `top` for the top
    /// level). Example: --section model
    #[arg(long, value_name = "SECTION")]
    pub section: Option<String>,
    /// Print the Markdown table that docs/scenario-format.md holds.
    #[arg(long)]
    pub markdown: bool,
}

/// Arguments of `upright release`.
#[derive(Debug, clap::Args)]
pub struct ReleaseArgs {
    /// A file with a held start (`initial.ankle_torque_nm`); a file without one has
    /// its `[model]` run in the `lean-release` preset.
    #[command(flatten)]
    pub scenario: ScenarioArgs,
    /// Print the result as one JSON object.
    #[arg(long)]
    pub json: bool,
}

/// Arguments of `upright calibrate`.
#[derive(Debug, clap::Args)]
pub struct CalibrateArgs {
    /// Calibration dataset (TOML, docs/calibration.md). Example: data/calibration/default.toml
    pub dataset: PathBuf,
    /// A free key and its box, KEY=LO:HI; repeatable; replaces the dataset's own
    /// `[fit]` table. Example: --fit model.gain_per_mgl=1:5
    #[arg(long, value_name = "KEY=LO:HI")]
    pub fit: Vec<String>,
    /// Write the fitted keys as a scenario overlay (TOML) that every command takes
    /// as its scenario file. Example: --output calibrated.toml
    #[arg(long, value_name = "FILE.toml")]
    pub output: Option<PathBuf>,
    /// Also run leave-one-out cross-validation over the fit cases.
    #[arg(long)]
    pub cross_validate: bool,
    /// Print the result as one JSON object.
    #[arg(long)]
    pub json: bool,
}

/// Options shared by the sweep commands: threads, output, figures.
#[derive(Debug, clap::Args)]
pub struct RunArgs {
    /// Write the rows as CSV to this file (written to a temporary file, renamed
    /// when done); stdout when absent. Example: --output sweep.csv
    #[arg(long, value_name = "FILE.csv")]
    pub output: Option<PathBuf>,
    /// Write the figures (SVG and PNG) into this directory. Example: --plot figs
    #[arg(long, value_name = "DIR")]
    pub plot: Option<PathBuf>,
    /// Worker threads; default: all cores. Results do not depend on it. Example: --threads 2
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u16).range(1..))]
    pub threads: Option<u16>,
}

/// Arguments of `upright sweep`.
#[derive(Debug, clap::Args)]
pub struct SweepArgs {
    #[command(flatten)]
    pub scenario: ScenarioArgs,
    /// A varied key: KEY=START:END:COUNT (COUNT values, both ends included) or
    /// KEY=v1,v2,v3; repeatable, the grid is every combination. Keys are the dotted
    /// scenario keys of --set. Example: --vary profile.peak_mps2=-1:-3:21
    #[arg(long, value_name = "KEY=VALUES")]
    pub vary: Vec<String>,
    /// Run a grid of more than 1,000,000 cases.
    #[arg(long)]
    pub yes: bool,
    /// Benchmark mode: run the cases of a Python-peer case file (bench/peers/README.md)
    /// instead of a grid, and write the peers' result format. Example: --cases /tmp/cases.csv
    #[arg(long, value_name = "FILE.csv", conflicts_with_all = ["vary", "scenario", "set"])]
    pub cases: Option<PathBuf>,
    /// With --cases: use this integration step instead of the file's time_step_s. Example: --time-step 0.005
    #[arg(long, value_name = "S", requires = "cases")]
    pub time_step: Option<f64>,
    #[command(flatten)]
    pub run: RunArgs,
}

/// Arguments of `upright population`.
#[derive(Debug, clap::Args)]
pub struct PopulationArgs {
    #[command(flatten)]
    pub scenario: ScenarioArgs,
    /// Number of passengers. Example: --n 100000
    #[arg(long, default_value_t = 10_000)]
    pub n: u64,
    /// Random seed; passenger i is drawn from its own stream (seed, i). Example: --seed 7
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Draw only from these groups (repeatable), e.g. --group female-60+ --group male-60+
    #[arg(long, value_name = "NAME")]
    pub group: Vec<String>,
    /// Also write the summary (share who lose balance per group, quantiles) as CSV. Example: --summary summary.csv
    #[arg(long, value_name = "FILE.csv")]
    pub summary: Option<PathBuf>,
    /// Run more than 1,000,000 passengers.
    #[arg(long)]
    pub yes: bool,
    #[command(flatten)]
    pub run: RunArgs,
}

/// Arguments of `upright envelope`.
#[derive(Debug, clap::Args)]
pub struct EnvelopeArgs {
    #[command(flatten)]
    pub scenario: ScenarioArgs,
    /// Jerks to evaluate, START:END:COUNT in m/s³. Example: --jerk 1:12:12
    #[arg(long, value_name = "START:END:COUNT")]
    pub jerk: String,
    /// Keep this share of a population balanced (0 < SHARE ≤ 1) instead of the
    /// scenario's one passenger. Example: --population 0.95
    #[arg(long, value_name = "SHARE")]
    pub population: Option<f64>,
    /// With --population: passengers in the fixed sample. Example: --n 500
    #[arg(long, default_value_t = 500, requires = "population")]
    pub n: u64,
    /// With --population: random seed of the sample. Example: --seed 7
    #[arg(long, default_value_t = 1, requires = "population")]
    pub seed: u64,
    /// With --population: draw only from these groups (repeatable). Example: --group female-60+
    #[arg(long, value_name = "NAME", requires = "population")]
    pub group: Vec<String>,
    /// Largest peak acceleration searched, in m/s². Example: --max-peak 8
    #[arg(long, default_value_t = 6.0, value_name = "M/S²")]
    pub max_peak: f64,
    /// Search the largest safe lateral acceleration instead: the pulse (the base
    /// trapezoid's onset and hold) goes into `[lateral]`, pushing the floor to the
    /// vehicle's left and right, with no longitudinal acceleration.
    #[arg(long)]
    pub lateral: bool,
    /// Search more than 1,000,000 curve points × passengers.
    #[arg(long)]
    pub yes: bool,
    #[command(flatten)]
    pub run: RunArgs,
}

/// Arguments of `upright simulate`.
#[derive(Debug, clap::Args)]
pub struct SimulateArgs {
    #[command(flatten)]
    pub scenario: ScenarioArgs,
    /// Print the summary as one JSON object on stdout, and nothing else there.
    #[arg(long)]
    pub json: bool,
    /// Write the trajectory as CSV. Example: --trajectory out/run.csv
    #[arg(long, value_name = "FILE.csv")]
    pub trajectory: Option<PathBuf>,
    /// Write the figures (SVG and PNG) into this directory. Example: --plot figs
    #[arg(long, value_name = "DIR")]
    pub plot: Option<PathBuf>,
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
    /// Checked as `simulate` would apply them.
    #[command(flatten)]
    pub overrides: SetArgs,
}

/// Arguments of `upright scan`.
#[derive(Debug, clap::Args)]
pub struct ScanArgs {
    /// Fleet logs (CSV, or `.parquet` in a build with the `parquet` feature; columns
    /// in docs/scan.md: time, longitudinal acceleration, optional lateral
    /// acceleration, speed and vehicle/trip/driver/route IDs).
    #[arg(value_name = "LOG", required = true)]
    pub logs: Vec<PathBuf>,
    /// Write one row per event as CSV to this file; stdout when absent. Example: --output events.csv
    #[arg(long, value_name = "FILE.csv")]
    pub output: Option<PathBuf>,
    /// Write the ranked summary (by vehicle, trip, driver, route, and the fleet) as CSV. Example: --summary ranked.csv
    #[arg(long, value_name = "FILE.csv")]
    pub summary: Option<PathBuf>,
    /// Write a self-contained HTML report (opens offline). Example: --report report.html
    #[arg(long, value_name = "FILE.html")]
    pub report: Option<PathBuf>,
    /// The scenario the passengers come from (model, criteria, step; its profile is
    /// replaced by each event). Default: the built-in default. Example: --scenario my-model.toml
    #[arg(long, value_name = "SCENARIO.toml")]
    pub scenario: Option<PathBuf>,
    #[command(flatten)]
    pub overrides: SetArgs,
    /// Facings of the default passengers (both 50th-percentile sexes at each),
    /// comma-separated: forward, backward, or an angle in degrees from the vehicle's
    /// forward axis, counter-clockwise (90: facing the left wall). Example: --facing forward,90
    #[arg(long, value_delimiter = ',', default_value = "forward,backward", value_parser = parse_facing)]
    pub facing: Vec<String>,
    /// Also simulate this many passengers drawn from the scenario's population at
    /// every event (the same passengers at each); 0: none. Example: --population 1000
    #[arg(long, value_name = "N", default_value_t = 0)]
    pub population: u64,
    /// With --population: random seed. Example: --seed 7
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// With --population: draw only from these groups (repeatable). Example: --group female-60+
    #[arg(long, value_name = "NAME")]
    pub group: Vec<String>,
    /// An event counts in "events per hour over the threshold" when it throws more
    /// than this share of standing passengers (the population's share with
    /// --population, else the default passengers'). Example: --threshold-share 0.25
    #[arg(long, value_name = "SHARE", default_value_t = 0.1)]
    pub threshold_share: f64,
    /// Departure from the running baseline that starts an event, in m/s². Example: --threshold 0.8
    #[arg(long, value_name = "M/S²", default_value_t = upright::batch::THRESHOLD_DEFAULT_MPS2)]
    pub threshold: f64,
    /// Longest step between samples inside one segment, in s: a longer gap cuts the
    /// log there (filters and baseline restart). Raise it for a log sampled more
    /// slowly than every 0.5 s, e.g. 1 Hz GPS speed. Example: --max-gap 1.5
    #[arg(long, value_name = "S", default_value_t = upright::batch::MAX_GAP_DEFAULT_S)]
    pub max_gap: f64,
    /// Worker threads; default: all cores. Results do not depend on it. Example: --threads 2
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u16).range(1..))]
    pub threads: Option<u16>,
}

/// A `--facing` value: `forward`, `backward` or a finite angle in degrees.
fn parse_facing(v: &str) -> Result<String, String> {
    match v {
        "forward" | "backward" => Ok(v.to_string()),
        _ => match v.parse::<f64>() {
            Ok(d) if d.is_finite() => Ok(v.to_string()),
            _ => Err(format!(
                "`{v}` is not a facing: use forward, backward, or an angle in degrees such as 90"
            )),
        },
    }
}
