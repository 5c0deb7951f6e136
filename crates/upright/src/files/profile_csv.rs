//! Reading an acceleration log (CSV) into a [`Samples`] profile.
//!
//! Real logs come from data loggers, spreadsheets and CAN tools, so the reader
//! accepts a byte-order mark, CRLF (and old-Mac CR) line endings, `#` comment lines,
//! blank lines and surrounding spaces, quoted fields, and an explicit unit in the
//! header (`accel_g`, `accel_kmh_per_s`, `time_ms`). Everything else that is wrong is
//! an error naming the line, the column, the value and the fix; things that are
//! legal but suspicious are warnings.
//!
//! **Big logs.** The file is streamed in chunks of [`CHUNK_BYTES`], line by line:
//! it is never held whole in memory, and the samples are stored once, as `f64`
//! (16 bytes per sample, plus 1 byte per sample of line bookkeeping while parsing;
//! the median step is found without copying the steps). Numbers are read by the
//! standard library's parser (correctly rounded, Eisel–Lemire), so a field is a
//! number, and reads to the same bits, exactly as before.
//!
//! **Parsed once per process and file.** [`read_csv_profile`] keeps a cache keyed by
//! the path and the file's identity (canonical path, size, modification time): a
//! second read of an unchanged file while its samples are still in use (a sweep's
//! base scenario holds them while every case is resolved) shares them instead of
//! parsing the file again. The cache holds no samples itself (weak handles of the
//! [`Series`](crate::model::profile::Series), which do not keep them alive): once the last scenario using a log is dropped, its
//! memory is freed and a later read parses the file again.

use crate::model::profile::{Channel, Samples, WeakSeries};
use crate::model::units::GRAVITY_MPS2;
use std::io::Read;
use std::ops::Range;
use std::path::{Path, PathBuf};
use std::sync::{Mutex, MutexGuard};
use std::time::SystemTime;
use thiserror::Error;

/// Accepted time columns and their factor to seconds.
pub const TIME_COLUMNS: [(&str, f64); 3] = [("time_s", 1.0), ("t_s", 1.0), ("time_ms", 1e-3)];
/// Accepted acceleration columns and their factor to m/s².
pub const ACCEL_COLUMNS: [(&str, f64); 3] = [
    ("accel_mps2", 1.0),
    ("accel_g", GRAVITY_MPS2),
    ("accel_kmh_per_s", 1.0 / 3.6),
];

/// Accepted lateral acceleration columns (positive to the vehicle's left) and
/// their factor to m/s², for a `[lateral]` profile read from a log and for fleet
/// logs (`crate::files::fleet_log`): one list for both readers.
pub const LATERAL_COLUMNS: [(&str, f64); 9] = [
    ("lat_accel_mps2", 1.0),
    ("lateral_accel_mps2", 1.0),
    ("accel_y_mps2", 1.0),
    ("accel_lat_mps2", 1.0),
    ("ay_mps2", 1.0),
    ("lat_accel_g", GRAVITY_MPS2),
    ("accel_y_g", GRAVITY_MPS2),
    ("accel_lat_g", GRAVITY_MPS2),
    ("ay_g", GRAVITY_MPS2),
];

/// The acceleration columns a channel reads.
pub fn channel_columns(channel: Channel) -> &'static [(&'static str, f64)] {
    match channel {
        Channel::Longitudinal => &ACCEL_COLUMNS,
        Channel::Lateral => &LATERAL_COLUMNS,
    }
}

/// Largest |a| \[m/s²\] below which a column said to be in m/s² looks like it is in g:
/// service accelerations are 1–4 m/s² (0.1–0.45 g).
pub const LOOKS_LIKE_G_MPS2: f64 = 0.5;
/// A gap larger than this many median steps draws a warning.
pub const GAP_WARNING_FACTOR: f64 = 10.0;
/// Longest piece of the file quoted in a message, in characters.
pub const ECHO_CHARS: usize = 60;
/// Bytes read from the file at a time (a longer line grows the buffer to fit it).
pub const CHUNK_BYTES: usize = 1 << 20;

