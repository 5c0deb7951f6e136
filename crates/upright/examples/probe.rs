use upright::*;
fn fo(s: &Scenario) -> Option<f64> {
    simulate(
        s,
        &RunOptions {
            record_trajectory: false,
            stop: StopRule::FootOff,
        },
    )
    .unwrap()
    .outcome
    .foot_off_s()
}
fn main() {
    let s = reference::delayed_pd_smooth();
    let tref = fo(&Scenario {
        time_step_s: 0.0003125,
        ..s.clone()
    })
    .unwrap();
    for dt in [0.02, 0.01, 0.005, 0.0025, 0.001] {
        let t = fo(&Scenario {
            time_step_s: dt,
            ..s.clone()
        })
        .unwrap();
        println!("dt {dt} t {t} err {:e}", t - tref);
    }
    let c = reference::clamped_braking();
    let r = simulate(
        &c,
        &RunOptions {
            record_trajectory: false,
            stop: StopRule::AllCriteria,
        },
    )
    .unwrap();
    println!("{:?}\n{:?}", r.outcome, r.criteria);
    let (s, ex) = reference::passive_fall();
    println!("fall {:e}", fo(&s).unwrap() - ex);
    for s in [
        reference::delayed_pd_braking(),
        reference::clamped_braking(),
    ] {
        let a = fo(&s).unwrap();
        let b = fo(&Scenario {
            time_step_s: s.time_step_s / 100.0,
            ..s.clone()
        })
        .unwrap();
        println!("fine diff {:e}", a - b);
    }
}
