//! `upright scan` on a generated fleet (bench/fleet/fleet_gen.rs, a fixed seed):
//! every planted event is found once, every event is a real manoeuvre (no
//! phantoms in quiet driving), quiet driving alone has no event, the planted
//! events score highest; bad logs are refused with the line, column, value and
//! fix and leave no file; Ctrl-C leaves a valid truncated CSV; the report is one
//! self-contained file; peak memory does not grow with the log's length.

#[path = "../../../bench/fleet/fleet_gen.rs"]
mod fleet_gen;

use crate::{stderr_of, upright, upright_process};
use fleet_gen::{generate, FleetSpec, Manoeuvre, Rng};
use std::collections::HashMap;
use std::io::Write;
use std::path::Path;
use std::time::Duration;

fn write_fleet(path: &Path, spec: &FleetSpec) -> Vec<Manoeuvre> {
    let mut w = std::io::BufWriter::new(std::fs::File::create(path).unwrap());
    let truth = generate(spec, &mut w).unwrap();
    w.flush().unwrap();
    truth
}

/// The events CSV as maps of column → cell.
fn events(path: &Path) -> Vec<HashMap<String, String>> {
    let mut r = csv::Reader::from_path(path).unwrap();
    let header: Vec<String> = r.headers().unwrap().iter().map(String::from).collect();
    r.records()
        .map(|rec| {
            let rec = rec.unwrap();
            assert_eq!(rec.len(), header.len());
            header
                .iter()
                .cloned()
                .zip(rec.iter().map(String::from))
                .collect()
        })
        .collect()
}

fn f(e: &HashMap<String, String>, k: &str) -> f64 {
    e[k].parse().unwrap_or_else(|_| panic!("{k} = {:?}", e[k]))
}

fn overlaps(e: &HashMap<String, String>, m: &Manoeuvre) -> bool {
    e["vehicle_id"] == m.vehicle && f(e, "start_s") <= m.end_s && m.start_s <= f(e, "end_s")
}

#[test]
fn the_generated_fleet_gives_each_planted_event_once_and_no_phantom() {
    let dir = tempfile::tempdir().unwrap();
    let log = dir.path().join("fleet.csv");
    let spec = FleetSpec {
        buses: 2,
        duration_s: 1800.0,
        rate_hz: 50.0,
        planted_every_s: 400.0,
        seed: 7,
        ..FleetSpec::default()
    };
    let truth = write_fleet(&log, &spec);
    let planted: Vec<&Manoeuvre> = truth.iter().filter(|m| m.planted).collect();
    assert!(planted.len() >= 8, "{} planted", planted.len());
    let out = dir.path().join("events.csv");
    let summary = dir.path().join("ranked.csv");
    let err = stderr_of(
        upright()
            .arg("scan")
            .arg(&log)
            .arg("--output")
            .arg(&out)
            .arg("--summary")
            .arg(&summary),
        0,
    );
    // The generator's faults were seen as faults, not as events.
    assert!(
        err.contains("gap(s)") && err.contains("clock jump(s)"),
        "{err}"
    );
    let evs = events(&out);
    // Each planted event: exactly one event, braking, its peak within 15 % (the
    // 0.2 s smoothing, the grade and the noise).
    for m in &planted {
        let hits: Vec<_> = evs.iter().filter(|e| overlaps(e, m)).collect();
        assert_eq!(hits.len(), 1, "planted {m:?}: {hits:?}");
        let e = hits[0];
        assert_eq!(e["kind"], "braking");
        let peak = f(e, "peak_long_mps2") - f(e, "baseline_mps2");
        assert!(
            (peak - m.peak_mps2).abs() < 0.15 * m.peak_mps2.abs(),
            "planted {m:?}: departure {peak}"
        );
    }
    // No phantom: every event overlaps a manoeuvre of its vehicle.
    for e in &evs {
        assert!(truth.iter().any(|m| overlaps(e, m)), "phantom event: {e:?}");
    }
    // And every manoeuvre well above the threshold was found (each service stop
    // and pull-away peaks at 0.7 m/s² or more).
    for m in truth.iter().filter(|m| m.peak_mps2.abs() >= 0.7) {
        assert!(evs.iter().any(|e| overlaps(e, m)), "missed {m:?}");
    }
    // The planted events outscore every service event (the default model throws
    // everyone in both, but earlier in the harsh ones).
    let planted_risk: Vec<f64> = evs
        .iter()
        .filter(|e| planted.iter().any(|m| overlaps(e, m)))
        .map(|e| f(e, "risk_score"))
        .collect();
    let lowest_planted = planted_risk.iter().cloned().fold(f64::INFINITY, f64::min);
    let service_above = evs
        .iter()
        .filter(|e| !planted.iter().any(|m| overlaps(e, m)))
        .filter(|e| f(e, "risk_score") >= lowest_planted)
        .count();
    assert!(
        service_above <= evs.len() / 20,
        "{service_above} service events score at least the lowest planted one ({lowest_planted})"
    );
    // The summary ranks both buses and has the fleet line; its hours add up.
    let ranked = std::fs::read_to_string(&summary).unwrap();
    assert!(
        ranked.starts_with("by,id,hours,events,events_over_threshold,"),
        "{ranked}"
    );
    let fleet = ranked
        .lines()
        .find(|l| l.starts_with("fleet,all,"))
        .unwrap();
    let hours: f64 = fleet.split(',').nth(2).unwrap().parse().unwrap();
    assert!((hours - 1.0).abs() < 0.02, "{fleet}");
    let events_total: usize = fleet.split(',').nth(3).unwrap().parse().unwrap();
    assert_eq!(events_total, evs.len());
    for bus in ["bus-01", "bus-02"] {
        assert!(ranked.contains(&format!("vehicle_id,{bus},")), "{ranked}");
    }
}