/// `text` for a message: whole when short, else its first [`ECHO_CHARS`]
/// characters and its size (a 100 MB field is not echoed whole).
pub fn echo(text: &str) -> String {
    match text.char_indices().nth(ECHO_CHARS) {
        None => text.to_string(),
        Some((end, _)) => format!("{}… ({} bytes in all)", &text[..end], text.len()),
    }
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

// ------------------------------------------------------------------------ cache

/// A file as it is on disk: a changed file (size or modification time) is read
/// again. `name` is the path as given, which the messages quote.
#[derive(Debug, Clone, PartialEq)]
struct FileKey {
    name: String,
    canonical: PathBuf,
    len: u64,
    modified: Option<SystemTime>,
}

#[derive(Debug)]
struct Cached {
    key: FileKey,
    channel: Channel,
    time_s: WeakSeries,
    accel_mps2: WeakSeries,
    warnings: Vec<String>,
}

/// Logs read by this process whose samples may still be in use.
static CACHE: Mutex<Vec<Cached>> = Mutex::new(Vec::new());
/// How many times each file (canonical path) has been parsed.
static PARSES: Mutex<Vec<(PathBuf, u64)>> = Mutex::new(Vec::new());

/// The lock, also after a panic elsewhere (the data stay consistent: entries are
/// pushed whole).
fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    m.lock().unwrap_or_else(|e| e.into_inner())
}

/// How many times this process has parsed the file at `path` with
/// [`read_csv_profile`] (by its canonical path; reads served from the cache do not
/// count). For tests and diagnostics: a command should parse each log once.
pub fn parse_count(path: &Path) -> u64 {
    let canonical = std::fs::canonicalize(path).unwrap_or_else(|_| path.to_path_buf());
    lock(&PARSES)
        .iter()
        .find(|(p, _)| *p == canonical)
        .map_or(0, |(_, n)| *n)
}

/// The lateral column a log's header names, if any (a cheap look at its first
/// line that is not blank or a `#` comment, for a warning when a command reads only
/// the longitudinal channel; the full reader is [`read_csv_channel`]).
pub fn lateral_column(path: &Path) -> Option<&'static str> {
    let mut head = Vec::new();
    std::fs::File::open(path)
        .ok()?
        .take(64 * 1024)
        .read_to_end(&mut head)
        .ok()?;
    let text = String::from_utf8_lossy(&head);
    let line = text
        .trim_start_matches('\u{feff}')
        .split(['\n', '\r'])
        .map(str::trim)
        .find(|l| !l.is_empty() && !l.starts_with('#'))?;
    let names: Vec<String> = line
        .split(',')
        .map(|f| f.trim().trim_matches('"').trim().to_ascii_lowercase())
        .collect();
    LATERAL_COLUMNS
        .iter()
        .map(|(c, _)| *c)
        .find(|c| names.iter().any(|n| n == c))
}

/// Reads a CSV file's longitudinal channel (see the module docs): parsed once while
/// its samples are in use, then shared.
pub fn read_csv_profile(path: &Path) -> Result<CsvProfile, CsvError> {
    read_csv_channel(path, Channel::Longitudinal)
}

/// Reads one channel of a CSV file: the time column and the channel's acceleration
/// column ([`channel_columns`]), cached per file and channel.
pub fn read_csv_channel(path: &Path, channel: Channel) -> Result<CsvProfile, CsvError> {
    let name = path.display().to_string();
    let cannot_read = |e: std::io::Error| CsvError {
        location: name.clone(),
        message: format!("cannot read the file ({e})"),
        fix: "check the path (relative paths in a scenario file are relative to that file)".into(),
    };
    let file = std::fs::File::open(path).map_err(cannot_read)?;
    let meta = file.metadata().map_err(cannot_read)?;
    let key = FileKey {
        name: name.clone(),
        canonical: std::fs::canonicalize(path).unwrap_or_else(|_| path.to_path_buf()),
        len: meta.len(),
        modified: meta.modified().ok(),
    };
    // Held while parsing: threads resolving the same sweep wait for one parse.
    let mut cache = lock(&CACHE);
    cache.retain(|c| c.time_s.upgrade().is_some());
    if let Some(c) = cache.iter().find(|c| c.key == key && c.channel == channel) {
        if let (Some(time_s), Some(accel_mps2)) = (c.time_s.upgrade(), c.accel_mps2.upgrade()) {
            return Ok(CsvProfile {
                samples: Samples { time_s, accel_mps2 },
                warnings: c.warnings.clone(),
            });
        }
    }
    {
        let mut parses = lock(&PARSES);
        match parses.iter_mut().find(|(p, _)| *p == key.canonical) {
            Some((_, n)) => *n += 1,
            None => parses.push((key.canonical.clone(), 1)),
        }
    }
    let read = parse_reader(file, Some(meta.len()), &name, CHUNK_BYTES, channel)?;
    cache.push(Cached {
        key,
        channel,
        time_s: read.samples.time_s.downgrade(),
        accel_mps2: read.samples.accel_mps2.downgrade(),
        warnings: read.warnings.clone(),
    });
    Ok(read)
}

