use upright::*;
fn main() {
    for name in [
        "bus-brake-1.0",
        "bus-brake-2.5",
        "bus-accel-1.5",
        "bus-accel-3.0",
        "report-low",
        "report-high",
    ] {
        for facing in [Facing::Forward, Facing::Backward] {
            let mut s = Scenario::new(
                Passenger::male_50th(),
                profile::ProfilePreset::find(name).unwrap().profile(),
            );
            s.passenger.facing = facing;
            s.criteria = Criteria::new(&[
                Criterion::Angle,
                Criterion::Cop,
                Criterion::Xcom,
                Criterion::Torque,
            ]);
            let r = simulate(
                &s,
                &RunOptions {
                    record_trajectory: true,
                    stop: StopRule::AllCriteria,
                },
            )
            .unwrap();
            let cs: Vec<String> = r
                .criteria
                .iter()
                .map(|c| {
                    format!(
                        "{}={:?}",
                        c.criterion.name(),
                        c.crossing.map(|x| (x.time_s, x.direction.name()))
                    )
                })
                .collect();
            println!(
                "{name} {:?}: {:?} end {} {:?} peakθ {:.2}° | {}",
                facing,
                r.outcome,
                r.end_s,
                r.end_reason,
                r.peaks.theta_rad.peak_abs().value.to_degrees(),
                cs.join(" ")
            );
        }
    }
}
