//! Runs the benchmark's balanced 5 s delayed-PD case N times, for profilers:
//! `valgrind --tool=callgrind target/release/examples/profile_case 200`.
use upright::{reference, simulate_in, RunOptions, StopRule, Workspace};
fn main() {
    let n: usize = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(1000);
    let s = reference::delayed_pd_balanced();
    let mut ws = Workspace::default();
    let opts = RunOptions {
        record_trajectory: false,
        stop: StopRule::AllCriteria,
    };
    let mut acc = 0.0;
    for _ in 0..n {
        acc += simulate_in(&mut ws, &s, &opts)
            .unwrap()
            .peaks
            .theta_rad
            .max
            .value;
    }
    println!("{acc}");
}