#[test]
fn quiet_driving_has_no_event() {
    // Ten minutes of cruising: a grade, speed keeping of ±0.2 m/s², noise and
    // vibration, a gap and a clock jump; no manoeuvre.
    let dir = tempfile::tempdir().unwrap();
    let log = dir.path().join("quiet.csv");
    let mut w = std::io::BufWriter::new(std::fs::File::create(&log).unwrap());
    writeln!(w, "time_ms,ax_g,speed_kmh,bus_id").unwrap();
    let mut rng = Rng::new(3);
    for i in 0..60_000u64 {
        let mut t = i as f64 * 0.01;
        if i > 20_000 {
            t += 5.0; // a gap
        }
        if i > 40_000 {
            t -= 2.0; // the clock goes back
        }
        let a = 0.25 * (t / 50.0).sin()
            + 0.2 * (t / 7.0).sin()
            + 0.1 * rng.normal()
            + 0.15 * (std::f64::consts::TAU * 12.0 * t).sin();
        writeln!(w, "{:.0},{:.6},40,bus-9", t * 1000.0, a / 9.80665).unwrap();
    }
    drop(w);
    let out = dir.path().join("events.csv");
    let err = stderr_of(upright().arg("scan").arg(&log).arg("--output").arg(&out), 0);
    assert!(
        err.contains("1 gap(s)") && err.contains("1 clock jump(s)"),
        "{err}"
    );
    assert!(err.contains(" 0 events "), "{err}");
    let csv = std::fs::read_to_string(&out).unwrap();
    assert_eq!(csv.lines().count(), 1, "{csv}");
    assert!(csv.starts_with("event,log,vehicle_id,"), "{csv}");
}