/// Parses CSV bytes; `name` is used in messages.
pub fn parse_csv_profile(bytes: &[u8], name: &str) -> Result<CsvProfile, CsvError> {
    parse_reader(
        bytes,
        Some(bytes.len() as u64),
        name,
        CHUNK_BYTES,
        Channel::Longitudinal,
    )
}

// ------------------------------------------------------------------------ lines

/// How a line ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Ending {
    /// `\n`.
    Lf,
    /// `\r\n`.
    CrLf,
    /// A lone `\r` (old Mac).
    Cr,
    /// The end of the file.
    Eof,
}

impl Ending {
    /// The line end as a quoted field keeps it (a lone CR reads as LF, as it always
    /// has).
    fn text(self) -> &'static str {
        match self {
            Ending::Lf | Ending::Cr => "\n",
            Ending::CrLf => "\r\n",
            Ending::Eof => "",
        }
    }
}

/// Lines of a byte stream, read in chunks; `\n`, `\r\n` and a lone `\r` each end a
/// line, and every one is counted.
struct Lines<R> {
    input: R,
    buf: Vec<u8>,
    pos: usize,
    end: usize,
    eof: bool,
    /// Number of the line last returned (1-based).
    line: u64,
    /// Bytes consumed before `buf[0]`.
    consumed: u64,
}

impl<R: Read> Lines<R> {
    fn new(input: R, chunk: usize) -> Self {
        Lines {
            input,
            buf: vec![0; chunk.max(1)],
            pos: 0,
            end: 0,
            eof: false,
            line: 0,
            consumed: 0,
        }
    }

    /// Bytes of the stream consumed so far.
    fn offset(&self) -> u64 {
        self.consumed + self.pos as u64
    }

    /// Reads more input after the unconsumed bytes (moved to the front).
    fn fill(&mut self) -> std::io::Result<()> {
        if self.pos > 0 {
            self.buf.copy_within(self.pos..self.end, 0);
            self.end -= self.pos;
            self.consumed += self.pos as u64;
            self.pos = 0;
        }
        if self.end == self.buf.len() {
            // One line longer than the buffer: make room for it.
            self.buf.resize(self.buf.len() * 2, 0);
        }
        loop {
            match self.input.read(&mut self.buf[self.end..]) {
                Ok(0) => {
                    self.eof = true;
                    return Ok(());
                }
                Ok(n) => {
                    self.end += n;
                    return Ok(());
                }
                Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
                Err(e) => return Err(e),
            }
        }
    }

    /// At least `n` bytes buffered, or all there are.
    fn fill_to(&mut self, n: usize) -> std::io::Result<&[u8]> {
        while self.end - self.pos < n && !self.eof {
            self.fill()?;
        }
        Ok(&self.buf[self.pos..self.end])
    }

    /// The next line, without its end, and its number.
    fn next_line(&mut self) -> std::io::Result<Option<(u64, &[u8], Ending)>> {
        let (start, stop, ending, skip) = loop {
            let hay = &self.buf[self.pos..self.end];
            if let Some(i) = memchr::memchr2(b'\n', b'\r', hay) {
                let at = self.pos + i;
                if self.buf[at] == b'\n' {
                    break (self.pos, at, Ending::Lf, 1);
                }
                if at + 1 < self.end {
                    if self.buf[at + 1] == b'\n' {
                        break (self.pos, at, Ending::CrLf, 2);
                    }
                    break (self.pos, at, Ending::Cr, 1);
                }
                if self.eof {
                    break (self.pos, at, Ending::Cr, 1);
                }
                // A CR at the end of the buffer: is a LF next?
            } else if self.eof {
                if self.pos == self.end {
                    return Ok(None);
                }
                break (self.pos, self.end, Ending::Eof, 0);
            }
            self.fill()?;
        };
        self.pos = stop + skip;
        self.line += 1;
        Ok(Some((self.line, &self.buf[start..stop], ending)))
    }
}

// ------------------------------------------------------------------------ fields

/// Splits an unquoted line at commas.
fn split_plain(text: &str, ranges: &mut Vec<Range<usize>>) {
    ranges.clear();
    let mut from = 0;
    for i in memchr::memchr_iter(b',', text.as_bytes()) {
        ranges.push(from..i);
        from = i + 1;
    }
    ranges.push(from..text.len());
}

