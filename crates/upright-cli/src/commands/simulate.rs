//! `upright simulate`.

use crate::args::SimulateArgs;
use crate::error::CliResult;
use crate::load::load;
use crate::output::summary::{human, Summary};
use crate::output::trajectory_csv::write_trajectory_csv;
use crate::plot::{write_figures, FigureInput};
use anyhow::Context;
use upright::{simulate, RunOptions, StopRule};

/// Runs the command.
pub fn run(args: &SimulateArgs) -> CliResult {
    let loaded = load(
        args.scenario.as_deref(),
        &args.set,
        args.profile_csv.as_deref(),
    )?;
    for w in &loaded.warnings {
        errln!("warning: {w}");
    }
    if let Some(path) = &args.trajectory {
        crate::output::atomic::check_file("--trajectory", path)?;
    }
    if let Some(dir) = &args.plot {
        crate::output::atomic::check_dir("--plot", dir)?;
    }
    let record = args.trajectory.is_some() || args.plot.is_some();
    let result = simulate(
        &loaded.scenario,
        &RunOptions {
            record_trajectory: record,
            stop: StopRule::AllCriteria,
        },
    )?;
    if let Some(path) = &args.trajectory {
        let tr = result.trajectory.as_ref().expect("recorded");
        write_trajectory_csv(path, tr)
            .with_context(|| format!("writing the trajectory to {}", path.display()))?;
    }
    if let Some(dir) = &args.plot {
        let input = FigureInput {
            label: &loaded.name,
            scenario: &loaded.scenario,
            result: &result,
            measured_foot_off_s: loaded.measured_foot_off_s,
        };
        let written = write_figures(dir, &loaded.name, &input)
            .with_context(|| format!("writing figures to {}", dir.display()))?;
        if !args.json {
            errln!("wrote {} figures to {}", written.len(), dir.display());
        }
    }
    if args.json {
        let summary = Summary::new(&loaded, &result);
        outln!(
            "{}",
            serde_json::to_string_pretty(&summary).context("serialising the summary")?
        )?;
    } else {
        out!("{}", human(&loaded, &result))?;
    }
    Ok(())
}