/// Two real driving traces (bench/fleet/real: the 1 Hz GPS speeds of two road
/// vehicles shipped in NREL's FASTSim, differenced). At the default gap allowance
/// (0.5 s) every sample follows a gap: the scan finds nothing and says why, with
/// the fix. With `--max-gap 1.5` only the day log's five real gaps (35 s to 7.8 h)
/// cut it, and every event lies inside its log's clock, carries its trip, and
/// departs from its baseline by at least the threshold.
#[test]
fn real_traces_are_scanned_with_a_gap_allowance_above_their_sample_interval() {
    let dir = tempfile::tempdir().unwrap();
    let real = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../bench/fleet/real");
    let (tsdc, cmap) = (
        real.join("tsdc-trip-42648.csv"),
        real.join("cmap-4116880-2007-04-23.csv"),
    );
    let out = dir.path().join("events.csv");
    // With a 100 Hz log beside it, the warning still names the 1 Hz one, only.
    let fast = dir.path().join("fast.csv");
    let mut text = String::from("time_s,accel_long_mps2,vehicle_id\n");
    for i in 0..2000 {
        text.push_str(&format!("{},0.01,bus-1\n", i as f64 * 0.01));
    }
    std::fs::write(&fast, text).unwrap();
    let err = stderr_of(
        upright()
            .arg("scan")
            .args([&fast, &tsdc])
            .arg("--output")
            .arg(&out),
        0,
    );
    assert!(err.contains("300 gap(s) over 0.5 s"), "{err}");
    assert!(
        err.contains("warning: ")
            && err.contains("tsdc-trip-42648.csv: 300 of its 301 rows")
            && err.contains("--max-gap 1.5")
            && !err.contains("fast.csv:"),
        "{err}"
    );
    assert_eq!(events(&out).len(), 0);
    for bad in ["0", "-1", "nan", "inf"] {
        let err = stderr_of(
            upright()
                .arg("scan")
                .arg(&tsdc)
                .arg(format!("--max-gap={bad}"))
                .arg("--output")
                .arg(&out),
            2,
        );
        assert!(
            err.contains("--max-gap ")
                && err.contains("must be a time in s > 0")
                && err.contains("fix:"),
            "{bad}: {err}"
        );
    }
    let err = stderr_of(
        upright()
            .arg("scan")
            .args([&tsdc, &cmap])
            .args(["--max-gap", "1.5", "--output"])
            .arg(&out),
        0,
    );
    assert!(
        err.contains("7 segment(s) (5 gap(s) over 1.5 s") && !err.contains("warning:"),
        "{err}"
    );
    let evs = events(&out);
    assert!(evs.len() >= 20, "{} events: {err}", evs.len());
    let span = |path: &Path| {
        let text = std::fs::read_to_string(path).unwrap();
        let t: Vec<f64> = text
            .lines()
            .filter(|l| !l.starts_with('#') && !l.starts_with("time_s"))
            .map(|l| l.split(',').next().unwrap().parse().unwrap())
            .collect();
        (t[0], t[t.len() - 1])
    };
    let (ts, cs) = (span(&tsdc), span(&cmap));
    for e in &evs {
        let (lo, hi) = if e["vehicle_id"] == "tsdc-42648" {
            ts
        } else {
            cs
        };
        assert!(f(e, "start_s") >= lo && f(e, "end_s") <= hi, "{e:?}");
        assert!(e["trip_id"].starts_with(&e["vehicle_id"][..4]), "{e:?}");
        let departure = f(e, "peak_long_mps2") - f(e, "baseline_mps2");
        assert!(departure.abs() >= 0.5, "{e:?}");
    }
}

/// The event runs step at the scan's 10 ms unless the scenario gives a step: the
/// same rows as `--set time_step_s=0.01`, and with `--set time_step_s=0.005` the
/// same outcomes with foot-off times that differ (by less than 1e-6 s).
#[test]
fn the_scan_s_step_gives_way_to_the_scenario_s() {
    let dir = tempfile::tempdir().unwrap();
    let log = dir.path().join("fleet.csv");
    let spec = FleetSpec {
        buses: 1,
        duration_s: 900.0,
        ..FleetSpec::default()
    };
    write_fleet(&log, &spec);
    let run = |set: Option<&str>| {
        let out = dir
            .path()
            .join(format!("events-{}.csv", set.unwrap_or("none")));
        let mut c = upright();
        c.arg("scan").arg(&log).arg("--output").arg(&out);
        if let Some(kv) = set {
            c.args(["--set", kv]);
        }
        stderr_of(&mut c, 0);
        events(&out)
    };
    let (own, ten, five) = (
        run(None),
        run(Some("time_step_s=0.01")),
        run(Some("time_step_s=0.005")),
    );
    assert_eq!(own, ten);
    assert_eq!(own.len(), five.len());
    let (mut compared, mut differ) = (0, 0);
    for (a, b) in own.iter().zip(&five) {
        for k in a.keys().filter(|k| k.starts_with("foot_off_")) {
            assert_eq!(
                a[k].is_empty(),
                b[k].is_empty(),
                "{k}: {} vs {}",
                a[k],
                b[k]
            );
            if !a[k].is_empty() {
                let d = (f(a, k) - f(b, k)).abs();
                assert!(d < 1e-6, "{k}: {} vs {}", a[k], b[k]);
                compared += 1;
                differ += usize::from(a[k] != b[k]);
            }
        }
    }
    assert!(
        compared > 20 && differ > compared / 2,
        "{differ} of {compared}"
    );
}