/// Where a quoting tokenizer is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Quote {
    /// At the start of a field.
    Start,
    /// In an unquoted field.
    Field,
    /// Inside quotes.
    Quoted,
    /// Just after a quote inside quotes: `""` is a quote, anything else ends them.
    Closing,
}

/// Fields with quotes, as the csv crate reads them (RFC 4180 with its leniencies):
/// a field is quoted only when it starts with `"`; inside, `""` is a quote, and
/// commas and line ends belong to the field; text after the closing quote is kept.
struct Quoted {
    state: Quote,
    out: Vec<u8>,
    ranges: Vec<Range<usize>>,
    from: usize,
}

impl Quoted {
    fn new() -> Self {
        Quoted {
            state: Quote::Start,
            out: Vec::new(),
            ranges: Vec::new(),
            from: 0,
        }
    }

    fn feed(&mut self, text: &str) {
        for &b in text.as_bytes() {
            self.state = match (self.state, b) {
                (Quote::Start, b'"') => Quote::Quoted,
                (Quote::Start | Quote::Field | Quote::Closing, b',') => {
                    self.ranges.push(self.from..self.out.len());
                    self.from = self.out.len();
                    Quote::Start
                }
                (Quote::Quoted, b'"') => Quote::Closing,
                (Quote::Quoted, _) => {
                    self.out.push(b);
                    Quote::Quoted
                }
                (Quote::Closing, b'"') => {
                    self.out.push(b'"');
                    Quote::Quoted
                }
                (_, _) => {
                    self.out.push(b);
                    Quote::Field
                }
            }
        }
    }

    /// Whether the record goes on past the line end (an open quote).
    fn open(&self) -> bool {
        self.state == Quote::Quoted
    }

    /// The fields' text and ranges.
    fn finish(mut self) -> (String, Vec<Range<usize>>) {
        self.ranges.push(self.from..self.out.len());
        // Only ASCII bytes were taken out of UTF-8 text: still UTF-8.
        let text = String::from_utf8(self.out).expect("split at ASCII bytes only");
        (text, self.ranges)
    }
}

// ------------------------------------------------------------------------ parser

/// What a record is, for [`for_each_record`]'s callback.
pub(crate) struct Record<'a> {
    /// Its (first) line.
    pub(crate) line: u64,
    /// The text the ranges index (the line itself, or the unquoted fields).
    text: &'a str,
    /// The fields, untrimmed.
    pub(crate) fields: &'a [Range<usize>],
    /// Whether the line is only whitespace.
    pub(crate) blank: bool,
    /// Bytes of the input before it.
    offset: u64,
}

/// `s` without leading and trailing (Unicode) whitespace, as the csv crate's
/// `Trim::All` trimmed fields; a quick look first, since most fields have none.
fn trim(s: &str) -> &str {
    match s.as_bytes() {
        [first, .., last] if first.is_ascii_graphic() && last.is_ascii_graphic() => s,
        [only] if only.is_ascii_graphic() => s,
        _ => s.trim(),
    }
}

impl Record<'_> {
    /// Field `i`, trimmed.
    pub(crate) fn field(&self, i: usize) -> Option<&str> {
        self.fields.get(i).map(|r| trim(&self.text[r.clone()]))
    }

    pub(crate) fn all_empty(&self) -> bool {
        self.fields
            .iter()
            .all(|r| trim(&self.text[r.clone()]).is_empty())
    }
}

/// Calls `f` on every record after the line `lines` is at. Empty and `#` comment
/// lines are skipped (inside a quoted field a comment line is blanked, as the old
/// reader did: it blanked them before splitting fields).
fn for_each_record<R: Read>(
    lines: &mut Lines<R>,
    io_err: &dyn Fn(std::io::Error) -> CsvError,
    not_utf8: &dyn Fn(u64) -> CsvError,
    mut f: impl FnMut(&Record) -> Result<(), CsvError>,
) -> Result<(), CsvError> {
    let is_comment = |l: &str| l.trim_start().starts_with('#');
    let mut ranges: Vec<Range<usize>> = Vec::with_capacity(8);
    loop {
        let offset = lines.offset();
        let Some((line, bytes, ending)) = lines.next_line().map_err(io_err)? else {
            return Ok(());
        };
        let text = std::str::from_utf8(bytes).map_err(|_| not_utf8(line))?;
        if text.is_empty() || is_comment(text) {
            continue;
        }
        if memchr::memchr(b'"', bytes).is_none() {
            split_plain(text, &mut ranges);
            let blank = text.trim().is_empty();
            f(&Record {
                line,
                text,
                fields: &ranges,
                blank,
                offset,
            })?;
            continue;
        }
        let mut q = Quoted::new();
        q.feed(text);
        let mut ending = ending;
        while q.open() && ending != Ending::Eof {
            q.feed(ending.text());
            let Some((more_line, more, e)) = lines.next_line().map_err(io_err)? else {
                break;
            };
            let more = std::str::from_utf8(more).map_err(|_| not_utf8(more_line))?;
            if !is_comment(more) {
                q.feed(more);
            }
            ending = e;
        }
        let (text, fields) = q.finish();
        f(&Record {
            line,
            text: &text,
            fields: &fields,
            blank: false,
            offset,
        })?;
    }
}

