//! `upright presets`: the built-in passengers, profiles and scenarios.

use crate::error::CliResult;
use upright::model::PASSENGER_PRESETS;
use upright::model::PROFILE_PRESETS;
use upright::model::SCENARIO_PRESETS;

/// Runs the command.
pub fn run() -> CliResult {
    outln!("Passengers (passenger.preset):")?;
    for p in PASSENGER_PRESETS {
        outln!(
            "  {:<12} stature {:.3} m, CoM {:.4} m, {:.1} kg — {}",
            p.name,
            p.stature_m,
            p.com_height_m,
            p.mass_kg,
            p.source
        )?;
    }
    outln!("\nProfiles (profile.kind = \"preset\", profile.name):")?;
    for p in PROFILE_PRESETS {
        let t = &p.pulse;
        outln!(
            "  {:<14} peak {:+.2} m/s², jerk {:.1} m/s³, onset {:.2} s, hold {:.1} s — {}",
            p.name,
            t.peak_mps2,
            t.jerk_mps3,
            t.onset_s,
            t.hold_s,
            p.description
        )?;
        outln!("  {:<14} source: {}", "", p.source)?;
    }
    outln!("\nScenarios (preset = \"...\" at the top of a scenario file):")?;
    for p in SCENARIO_PRESETS {
        outln!("  {:<24} {}", p.name, p.description())?;
    }
    Ok(())
}
