//! Runs a reference case N times, for profilers and instruction counts:
//! `valgrind --tool=callgrind target/release/examples/profile_case 200` (the
//! benchmark's balanced 5 s delayed-PD case), or with `foot-off` as the second
//! argument the hard-braking case stopped at foot-off (the typical sweep case).
use upright::{reference, simulate_in, RunOptions, StopRule, Workspace};

fn main() {
    let mut args = std::env::args().skip(1);
    let n: usize = args.next().and_then(|a| a.parse().ok()).unwrap_or(1000);
    let foot_off = args.next().as_deref() == Some("foot-off");
    let (s, stop) = if foot_off {
        (reference::delayed_pd_braking(), StopRule::FootOff)
    } else {
        (reference::delayed_pd_balanced(), StopRule::AllCriteria)
    };
    let mut ws = Workspace::default();
    let opts = RunOptions {
        record_trajectory: false,
        stop,
    };
    let mut acc = 0.0;
    for _ in 0..n {
        acc += simulate_in(&mut ws, &s, &opts).unwrap().end_s;
    }
    println!("{acc}");
}