/// An error at `name:line` (or the whole file).
pub(crate) fn error_at(name: &str, line: Option<u64>, message: String, fix: &str) -> CsvError {
    CsvError {
        location: match line {
            Some(l) => format!("{name}:{l}"),
            None => name.to_string(),
        },
        message,
        fix: fix.to_string(),
    }
}

/// Calls `f` on every record of a CSV stream (the header included) after the
/// checks every log gets: UTF-16 is refused, byte-order marks are skipped, lines
/// must be UTF-8. Shared by the profile reader and the fleet-log reader
/// (crate::files::fleet_log), so both accept the same files.
pub(crate) fn read_records<R: Read>(
    input: R,
    name: &str,
    chunk: usize,
    f: impl FnMut(&Record) -> Result<(), CsvError>,
) -> Result<(), CsvError> {
    let err = |line: Option<u64>, message: String, fix: &str| error_at(name, line, message, fix);
    let io_err = |e: std::io::Error| {
        err(
            None,
            format!("cannot read the file ({e})"),
            "check the path (relative paths in a scenario file are relative to that file)",
        )
    };
    let not_utf8 = |line: u64| {
        err(
            Some(line),
            "is not UTF-8 text".into(),
            "export the log as plain UTF-8 CSV",
        )
    };

    let mut lines = Lines::new(input, chunk);
    let head = lines.fill_to(16).map_err(io_err)?;
    if looks_utf16(head) {
        return Err(err(
            None,
            "is UTF-16 text, not UTF-8".into(),
            "save the log as UTF-8 CSV (in Excel: \"CSV UTF-8\"; or iconv -f UTF-16 -t UTF-8)",
        ));
    }
    // A byte-order mark; and a second one, which the csv crate used to strip too.
    let bom = "\u{feff}".as_bytes();
    for _ in 0..2 {
        if lines.fill_to(3).map_err(io_err)?.starts_with(bom) {
            lines.pos += 3;
        }
    }

    for_each_record(&mut lines, &io_err, &not_utf8, f)
}

/// The columns of a log, from its header.
struct Header {
    names: Vec<String>,
    line: u64,
    time: (usize, f64),
    accel: (usize, f64),
    accel_name: &'static str,
}

