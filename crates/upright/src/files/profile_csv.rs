//! Reading an acceleration log (CSV) into a [`Samples`] profile.
//!
//! Real logs come from data loggers, spreadsheets and CAN tools, so the reader
//! accepts a byte-order mark, CRLF line endings, `#` comment lines and surrounding
//! spaces, and an explicit unit in the header (`accel_g`, `accel_kmh_per_s`,
//! `time_ms`). Everything else that is wrong is an error naming the line, the column,
//! the value and the fix; things that are legal but suspicious are warnings.

use crate::model::profile::Samples;
use crate::model::units::GRAVITY_MPS2;
use std::path::Path;
use thiserror::Error;

/// Accepted time columns and their factor to seconds.
pub const TIME_COLUMNS: [(&str, f64); 3] = [("time_s", 1.0), ("t_s", 1.0), ("time_ms", 1e-3)];
/// Accepted acceleration columns and their factor to m/s².
pub const ACCEL_COLUMNS: [(&str, f64); 3] = [
    ("accel_mps2", 1.0),
    ("accel_g", GRAVITY_MPS2),
    ("accel_kmh_per_s", 1.0 / 3.6),
];

/// Largest |a| \[m/s²\] below which a column said to be in m/s² looks like it is in g:
/// service accelerations are 1–4 m/s² (0.1–0.45 g).
pub const LOOKS_LIKE_G_MPS2: f64 = 0.5;
/// A gap larger than this many median steps draws a warning.
pub const GAP_WARNING_FACTOR: f64 = 10.0;
/// Longest piece of the file quoted in a message, in characters.
pub const ECHO_CHARS: usize = 60;

/// `text` for a message: whole when short, else its first [`ECHO_CHARS`]
/// characters and its size (a 100 MB field is not echoed whole).
pub fn echo(text: &str) -> String {
    match text.char_indices().nth(ECHO_CHARS) {
        None => text.to_string(),
        Some((end, _)) => format!("{}… ({} bytes in all)", &text[..end], text.len()),
    }
}

/// `text` with every lone CR (old Mac line ends) made a LF, so that lines are
/// counted, and comments blanked, line by line. Same length: byte offsets hold.
fn lone_cr_to_lf(text: &str) -> std::borrow::Cow<'_, str> {
    let bytes = text.as_bytes();
    let lone = |i: usize| bytes[i] == b'\r' && bytes.get(i + 1) != Some(&b'\n');
    if !(0..bytes.len()).any(lone) {
        return text.into();
    }
    let fixed: Vec<u8> = (0..bytes.len())
        .map(|i| if lone(i) { b'\n' } else { bytes[i] })
        .collect();
    String::from_utf8(fixed)
        .expect("CR and LF are single bytes: still UTF-8")
        .into()
}

/// Whether `bytes` look like UTF-16: a UTF-16 byte-order mark, or ASCII text with
/// a zero byte beside each character at the start.
fn looks_utf16(bytes: &[u8]) -> bool {
    if bytes.starts_with(&[0xff, 0xfe]) || bytes.starts_with(&[0xfe, 0xff]) {
        return true;
    }
    let head = &bytes[..bytes.len().min(16) & !1];
    head.len() >= 4
        && (head.chunks(2).all(|c| c[1] == 0 && c[0] != 0)
            || head.chunks(2).all(|c| c[0] == 0 && c[1] != 0))
}

/// A CSV that cannot be used.
#[derive(Debug, Clone, PartialEq, Error)]
#[error("{location}: {message}. Fix: {fix}")]
pub struct CsvError {
    /// `file` or `file:line`.
    pub location: String,
    /// What is wrong.
    pub message: String,
    /// What to do.
    pub fix: String,
}

/// A profile read from CSV, with warnings to show the user.
#[derive(Debug, Clone, PartialEq)]
pub struct CsvProfile {
    /// The samples, in s and m/s².
    pub samples: Samples,
    /// Suspicious but legal things, one line each.
    pub warnings: Vec<String>,
}

/// Reads a CSV file (see the module docs).
pub fn read_csv_profile(path: &Path) -> Result<CsvProfile, CsvError> {
    let name = path.display().to_string();
    let bytes = std::fs::read(path).map_err(|e| CsvError {
        location: name.clone(),
        message: format!("cannot read the file ({e})"),
        fix: "check the path (relative paths in a scenario file are relative to that file)".into(),
    })?;
    parse_csv_profile(&bytes, &name)
}

