//! Runs N default-population cases (stopped at foot-off) through the lane engine on
//! one thread, for profilers and cycle counts: `perf stat -e cycles:u,instructions:u
//! target/release/examples/lanes_cases PATH WIDTH N PROFILE`, PATH one of `avx512`,
//! `avx2`, `portable`, `off` (the scalar engine), PROFILE `brake-2.5` (the default,
//! mostly foot-off cases) or `brake-1.0` (normal braking) or `gentle` (−0.4 m/s²: a
//! third of the passengers keep balance for the whole 5 s, the others lose it).
//! Prints the number of model steps taken, for cycles per lane-step.
use upright::files::load_str;
use upright::{simulate_many, LaneWorkspace, Lanes, Population, Scenario, StopRule};

fn main() {
    let mut args = std::env::args().skip(1);
    let path = Lanes::parse(&args.next().unwrap_or_else(|| "auto".into())).unwrap();
    let width: usize = args.next().and_then(|a| a.parse().ok()).unwrap_or(8);
    let n: u64 = args.next().and_then(|a| a.parse().ok()).unwrap_or(10_000);
    let text = match args.next().as_deref() {
        Some("brake-1.0") => "[profile]\nkind = \"preset\"\nname = \"bus-brake-1.0\"\n",
        Some("gentle") => GENTLE,
        _ => "",
    };
    let base = load_str(text, None, &[]).unwrap().scenario;
    let population = Population::default();
    let scenarios: Vec<Scenario> = (0..n)
        .map(|i| population.draw(1, i).scenario(&base))
        .collect();
    let (mut lost, mut end_s) = (0, 0.0);
    let mut ws = LaneWorkspace::default();
    for block in scenarios.chunks(512) {
        simulate_many(
            path,
            width,
            &mut ws,
            block,
            StopRule::FootOff,
            None,
            &mut |_, r| {
                let r = r.unwrap();
                lost += usize::from(r.outcome.foot_off_s().is_some());
                end_s += r.end_s;
            },
        );
    }
    let steps = end_s / base.time_step_s;
    println!("{n} cases, {lost} lost balance, ≈ {steps:.0} steps before the quiet-start skip");
}

/// Gentle braking: the longest runs (a third of the default population keeps
/// balance for the whole 5 s; 1,322 of 2,000 lost it in session 12).
const GENTLE: &str = "duration_s = 5.0\n[profile]\nkind = \"trapezoid\"\nonset_s = 0.5\njerk_mps3 = 3.7\npeak_mps2 = -0.4\nhold_s = 2.0\n";