/// Reads the header record (see [`parse_reader`] for the messages).
fn header(
    r: &Record,
    err: &dyn Fn(Option<u64>, String, &str) -> CsvError,
    channel: Channel,
) -> Result<Header, CsvError> {
    let fields: Vec<&str> = (0..r.fields.len()).filter_map(|i| r.field(i)).collect();
    let names: Vec<String> = fields.iter().map(|h| h.to_ascii_lowercase()).collect();
    let find = |cols: &[(&'static str, f64)]| {
        cols.iter()
            .find_map(|(c, f)| names.iter().position(|n| n == c).map(|i| (i, *c, *f)))
    };
    let accepted =
        |cols: &[(&str, f64)]| cols.iter().map(|(c, _)| *c).collect::<Vec<_>>().join(", ");
    if names.iter().all(|n| n.parse::<f64>().is_ok()) {
        return Err(err(
            Some(r.line),
            format!(
                "the first line `{}` looks like data, not a header",
                echo(&fields.join(","))
            ),
            "add a header line `time_s,accel_mps2` (or accel_g, accel_kmh_per_s for other units)",
        ));
    }
    if let [only] = names.as_slice() {
        if let Some(sep) = [';', '\t'].into_iter().find(|&c| only.contains(c)) {
            let sep = if sep == ';' { "`;`" } else { "tabs" };
            return Err(err(
                Some(r.line),
                format!(
                    "the header `{}` is one column: the file looks separated by {sep}, not commas",
                    echo(only)
                ),
                "export the log with commas between columns and a dot as the decimal separator",
            ));
        }
    }
    let (ti, _, tf) = find(&TIME_COLUMNS).ok_or_else(|| {
        err(
            Some(r.line),
            format!("no time column among {}", echo(&format!("{names:?}"))),
            &format!("name the time column one of: {}", accepted(&TIME_COLUMNS)),
        )
    })?;
    let columns = channel_columns(channel);
    let what = match channel {
        Channel::Longitudinal => "acceleration",
        Channel::Lateral => "lateral acceleration",
    };
    let (ai, aname, af) = find(columns).ok_or_else(|| {
        err(
            Some(r.line),
            format!("no {what} column among {}", echo(&format!("{names:?}"))),
            &format!(
                "name the {what} column one of: {} (the unit is part of the name)",
                accepted(columns)
            ),
        )
    })?;
    Ok(Header {
        names,
        line: r.line,
        time: (ti, tf),
        accel: (ai, af),
        accel_name: aname,
    })
}

/// Where the samples came from: the step in lines from the previous sample (the
/// header for the first), 1 byte per sample, for the gap warning's line.
#[derive(Debug, Default)]
struct LineSteps {
    steps: Vec<u8>,
    /// (sample index, step) of the steps of 255 lines or more.
    long: Vec<(usize, u64)>,
}

impl LineSteps {
    fn push(&mut self, step: u64) {
        if step >= u8::MAX as u64 {
            self.long.push((self.steps.len(), step));
            self.steps.push(u8::MAX);
        } else {
            self.steps.push(step as u8);
        }
    }

    /// The line of sample `k`, from the header's.
    fn line_of(&self, header_line: u64, k: usize) -> u64 {
        let mut long = self.long.iter();
        let mut line = header_line;
        for (i, &s) in self.steps[..=k].iter().enumerate() {
            line += if s == u8::MAX {
                long.find(|(j, _)| *j == i).map_or(0, |(_, s)| *s)
            } else {
                s as u64
            };
        }
        line
    }
}

/// The median step of strictly increasing times: the step of rank ⌊n/2⌋ among the
/// n steps in ascending order (the element a sort would put there), found without
/// storing the steps. Steps are positive (or +∞), so their bit patterns sort as
/// the numbers do: four passes each fix 16 more bits of the answer (a radix select).
fn median_step(time_s: &[f64]) -> f64 {
    let steps = || time_s.windows(2).map(|w| (w[1] - w[0]).to_bits());
    let mut rank = (time_s.len() - 1) as u64 / 2;
    let mut prefix = 0u64;
    let mut counts = vec![0u64; 1 << 16];
    for pass in 0..4u32 {
        let shift = 48 - 16 * pass;
        counts.iter_mut().for_each(|c| *c = 0);
        for b in steps() {
            // Only the steps whose higher bits are those fixed so far.
            if pass == 0 || b >> (shift + 16) == prefix {
                counts[((b >> shift) & 0xffff) as usize] += 1;
            }
        }
        let mut digit = 0;
        for (d, &c) in counts.iter().enumerate() {
            if rank < c {
                digit = d as u64;
                break;
            }
            rank -= c;
        }
        prefix = (prefix << 16) | digit;
    }
    f64::from_bits(prefix)
}

/// Rows read before the arrays are sized from the bytes they took.
const ROWS_TO_ESTIMATE: usize = 4096;

/// Parses a CSV stream, read `chunk` bytes at a time; `size` (bytes, if known) sizes
/// the sample arrays.
fn parse_reader<R: Read>(
    input: R,
    size: Option<u64>,
    name: &str,
    chunk: usize,
    channel: Channel,
) -> Result<CsvProfile, CsvError> {
    let err = |line: Option<u64>, message: String, fix: &str| error_at(name, line, message, fix);
    let mut head: Option<Header> = None;
    let mut time_s: Vec<f64> = Vec::new();
    let mut accel_mps2: Vec<f64> = Vec::new();
    let mut steps = LineSteps::default();
    let (mut prev_line, mut data_from) = (0u64, 0u64);
    let mut peak = 0.0f64;
    let (mut min_step, mut max_step) = (f64::INFINITY, 0.0f64);
    read_records(input, name, chunk, |r| {
        let Some(h) = &head else {
            // Whitespace-only lines before the header are blank lines.
            if !r.blank {
                let h = header(r, &err, channel)?;
                prev_line = h.line;
                data_from = r.offset;
                head = Some(h);
            }
            return Ok(());
        };
        let (ti, tf) = h.time;
        let (ai, af) = h.accel;
        if r.field(ti).is_none_or(str::is_empty) && r.all_empty() {
            return Ok(());
        }
        let field =
            |i: usize, factor: f64| -> Result<f64, CsvError> {
                let col = &h.names[i];
                let raw = r.field(i).ok_or_else(|| {
                    err(
                        Some(r.line),
                        format!(
                            "has {} field(s), the header has {}",
                            r.fields.len(),
                            h.names.len()
                        ),
                        &format!("give a value for `{col}` on every row"),
                    )
                })?;
                let v: f64 = raw.parse().map_err(|_| {
                    err(
                        Some(r.line),
                        format!("`{col}` = `{}` is not a number", echo(raw)),
                        "use plain decimal numbers with a dot, e.g. -1.25",
                    )
                })?;
                if !v.is_finite() {
                    return Err(err(
                        Some(r.line),
                        format!("`{col}` = {} is not finite", echo(raw)),
                        "remove or fill the missing sample",
                    ));
                }
                // A finite value can overflow in the unit conversion (1e308 g).
                let scaled = v * factor;
                if !scaled.is_finite() {
                    return Err(err(
                    Some(r.line),
                    format!("`{col}` = {} is too large to convert to SI units", echo(raw)),
                    "check the column's unit and the value; vehicle accelerations are a few m/s²",
                ));
                }
                Ok(scaled)
            };
        let t = field(ti, tf)?;
        let a = field(ai, af)?;
        if let Some(&prev) = time_s.last() {
            let step = t - prev;
            (min_step, max_step) = (min_step.min(step), max_step.max(step));
            if t <= prev {
                let what = if t == prev {
                    "repeats"
                } else {
                    "goes back from"
                };
                return Err(err(
                    Some(r.line),
                    format!("time {t} s {what} the previous row's {prev} s (line {prev_line})"),
                    "times must increase strictly: sort the log and drop duplicated rows",
                ));
            }
        }
        if time_s.len() == ROWS_TO_ESTIMATE {
            // Size the arrays for the rest of the file at the bytes per row so far
            // (+5 %): no doubling, and no second copy.
            if let Some(size) = size {
                let per_row = (r.offset - data_from) as f64 / time_s.len() as f64;
                let rest = (size.saturating_sub(r.offset) as f64 / per_row * 1.05) as usize;
                time_s.reserve_exact(rest + 16);
                accel_mps2.reserve_exact(rest + 16);
                steps.steps.reserve_exact(rest + 16);
            }
        }
        time_s.push(t);
        accel_mps2.push(a);
        peak = peak.max(a.abs());
        steps.push(r.line - prev_line);
        prev_line = r.line;
        Ok(())
    })?;
    let Some(h) = head else {
        return Err(err(
            None,
            "is empty (or only comments)".into(),
            "give a header line `time_s,accel_mps2` and at least two rows",
        ));
    };
    if time_s.len() < 2 {
        return Err(err(
            None,
            format!("has {} data row(s)", time_s.len()),
            "give at least two rows, or use a `step` profile for a constant acceleration",
        ));
    }
    time_s.shrink_to_fit();
    accel_mps2.shrink_to_fit();
    let mut warnings = Vec::new();
    let aname = h.accel_name;
    if aname == "accel_mps2" && peak > 0.0 && peak < LOOKS_LIKE_G_MPS2 {
        warnings.push(format!(
            "{name}: the largest |{aname}| is {peak} m/s², small for a vehicle; if the log is in g, name the column accel_g"
        ));
    }
    // No step exceeds 10× the median when none exceeds 10× the smallest (the
    // common case, a regularly sampled log): the median is not needed.
    let gaps = |limit: f64| {
        time_s
            .windows(2)
            .enumerate()
            .filter(move |(_, w)| w[1] - w[0] > limit)
    };
    let mut gaps = if max_step > GAP_WARNING_FACTOR * min_step {
        Some(gaps(GAP_WARNING_FACTOR * median_step(&time_s)))
    } else {
        None
    }
    .into_iter()
    .flatten();
    if let Some((i, w)) = gaps.next() {
        let count = 1 + gaps.count();
        let line = steps.line_of(h.line, i + 1);
        warnings.push(format!(
            "{name}:{line}: a gap of {} s, more than {GAP_WARNING_FACTOR}× the median step ({count} gap(s) in all); \
             upright interpolates linearly across it",
            w[1] - w[0]
        ));
    }
    Ok(CsvProfile {
        samples: Samples {
            time_s: time_s.into(),
            accel_mps2: accel_mps2.into(),
        },
        warnings,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A reader that hands out a few bytes at a time (and is sometimes interrupted).
    struct Trickle<'a> {
        bytes: &'a [u8],
        calls: usize,
    }

    impl Read for Trickle<'_> {
        fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
            self.calls += 1;
            if self.calls.is_multiple_of(5) {
                return Err(std::io::ErrorKind::Interrupted.into());
            }
            let n = (self.calls % 3 + 1).min(buf.len()).min(self.bytes.len());
            buf[..n].copy_from_slice(&self.bytes[..n]);
            self.bytes = &self.bytes[n..];
            Ok(n)
        }
    }

    /// Chunk boundaries anywhere (inside a line, between a CR and its LF, inside a
    /// byte-order mark or a quoted field) change nothing: the same samples,
    /// warnings or error as one read of the whole.
    #[test]
    fn chunk_boundaries_change_nothing() {
        let texts = [
            "\u{feff}time_s,accel_mps2\r\n0,0\r\n0.5,-1\r\n# note\r\n\r\n1,-2\r\n9,-2",
            "# logger\rtime_ms,accel_g\r0,0\r100,-0.1\r200,-0.2\r\r5000,-0.2\r",
            "\"time_s\",\"accel_mps2\"\n\"0\",\"1\"\n\"1\n# x\n\",2\n3,\"4\"\"\"\n",
            "time_s,accel_mps2\n0,0\n1,oops\n",
            "time_s,accel_mps2\n0,0\n1,-1\n1,-1\n",
            "time_s,accel_mps2\n0,0.1\n1,0.2\n",
            "\u{feff}\u{feff}time_s,accel_mps2\n0,0\n1,1",
            "0,0\n1,1\n",
            "",
            "\r",
        ];
        for text in texts {
            let whole = parse_csv_profile(text.as_bytes(), "x.csv");
            for chunk in 1..24 {
                let trickle = Trickle {
                    bytes: text.as_bytes(),
                    calls: 0,
                };
                let parts = parse_reader(trickle, None, "x.csv", chunk, Channel::Longitudinal);
                assert_eq!(parts, whole, "{text:?} in chunks of {chunk}");
                let parts =
                    parse_reader(text.as_bytes(), None, "x.csv", chunk, Channel::Longitudinal);
                assert_eq!(parts, whole, "{text:?} in chunks of {chunk}");
            }
        }
    }

    /// The median step is the one a sort puts in the middle, duplicates and all.
    #[test]
    fn median_step_is_the_sorted_middle() {
        let mut x = 0.37f64;
        for n in 2..300 {
            let mut t = vec![-5.0];
            for i in 1..n {
                // Pseudo-random steps with many repeats, a few huge or tiny.
                x = (x * 3.7 + 0.123).fract();
                let step = match i % 7 {
                    0 => 1e-300,
                    1 => 1e3,
                    _ => (x * 8.0).floor() * 0.25 + 0.25,
                };
                t.push(t[i - 1] + step);
            }
            let mut d: Vec<f64> = t.windows(2).map(|w| w[1] - w[0]).collect();
            d.sort_by(f64::total_cmp);
            assert_eq!(median_step(&t), d[d.len() / 2], "n = {n}");
        }
    }

    /// The line of a sample across long runs of blank lines (255 and more lines
    /// between two samples are stored apart).
    #[test]
    fn line_steps_span_long_gaps() {
        let rows = |from: f64| {
            (0..5)
                .map(|i| format!("{},0\n", from + 0.1 * i as f64))
                .collect::<String>()
        };
        // Line 1 header, 2–6 rows, 300 blank lines (7–306), a row at 307.
        let text = format!(
            "time_s,accel_mps2\n{}{}{}{}{}",
            rows(0.0),
            "\n".repeat(300),
            rows(10.0),
            "\n".repeat(1000),
            rows(20.0)
        );
        let p = parse_csv_profile(text.as_bytes(), "x.csv").unwrap();
        assert!(
            p.warnings[0].starts_with("x.csv:307: a gap of 9.6")
                && p.warnings[0].contains("(2 gap(s) in all)"),
            "{:?}",
            p.warnings
        );
        // Only the second gap: 5 rows at 7–11, 1000 blank lines, a row at 1012.
        let text = format!(
            "time_s,accel_mps2\n{}{}{}{}",
            rows(0.0),
            rows(0.5),
            "\n".repeat(1000),
            rows(20.0)
        );
        let p = parse_csv_profile(text.as_bytes(), "x.csv").unwrap();
        assert!(
            p.warnings[0].starts_with("x.csv:1012: "),
            "{:?}",
            p.warnings
        );
    }
}