/// Parses CSV bytes; `name` is used in messages.
pub fn parse_csv_profile(bytes: &[u8], name: &str) -> Result<CsvProfile, CsvError> {
    let err = |line: Option<u64>, message: String, fix: &str| CsvError {
        location: match line {
            Some(l) => format!("{name}:{l}"),
            None => name.to_string(),
        },
        message,
        fix: fix.to_string(),
    };
    if looks_utf16(bytes) {
        return Err(err(
            None,
            "is UTF-16 text, not UTF-8".into(),
            "save the log as UTF-8 CSV (in Excel: \"CSV UTF-8\"; or iconv -f UTF-16 -t UTF-8)",
        ));
    }
    let text = std::str::from_utf8(bytes).map_err(|_| {
        err(
            None,
            "is not UTF-8 text".into(),
            "export the log as plain UTF-8 CSV",
        )
    })?;
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let text = lone_cr_to_lf(text);
    // `#` comment lines are blanked here rather than by the csv reader, whose line
    // count skips them: every line keeps its number for the messages.
    let text: String = text
        .split_inclusive('\n')
        .map(|l| {
            if l.trim_start().starts_with('#') {
                if l.ends_with("\r\n") {
                    "\r\n"
                } else if l.ends_with('\n') {
                    "\n"
                } else {
                    ""
                }
            } else {
                l
            }
        })
        .collect();
    if text.trim().is_empty() {
        return Err(err(
            None,
            "is empty (or only comments)".into(),
            "give a header line `time_s,accel_mps2` and at least two rows",
        ));
    }
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(true)
        .flexible(true)
        .trim(csv::Trim::All)
        .from_reader(text.as_bytes());
    let headers = reader
        .headers()
        .map_err(|e| {
            err(
                None,
                format!("cannot read the header ({e})"),
                "check the file is comma-separated",
            )
        })?
        .clone();
    // Line numbers from byte offsets: the csv reader's own count skips blank lines.
    let newlines: Vec<usize> = text.match_indices('\n').map(|(i, _)| i).collect();
    // A record's position is where the previous one ended: skip the line ends.
    let line_of = |byte: u64| {
        let rest = text.get(byte as usize..).unwrap_or("");
        let start = text.len() - rest.trim_start_matches(['\r', '\n']).len();
        newlines.partition_point(|&i| i < start) as u64 + 1
    };
    let header_line = text
        .lines()
        .position(|l| !l.trim().is_empty())
        .map_or(1, |i| i as u64 + 1);
    let names: Vec<String> = headers.iter().map(|h| h.to_ascii_lowercase()).collect();
    let find = |cols: &[(&'static str, f64)]| {
        cols.iter()
            .find_map(|(c, f)| names.iter().position(|n| n == c).map(|i| (i, *c, *f)))
    };
    let accepted =
        |cols: &[(&str, f64)]| cols.iter().map(|(c, _)| *c).collect::<Vec<_>>().join(", ");
    if names.iter().all(|n| n.parse::<f64>().is_ok()) {
        return Err(err(
            Some(header_line),
            format!(
                "the first line `{}` looks like data, not a header",
                echo(&headers.iter().collect::<Vec<_>>().join(","))
            ),
            "add a header line `time_s,accel_mps2` (or accel_g, accel_kmh_per_s for other units)",
        ));
    }
    if let [only] = names.as_slice() {
        if let Some(sep) = [';', '\t'].into_iter().find(|&c| only.contains(c)) {
            let sep = if sep == ';' { "`;`" } else { "tabs" };
            return Err(err(
                Some(header_line),
                format!(
                    "the header `{}` is one column: the file looks separated by {sep}, not commas",
                    echo(only)
                ),
                "export the log with commas between columns and a dot as the decimal separator",
            ));
        }
    }
    let (ti, _tname, tf) = find(&TIME_COLUMNS).ok_or_else(|| {
        err(
            Some(header_line),
            format!("no time column among {}", echo(&format!("{names:?}"))),
            &format!("name the time column one of: {}", accepted(&TIME_COLUMNS)),
        )
    })?;
    let (ai, aname, af) = find(&ACCEL_COLUMNS).ok_or_else(|| {
        err(
            Some(header_line),
            format!(
                "no acceleration column among {}",
                echo(&format!("{names:?}"))
            ),
            &format!(
                "name the acceleration column one of: {} (the unit is part of the name)",
                accepted(&ACCEL_COLUMNS)
            ),
        )
    })?;
    let mut time_s = Vec::new();
    let mut accel_mps2 = Vec::new();
    let mut lines = Vec::new();
    for record in reader.records() {
        let record = record.map_err(|e| {
            err(
                None,
                format!("unreadable row ({e})"),
                "check quoting and separators",
            )
        })?;
        let line = record.position().map_or(0, |p| line_of(p.byte()));
        if record.iter().all(|f| f.is_empty()) {
            continue;
        }
        let field =
            |i: usize, col: &str, factor: f64| -> Result<f64, CsvError> {
                let raw = record.get(i).ok_or_else(|| {
                    err(
                        Some(line),
                        format!(
                            "has {} field(s), the header has {}",
                            record.len(),
                            headers.len()
                        ),
                        &format!("give a value for `{col}` on every row"),
                    )
                })?;
                let v: f64 = raw.parse().map_err(|_| {
                    err(
                        Some(line),
                        format!("`{col}` = `{}` is not a number", echo(raw)),
                        "use plain decimal numbers with a dot, e.g. -1.25",
                    )
                })?;
                if !v.is_finite() {
                    return Err(err(
                        Some(line),
                        format!("`{col}` = {} is not finite", echo(raw)),
                        "remove or fill the missing sample",
                    ));
                }
                // A finite value can overflow in the unit conversion (1e308 g).
                let scaled = v * factor;
                if !scaled.is_finite() {
                    return Err(err(
                    Some(line),
                    format!("`{col}` = {} is too large to convert to SI units", echo(raw)),
                    "check the column's unit and the value; vehicle accelerations are a few m/s²",
                ));
                }
                Ok(scaled)
            };
        let t = field(ti, &names[ti], tf)?;
        let a = field(ai, &names[ai], af)?;
        if let Some(&prev) = time_s.last() {
            if t <= prev {
                let what = if t == prev {
                    "repeats"
                } else {
                    "goes back from"
                };
                return Err(err(
                    Some(line),
                    format!(
                        "time {t} s {what} the previous row's {prev} s (line {})",
                        lines.last().unwrap()
                    ),
                    "times must increase strictly: sort the log and drop duplicated rows",
                ));
            }
        }
        time_s.push(t);
        accel_mps2.push(a);
        lines.push(line);
    }
    if time_s.len() < 2 {
        return Err(err(
            None,
            format!("has {} data row(s)", time_s.len()),
            "give at least two rows, or use a `step` profile for a constant acceleration",
        ));
    }
    let mut warnings = Vec::new();
    let peak = accel_mps2.iter().fold(0.0f64, |m, a| m.max(a.abs()));
    if aname == "accel_mps2" && peak > 0.0 && peak < LOOKS_LIKE_G_MPS2 {
        warnings.push(format!(
            "{name}: the largest |{aname}| is {peak} m/s², small for a vehicle; if the log is in g, name the column accel_g"
        ));
    }
    let mut steps: Vec<f64> = time_s.windows(2).map(|w| w[1] - w[0]).collect();
    let gaps: Vec<(usize, f64)> = {
        steps.sort_by(f64::total_cmp);
        let median = steps[steps.len() / 2];
        time_s
            .windows(2)
            .enumerate()
            .filter(|(_, w)| w[1] - w[0] > GAP_WARNING_FACTOR * median)
            .map(|(i, w)| (lines[i + 1] as usize, w[1] - w[0]))
            .collect()
    };
    if let Some(&(line, gap)) = gaps.first() {
        warnings.push(format!(
            "{name}:{line}: a gap of {gap} s, more than {GAP_WARNING_FACTOR}× the median step ({} gap(s) in all); \
             upright interpolates linearly across it",
            gaps.len()
        ));
    }
    Ok(CsvProfile {
        samples: Samples { time_s, accel_mps2 },
        warnings,
    })
}