/// The names in `dir`.
fn names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

#[test]
fn bad_logs_are_refused_with_line_column_value_and_fix_and_write_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let cases = [
        (
            "time_s,speed_mps\n0,1\n",
            "no longitudinal acceleration column",
            "accel_long_mps2",
        ),
        (
            "time_s,accel_long_mps2\n0,0\n0.01,fast\n",
            "bad.csv:3: `accel_long_mps2` = `fast` is not a number",
            "leave the field empty",
        ),
        (
            "time_s,accel_long_mps2,vehicle_id\n0,0\n",
            "bad.csv:2: has 2 field(s), the header has 3",
            "vehicle_id",
        ),
        (
            "0,0\n1,0\n",
            "looks like data, not a header",
            "add a header line",
        ),
    ];
    for (text, message, fix) in cases {
        let log = dir.path().join("bad.csv");
        std::fs::write(&log, text).unwrap();
        let out = dir.path().join("events.csv");
        let report = dir.path().join("report.html");
        let err = stderr_of(
            upright().current_dir(dir.path()).args([
                "scan",
                "bad.csv",
                "--output",
                "events.csv",
                "--report",
                "report.html",
            ]),
            2,
        );
        assert!(err.contains(message), "{text:?}: {err}");
        assert!(err.contains("Fix:") && err.contains(fix), "{text:?}: {err}");
        assert!(!out.exists() && !report.exists(), "{:?}", names(dir.path()));
        assert_eq!(names(dir.path()), ["bad.csv"], "no temporary file");
    }
    let err = stderr_of(upright().args(["scan", "missing.csv"]), 2);
    assert!(
        err.contains("missing.csv") && err.contains("cannot read"),
        "{err}"
    );
    let err = stderr_of(
        upright().args(["scan", "x.csv", "--threshold-share", "1.5"]),
        2,
    );
    assert!(
        err.contains("--threshold-share 1.5") && err.contains("fix:"),
        "{err}"
    );
    let err = stderr_of(upright().args(["scan", "x.csv", "--threshold=-1"]), 2);
    assert!(
        err.contains("--threshold -1") && err.contains("fix:"),
        "{err}"
    );
}

#[test]
fn ctrl_c_leaves_a_valid_prefix_of_whole_rows_and_exits_130() {
    let dir = tempfile::tempdir().unwrap();
    let log = dir.path().join("fleet.csv");
    let spec = FleetSpec {
        buses: 1,
        duration_s: 3600.0,
        rate_hz: 20.0,
        ..FleetSpec::default()
    };
    write_fleet(&log, &spec);
    let out = dir.path().join("events.csv");
    // About 85 events × 3,000 passengers on one thread: a minute of computing.
    let child = upright_process()
        .arg("scan")
        .arg(&log)
        .args(["--population", "3000", "--threads", "1", "--output"])
        .arg(&out)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(Duration::from_millis(1500));
    let sent = std::time::Instant::now();
    let ok = std::process::Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(ok.success());
    let res = child.wait_with_output().unwrap();
    let waited = sent.elapsed().as_secs_f64();
    let err = String::from_utf8_lossy(&res.stderr);
    assert_eq!(res.status.code(), Some(130), "{err}");
    assert!(waited < 2.0, "took {waited} s after Ctrl-C");
    assert!(err.contains("interrupted"), "{err}");
    let evs = events(&out);
    assert!(evs.len() < 80, "stopped early: {} events", evs.len());
    for (i, e) in evs.iter().enumerate() {
        assert_eq!(e["event"], i.to_string());
    }
    assert_eq!(
        names(dir.path()),
        ["events.csv", "fleet.csv"],
        "no temporary file"
    );
}

