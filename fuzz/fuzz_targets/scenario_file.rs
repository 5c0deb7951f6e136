//! Arbitrary text as a scenario file: loading must return `Ok` or a `FileError`,
//! and a loaded scenario must simulate to an outcome or a clean `SimulationError`,
//! never a panic, and never a NaN or an infinity in the outcome or the peaks.
#![no_main]

use libfuzzer_sys::fuzz_target;
use upright::{simulate, Outcome, RunOptions, StopRule};

/// Cases needing more steps than this are not simulated (they would slow the fuzzer
/// without exercising anything new).
const MAX_STEPS: f64 = 20_000.0;

fuzz_target!(|text: &str| {
    let loaded = match upright::files::load_str(text, None, &[]) {
        Ok(l) => l,
        Err(e) => {
            // The message a user would see must render.
            let _ = e.to_string();
            return;
        }
    };
    let s = &loaded.scenario;
    if !(s.duration_s / s.time_step_s <= MAX_STEPS) {
        return;
    }
    let options = RunOptions {
        record_trajectory: false,
        stop: StopRule::AllCriteria,
    };
    // Err is fine (NonFinite for absurd values); a panic or a NaN is not.
    if let Ok(r) = simulate(s, &options) {
        if let Outcome::LostBalance { time_s, .. } = r.outcome {
            assert!(time_s.is_finite(), "foot-off time {time_s}");
        }
        assert!(r.end_s.is_finite(), "end {}", r.end_s);
        let p = &r.peaks;
        for range in [
            &p.theta_rad,
            &p.ankle_torque_nm,
            &p.torque_demand_nm,
            &p.cop_m,
            &p.xcom_m,
        ] {
            assert!(
                range.max.value.is_finite() && range.min.value.is_finite(),
                "{p:?}"
            );
        }
    }
});
