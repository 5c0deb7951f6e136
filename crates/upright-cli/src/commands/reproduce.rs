//! `upright reproduce report-2021`: the report's Table 5.1 cases, run with the
//! report's model (corrected equation of motion) and with upright's defaults.

use crate::args::ReproduceArgs;
use crate::error::CliResult;
use crate::plot::{write_figures, FigureInput};
use anyhow::Context;
use serde::Serialize;
use upright::files::load_str;
use upright::model::ScenarioPreset;
use upright::model::TABLE_5_1;
use upright::{simulate, Criteria, Criterion, RunOptions, Scenario, SimulationResult, StopRule};

/// One model's answer for a case.
#[derive(Debug, Serialize)]
struct Prediction {
    foot_off_s: Option<f64>,
    criterion: Option<&'static str>,
    direction: Option<&'static str>,
    peak_theta_deg: f64,
}

impl Prediction {
    fn of(r: &SimulationResult) -> Prediction {
        let (foot_off_s, criterion, direction) = r.outcome.parts();
        Prediction {
            foot_off_s,
            criterion,
            direction,
            peak_theta_deg: r.peaks.theta_rad.peak_abs().value.to_degrees(),
        }
    }

    fn cell(&self) -> String {
        match (self.foot_off_s, self.criterion) {
            (Some(t), Some(c)) => format!("{t:.3} s {c}"),
            _ => format!("kept ({:+.1}°)", self.peak_theta_deg),
        }
    }
}

/// One row of the reproduced table.
#[derive(Debug, Serialize)]
struct Row {
    case: &'static str,
    profile: &'static str,
    facing: &'static str,
    upright_report_model: Prediction,
    upright_report_model_with_cop: Prediction,
    upright_default_model: Prediction,
    report_model_s: f64,
    volunteer_s: f64,
}

fn run_one(s: &Scenario, record: bool) -> CliResult<SimulationResult> {
    Ok(simulate(
        s,
        &RunOptions {
            record_trajectory: record,
            stop: StopRule::AllCriteria,
        },
    )?)
}

fn diff(t: Option<f64>, reference: f64) -> String {
    t.map_or("—".into(), |t| format!("{:+.3}", t - reference))
}

/// Runs the command.
pub fn run(args: &ReproduceArgs) -> CliResult {
    let record = !args.no_plot;
    if record {
        crate::output::atomic::check_dir("--plot", &args.plot)?;
    }
    let mut rows = Vec::new();
    for case in TABLE_5_1 {
        let preset =
            ScenarioPreset::find(case.scenario).expect("Table 5.1 cases are built-in scenarios");
        let loaded = load_str(preset.toml, None, &[])?;
        let report = run_one(&loaded.scenario, record)?;
        let mut with_cop = loaded.scenario.clone();
        with_cop.criteria = Criteria {
            enabled: Criteria::new(&[Criterion::Angle, Criterion::Cop]).enabled,
            ..with_cop.criteria
        };
        let report_cop = run_one(&with_cop, false)?;
        let default = Scenario::new(
            loaded.scenario.passenger.clone(),
            loaded.scenario.profile.clone(),
        );
        let default_run = run_one(&default, record)?;
        if record {
            for (stem, scenario, result) in [
                (case.scenario.to_string(), &loaded.scenario, &report),
                (
                    format!("{}-default-model", case.scenario),
                    &default,
                    &default_run,
                ),
            ] {
                let input = FigureInput {
                    label: &stem,
                    scenario,
                    result,
                    measured_foot_off_s: Some(case.volunteer_s),
                };
                write_figures(&args.plot, &stem, &input)
                    .with_context(|| format!("writing figures to {}", args.plot.display()))?;
            }
        }
        rows.push(Row {
            case: case.scenario,
            profile: case.profile,
            facing: case.facing,
            upright_report_model: Prediction::of(&report),
            upright_report_model_with_cop: Prediction::of(&report_cop),
            upright_default_model: Prediction::of(&default_run),
            report_model_s: case.report_model_s,
            volunteer_s: case.volunteer_s,
        });
    }
    if args.json {
        outln!(
            "{}",
            serde_json::to_string_pretty(&rows).context("serialising the table")?
        )?;
        return Ok(());
    }
    outln!("Reproducing Table 5.1 of Gurram, Gebel & Poojary (2021), \"Model of a standing bus passenger\".")?;
    outln!("NOTE: the report's acceleration pulses are not in its text. upright runs RECONSTRUCTED pulses")?;
    outln!("(presets report-low and report-high; see docs/reproduction.md), so differences include the reconstruction.")?;
    outln!("Columns: upright with the report's model (50 N·m/deg ankle, its controller, its 10°/8° angle rule),")?;
    outln!("the same with the foot's CoP limit added, upright's default literature model, then the report's")?;
    outln!(
        "published model time and the volunteer time; Δ = upright (report's model) − volunteer.\n"
    )?;
    outln!(
        "{:<12} {:<7} {:>18} {:>18} {:>18} {:>8} {:>9} {:>8} {:>8}",
        "profile",
        "facing",
        "upright report",
        "report + cop",
        "upright default",
        "report",
        "volunteer",
        "Δ",
        "Δ report"
    )?;
    for r in &rows {
        outln!(
            "{:<12} {:<7} {:>18} {:>18} {:>18} {:>7.3}s {:>8.3}s {:>8} {:>8}",
            format!("{} profile", r.profile),
            r.facing,
            r.upright_report_model.cell(),
            r.upright_report_model_with_cop.cell(),
            r.upright_default_model.cell(),
            r.report_model_s,
            r.volunteer_s,
            diff(r.upright_report_model.foot_off_s, r.volunteer_s),
            format!("{:+.3}", r.report_model_s - r.volunteer_s),
        )?;
    }
    outln!("\n\"kept\": no foot-off within the run; the signed peak tilt is shown instead.")?;
    if record {
        outln!("Figures: {}", args.plot.display())?;
    }
    Ok(())
}