#[test]
fn the_report_is_one_self_contained_file_with_every_event() {
    let dir = tempfile::tempdir().unwrap();
    let log = dir.path().join("fleet.csv");
    let spec = FleetSpec {
        buses: 1,
        duration_s: 600.0,
        rate_hz: 50.0,
        planted_every_s: 200.0,
        ..FleetSpec::default()
    };
    write_fleet(&log, &spec);
    let out = dir.path().join("events.csv");
    let report = dir.path().join("report.html");
    stderr_of(
        upright()
            .arg("scan")
            .arg(&log)
            .arg("--output")
            .arg(&out)
            .arg("--report")
            .arg(&report)
            .args(["--population", "20"]),
        0,
    );
    let html = std::fs::read_to_string(&report).unwrap();
    let n = events(&out).len();
    assert!(n > 5, "{n} events");
    // Nothing is fetched: no external script, style, image or font.
    for bad in ["src=\"http", "href=\"http", "<link", "@import", "url(http"] {
        assert!(!html.contains(bad), "the report refers to {bad}");
    }
    // uPlot is inlined, the data block holds one row and one trace per event.
    assert!(html.contains("uPlot"), "no chart library");
    let start = html
        .find("<script id=\"data\" type=\"application/json\">")
        .unwrap();
    let json = &html[start..];
    let json = &json[json.find('>').unwrap() + 1..json.find("</script>").unwrap()];
    let data: serde_json::Value = serde_json::from_str(json).unwrap();
    assert_eq!(data["rows"].as_array().unwrap().len(), n);
    assert_eq!(data["traces"].as_array().unwrap().len(), n);
    assert_eq!(data["meta"]["upright_version"], env!("CARGO_PKG_VERSION"));
    assert!(data["meta"]["model"]
        .as_str()
        .unwrap()
        .contains("calibrated"));
}

#[test]
fn memory_does_not_grow_with_the_log() {
    // 1 h and 6 h of one bus at 20 Hz: six times the rows and events, the same
    // peak memory (the log is streamed; events are simulated as they close).
    let dir = tempfile::tempdir().unwrap();
    let mut peaks = Vec::new();
    for hours in [1.0, 6.0] {
        let log = dir.path().join(format!("fleet-{hours}.csv"));
        let spec = FleetSpec {
            buses: 1,
            duration_s: 3600.0 * hours,
            rate_hz: 20.0,
            ..FleetSpec::default()
        };
        write_fleet(&log, &spec);
        let out = dir.path().join(format!("events-{hours}.csv"));
        let (status, kb) = crate::memory::peak_rss_kb(
            upright_process()
                .arg("scan")
                .arg(&log)
                .arg("--output")
                .arg(&out),
        );
        assert_eq!(status, 0);
        assert!(events(&out).len() as f64 > 70.0 * hours, "{hours} h");
        peaks.push(kb);
    }
    assert!(peaks[1] < 50 * 1024, "6 h: peak RSS {} KB", peaks[1]);
    assert!(
        peaks[1] < peaks[0] + 8 * 1024,
        "1 h: {} KB, 6 h: {} KB",
        peaks[0],
        peaks[1]
    );
}

/// A build without the `parquet` feature refuses a `.parquet` log with exit 2,
/// naming the feature and DuckDB's conversion, and writes nothing.
#[cfg(not(feature = "parquet"))]
#[test]
fn a_parquet_log_without_the_feature_is_refused_with_the_fixes() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("day.parquet"), "PAR1").unwrap();
    let err = stderr_of(
        upright()
            .current_dir(dir.path())
            .args(["scan", "day.parquet", "--output", "events.csv"]),
        2,
    );
    assert!(
        err.contains("day.parquet") && err.contains("CSV only"),
        "{err}"
    );
    assert!(err.contains("--features parquet"), "{err}");
    assert!(
        err.contains(r#"duckdb -c "COPY (SELECT * FROM 'log.parquet') TO 'log.csv'""#),
        "{err}"
    );
    assert_eq!(names(dir.path()), ["day.parquet"]);
}

/// With the `parquet` feature: the generated fleet as Parquet (its CSV's values as
/// float64 and text columns, nulls for empty fields, several row groups) gives
/// the events and the summary of its CSV, byte for byte, and the same account of
/// the log on stderr.
#[cfg(feature = "parquet")]
#[test]
fn a_parquet_fleet_log_gives_the_events_of_its_csv() {
    use arrow_array::{ArrayRef, Float64Array, RecordBatch, StringArray};
    use std::sync::Arc;
    let dir = tempfile::tempdir().unwrap();
    let csv_log = dir.path().join("fleet.csv");
    let spec = FleetSpec {
        buses: 2,
        duration_s: 900.0,
        rate_hz: 50.0,
        planted_every_s: 300.0,
        seed: 11,
        ..FleetSpec::default()
    };
    write_fleet(&csv_log, &spec);
    // The CSV's columns: IDs as text, the rest as numbers; empty fields as nulls.
    let mut r = csv::Reader::from_path(&csv_log).unwrap();
    let header: Vec<String> = r.headers().unwrap().iter().map(String::from).collect();
    let mut cells: Vec<Vec<String>> = vec![Vec::new(); header.len()];
    for rec in r.records() {
        for (col, cell) in cells.iter_mut().zip(rec.unwrap().iter()) {
            col.push(cell.to_string());
        }
    }
    fn some(c: &String) -> Option<&String> {
        (!c.is_empty()).then_some(c)
    }
    let columns: Vec<(&str, ArrayRef)> = header
        .iter()
        .zip(&cells)
        .map(|(name, col)| {
            let array: ArrayRef = if name.ends_with("_id") {
                Arc::new(col.iter().map(some).collect::<StringArray>())
            } else {
                Arc::new(
                    col.iter()
                        .map(|c| some(c).map(|c| c.parse::<f64>().unwrap()))
                        .collect::<Float64Array>(),
                )
            };
            (name.as_str(), array)
        })
        .collect();
    let batch = RecordBatch::try_from_iter(columns).unwrap();
    let props = parquet::file::properties::WriterProperties::builder()
        .set_max_row_group_row_count(Some(20_000))
        .build();
    let pq_log = dir.path().join("fleet.parquet");
    let file = std::fs::File::create(&pq_log).unwrap();
    let mut w = parquet::arrow::ArrowWriter::try_new(file, batch.schema(), Some(props)).unwrap();
    w.write(&batch).unwrap();
    w.close().unwrap();
    assert!(batch.num_rows() > 80_000, "{} rows", batch.num_rows());

    let scan = |log: &str| {
        let err = stderr_of(
            upright().current_dir(dir.path()).args([
                "scan",
                log,
                "--output",
                &format!("{log}.events.csv"),
                "--summary",
                &format!("{log}.summary.csv"),
            ]),
            0,
        );
        let read =
            |what: &str| std::fs::read_to_string(dir.path().join(format!("{log}.{what}.csv")));
        (
            read("events").unwrap(),
            read("summary").unwrap(),
            err.replace(log, "LOG"),
        )
    };
    let (csv, pq) = (scan("fleet.csv"), scan("fleet.parquet"));
    assert!(csv.0.lines().count() > 10, "{}", csv.0);
    assert_eq!(pq.0, csv.0, "events");
    assert_eq!(pq.1, csv.1, "summary");
    // The same account of the log (rows, hours, segments, gaps, clock jumps,
    // events), but for the elapsed time.
    let account = |err: &str| -> Vec<String> {
        err.lines()
            .map(|l| l.split(" events in ").next().unwrap().to_string())
            .collect()
    };
    assert!(csv.2.contains("gap(s)"), "{}", csv.2);
    assert_eq!(account(&pq.2), account(&csv.2));
}
