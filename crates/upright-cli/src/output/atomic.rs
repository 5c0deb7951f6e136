//! Output files appear complete, all together, or not at all (docs/robustness.md,
//! "Output files").
//!
//! - Each output is written to a temporary file in the target's own directory
//!   (so the rename is atomic), created exclusively (`O_EXCL`: a planted file or
//!   symlink at that name is never followed nor overwritten) under a random name
//!   `.NAME.upright-tmp-PID-RANDOM`, with mode 0600 while it is written, then given
//!   the target's mode (an existing target's, else 0666 less the umask).
//! - The temporary files of a run are *staged*: nothing is renamed until the run has
//!   succeeded, and then [`commit`] renames them all over their targets. A failing
//!   run, Ctrl-C or SIGTERM removes them ([`rollback`], [`abort`]), and every target
//!   is left as it was. Directories the run created for its figures are removed
//!   again if they are still empty.
//! - A target that is a symlink is followed (to any depth): the file it points to is
//!   replaced atomically and the link stays a link.
//! - A target that exists and is neither a regular file nor a directory
//!   (`/dev/null`, `/dev/stdout`, a FIFO) is written in place at once, never
//!   staged: renaming over it would replace the device with a file.
//!
//! Before the first case runs, commands check every output path with
//! [`check_file`] and [`check_dir`], so a wrong path fails in milliseconds.

use crate::error::{CliError, CliResult};
use anyhow::{Context, Result};
use std::fs;
use std::hash::{BuildHasher, Hasher};
use std::io::Write;
use std::os::unix::fs::{OpenOptionsExt, PermissionsExt};
use std::path::{Path, PathBuf};
use std::sync::{Mutex, MutexGuard};

/// A written temporary file waiting to be renamed over its target.
struct Staged {
    temp: PathBuf,
    target: PathBuf,
}

/// The run's staged files, and the directories it created (in creation order).
struct Pending {
    staged: Vec<Staged>,
    temps_in_progress: Vec<PathBuf>,
    created_dirs: Vec<PathBuf>,
}

static PENDING: Mutex<Pending> = Mutex::new(Pending {
    staged: Vec::new(),
    temps_in_progress: Vec::new(),
    created_dirs: Vec::new(),
});

fn pending() -> MutexGuard<'static, Pending> {
    PENDING.lock().unwrap_or_else(|e| e.into_inner())
}

/// Whether `target` exists and is something other than a regular file or a
/// directory: a device or a FIFO, written in place and never replaced.
pub fn is_special(target: &Path) -> bool {
    fs::metadata(target).is_ok_and(|m| !m.is_file() && !m.is_dir())
}

/// The file `target` names once symlinks are followed: the target itself when it
/// is not a symlink (or does not exist), else the end of its chain of links (which
/// need not exist yet). Stops after 40 links, as the kernel does.
pub fn resolve(target: &Path) -> PathBuf {
    let mut path = target.to_path_buf();
    for _ in 0..40 {
        match fs::read_link(&path) {
            Ok(next) => {
                path = match path.parent() {
                    Some(dir) if next.is_relative() => dir.join(next),
                    _ => next,
                };
            }
            Err(_) => return path,
        }
    }
    path
}

/// The directory a file path lives in (`.` for a bare name).
fn parent_dir(path: &Path) -> PathBuf {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

/// A random 64-bit number (std's per-process random hash keys, a counter and the
/// clock): enough that names are unpredictable; `O_EXCL` makes them safe.
fn random_u64() -> u64 {
    use std::sync::atomic::{AtomicU64, Ordering};
    static COUNTER: AtomicU64 = AtomicU64::new(0);
    let mut h = std::collections::hash_map::RandomState::new().build_hasher();
    h.write_u64(COUNTER.fetch_add(1, Ordering::Relaxed));
    let now = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_nanos());
    h.write_u128(now);
    h.finish()
}

/// Creates a new temporary file beside `target` (same directory, same extension),
/// exclusively and with mode 0600, and records it so that a signal removes it.
fn create_temp(target: &Path) -> Result<(fs::File, PathBuf)> {
    let dir = parent_dir(target);
    let name = target
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "output".into());
    let ext = target
        .extension()
        .map(|e| format!(".{}", e.to_string_lossy()))
        .unwrap_or_default();
    let mut last_error = None;
    for _ in 0..64 {
        let tmp = dir.join(format!(
            ".{name}.upright-tmp-{}-{:016x}{ext}",
            std::process::id(),
            random_u64()
        ));
        let mut p = pending();
        match fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .mode(0o600)
            .open(&tmp)
        {
            Ok(f) => {
                p.temps_in_progress.push(tmp.clone());
                return Ok((f, tmp));
            }
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => last_error = Some(e),
            Err(e) => {
                return Err(e).with_context(|| format!("cannot create a file in {}", dir.display()))
            }
        }
    }
    Err(last_error.expect("64 tries")).context("no free temporary name")
}

/// Forgets a temporary file that was removed.
fn discard(tmp: &Path) {
    let mut p = pending();
    let _ = fs::remove_file(tmp);
    p.temps_in_progress.retain(|t| t != tmp);
}

/// Marks a written temporary file as staged for `target`, with `target`'s mode.
fn stage(tmp: PathBuf, target: PathBuf) -> Result<()> {
    let mode = final_mode(&target);
    fs::set_permissions(&tmp, fs::Permissions::from_mode(mode))
        .with_context(|| format!("cannot set the mode of {}", tmp.display()))?;
    let mut p = pending();
    p.temps_in_progress.retain(|t| t != &tmp);
    p.staged.push(Staged { temp: tmp, target });
    Ok(())
}

/// The mode the finished file gets: an existing target's, else 0666 less the umask.
fn final_mode(target: &Path) -> u32 {
    match fs::metadata(target) {
        Ok(m) => m.permissions().mode() & 0o7777,
        Err(_) => 0o666 & !umask(),
    }
}

/// The process's umask, read from /proc (changing it to read it would race with
/// other threads); 0o022 when /proc is not there.
fn umask() -> u32 {
    fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines()
                .find_map(|l| l.strip_prefix("Umask:"))
                .and_then(|v| u32::from_str_radix(v.trim(), 8).ok())
        })
        .unwrap_or(0o022)
}

/// Stages `bytes` for `target`.
pub fn write_atomic(target: &Path, bytes: &[u8]) -> Result<()> {
    write_atomic_with(target, |f| f.write_all(bytes).map_err(Into::into))
}

/// Bytes written between two starts of the kernel's writeback of a temporary file
/// (our choice: 8 MiB, about 23,000 population rows. The final `fsync` of a
/// 360 MB population file took 0.12–0.14 s on its own, with both cores idle,
/// before the writeback started early; docs/performance.md, "Session 10").
pub const WRITEBACK_BYTES: u64 = 8 << 20;

/// Bytes written between two requests to the `Syncer` thread to make what is
/// written so far durable (`fdatasync`), so that the final `fsync`, which the
/// rename waits for, has little left to do (our choice: 64 MiB, about 180,000
/// population rows, five requests for a 1M population. On the Zen 5 guest of
/// session 15 the writeback that `sync_file_range` starts no longer made the final
/// `fsync` short: it still took 0.157–0.18 s of a 1M population's ≈ 2.8 s, both
/// cores idle; with these requests 0.013–0.016 s. docs/performance.md, "Session 15").
pub const DURABLE_BYTES: u64 = 64 << 20;

/// A thread that makes a temporary file's bytes durable while the run goes on
/// (`fdatasync` on a clone of its descriptor; the thread mostly waits for the
/// disk). Requests are coalesced: one waits at most.
/// The clone shares the file's open file description, and Linux reports a
/// writeback error once per description: so the thread keeps the first error it
/// gets, and the final sync reports it ([`OutputFile::sync_all`]), or the error
/// would be lost and a damaged file renamed into place.
struct Syncer {
    requests: std::sync::mpsc::SyncSender<()>,
    /// The syncs done and the first error.
    thread: std::thread::JoinHandle<(u64, std::io::Result<()>)>,
}

impl Syncer {
    /// The thread for `file`, or `None` if it cannot be had (then the final
    /// `fsync` does all of the work, as without it).
    fn start(file: &fs::File) -> Option<Syncer> {
        let clone = file.try_clone().ok()?;
        let (requests, inbox) = std::sync::mpsc::sync_channel::<()>(1);
        let thread = std::thread::Builder::new()
            .name("upright-sync".into())
            .spawn(move || {
                let (mut syncs, mut first_error) = (0, Ok(()));
                while inbox.recv().is_ok() {
                    let r = clone.sync_data();
                    syncs += 1;
                    if first_error.is_ok() {
                        first_error = r;
                    }
                }
                (syncs, first_error)
            })
            .ok()?;
        Some(Syncer { requests, thread })
    }

    /// Asks for a sync, unless one is already waiting.
    fn request(&self) {
        let _ = self.requests.try_send(());
    }

    /// Ends the thread, after the sync it may be in and the one that may wait,
    /// and returns the syncs it did and its first error.
    fn finish(self) -> (u64, std::io::Result<()>) {
        drop(self.requests);
        self.thread.join().unwrap_or_else(|_| {
            let e = std::io::Error::other("the output's sync thread panicked");
            (0, Err(e))
        })
    }
}

/// The file an output is written to: a temporary file whose writeback to the disk
/// starts every [`WRITEBACK_BYTES`] (Linux `sync_file_range`, which starts it
/// without waiting for it to finish, though it may wait for room in the device's
/// queue) and whose bytes are made durable every [`DURABLE_BYTES`] by a
/// `Syncer` thread, so a large output is on the disk when the run ends and the
/// final `fsync` waits only for the rest; or a special target, written as it is.
pub struct OutputFile {
    file: fs::File,
    /// Whether writeback is started (a temporary file; not a device or a FIFO).
    writeback: bool,
    written: u64,
    /// Bytes whose writeback has been started.
    started: u64,
    /// Bytes between two durability requests ([`DURABLE_BYTES`]), and the bytes
    /// written at the last request.
    durable_every: u64,
    requested: u64,
    /// Started at the first request.
    syncer: Option<Syncer>,
    /// The syncs the [`Syncer`] did (for the test).
    synced: u64,
}

impl OutputFile {
    fn new(file: fs::File, writeback: bool) -> Self {
        OutputFile {
            file,
            writeback,
            written: 0,
            started: 0,
            durable_every: DURABLE_BYTES,
            requested: 0,
            syncer: None,
            synced: 0,
        }
    }

    /// Asks the [`Syncer`] (started the first time) to make the bytes written so
    /// far durable.
    fn request_durability(&mut self) {
        if self.syncer.is_none() {
            self.syncer = Syncer::start(&self.file);
        }
        if let Some(s) = &self.syncer {
            s.request();
        }
        self.requested = self.written;
    }

    /// Every byte durable (`fsync`), after the [`Syncer`] has ended; its first
    /// error, if it had one, instead.
    fn sync_all(&mut self) -> std::io::Result<()> {
        if let Some(s) = self.syncer.take() {
            let (syncs, first_error) = s.finish();
            self.synced += syncs;
            first_error?;
        }
        self.file.sync_all()
    }

    /// Starts the writeback of the bytes written since the last start. A hint:
    /// an error here (none is expected) shows again in the final `fsync`.
    #[cfg(target_os = "linux")]
    fn start_writeback(&mut self) {
        use std::os::fd::AsRawFd;
        let (from, len) = (self.started as i64, (self.written - self.started) as i64);
        // SAFETY: a plain system call on an open descriptor, no memory passed.
        unsafe {
            libc::sync_file_range(
                self.file.as_raw_fd(),
                from,
                len,
                libc::SYNC_FILE_RANGE_WRITE,
            );
        }
        self.started = self.written;
    }

    #[cfg(not(target_os = "linux"))]
    fn start_writeback(&mut self) {}
}

impl Write for OutputFile {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        let n = self.file.write(buf)?;
        self.written += n as u64;
        if self.writeback && self.written - self.started >= WRITEBACK_BYTES {
            self.start_writeback();
            if self.written - self.requested >= self.durable_every {
                self.request_durability();
            }
        }
        Ok(n)
    }

    fn flush(&mut self) -> std::io::Result<()> {
        self.file.flush()
    }
}

/// No sync thread outlives its file (on an error the file is dropped unsynced,
/// and its thread ends after the syncs it may be in or have waiting; their result
/// does not matter: the file is removed).
impl Drop for OutputFile {
    fn drop(&mut self) {
        if let Some(s) = self.syncer.take() {
            let _ = s.finish();
        }
    }
}

/// Creates a temporary file, lets `fill` write it, and stages it for `target`
/// ([`commit`] renames it). On any error the temporary file is removed. A special
/// target (see [`is_special`]) is opened and written in place instead.
pub fn write_atomic_with(
    target: &Path,
    fill: impl FnOnce(&mut OutputFile) -> Result<()>,
) -> Result<()> {
    if is_special(target) {
        let f = fs::OpenOptions::new()
            .write(true)
            .open(target)
            .with_context(|| format!("cannot open {}", target.display()))?;
        return fill(&mut OutputFile::new(f, false));
    }
    let real = resolve(target);
    let (f, tmp) = create_temp(&real)?;
    let mut f = OutputFile::new(f, true);
    let result = fill(&mut f).and_then(|()| {
        f.sync_all()
            .with_context(|| format!("cannot write {}", real.display()))
    });
    drop(f);
    match result {
        Ok(()) => stage(tmp.clone(), real).inspect_err(|_| discard(&tmp)),
        Err(e) => {
            discard(&tmp);
            Err(e)
        }
    }
}

/// Lets `render` write to a temporary path (for libraries that want a path, like
/// plotters; the path keeps the target's extension, which image encoders go by),
/// then stages it for `target`. On error the temporary file is removed.
pub fn render_atomic(target: &Path, render: impl FnOnce(&Path) -> Result<()>) -> Result<()> {
    if is_special(target) {
        // Render to a temporary file elsewhere, then copy it into the device.
        let name = target.file_name().unwrap_or_default();
        let (f, tmp) = create_temp(&std::env::temp_dir().join(name))?;
        drop(f);
        let result = render(&tmp).and_then(|()| {
            let bytes = fs::read(&tmp).with_context(|| format!("cannot read {}", tmp.display()))?;
            write_atomic(target, &bytes)
        });
        discard(&tmp);
        return result;
    }
    let real = resolve(target);
    let (f, tmp) = create_temp(&real)?;
    drop(f);
    match render(&tmp) {
        Ok(()) => stage(tmp.clone(), real).inspect_err(|_| discard(&tmp)),
        Err(e) => {
            discard(&tmp);
            Err(e)
        }
    }
}

/// `fs::create_dir_all`, remembering the directories it created so that a failing
/// run can remove them again.
pub fn create_dir_all(dir: &Path) -> Result<()> {
    let mut missing = Vec::new();
    let mut d = Some(dir);
    while let Some(p) = d.filter(|p| !p.as_os_str().is_empty() && !p.exists()) {
        missing.push(p.to_path_buf());
        d = p.parent();
    }
    fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    pending().created_dirs.extend(missing.into_iter().rev());
    Ok(())
}

/// Renames every staged file over its target: the run succeeded. Stops at the
/// first failure and removes the temporary files left.
pub fn commit() -> Result<()> {
    let mut p = pending();
    let staged = std::mem::take(&mut p.staged);
    p.created_dirs.clear();
    let mut result = Ok(());
    for s in staged {
        if result.is_ok() {
            result = fs::rename(&s.temp, &s.target)
                .with_context(|| format!("cannot write {}", s.target.display()));
        }
        if result.is_err() {
            let _ = fs::remove_file(&s.temp);
        }
    }
    result
}

/// Removes every staged and half-written temporary file, and the directories the
/// run created if they are empty: the run failed, no target changes.
pub fn rollback() {
    rollback_locked(&mut pending());
}

fn rollback_locked(p: &mut Pending) {
    for s in p.staged.drain(..) {
        let _ = fs::remove_file(&s.temp);
    }
    for t in p.temps_in_progress.drain(..) {
        let _ = fs::remove_file(&t);
    }
    for d in p.created_dirs.drain(..).rev() {
        let _ = fs::remove_dir(&d);
    }
}

/// Rolls back and exits with `code`, holding the lock so that no new temporary
/// file appears meanwhile (for signals; any thread may call it).
pub fn abort(code: i32) -> ! {
    let mut p = pending();
    rollback_locked(&mut p);
    std::process::exit(code)
}

/// Checks, before anything runs, that `path` (given with `flag`) can be written as
/// a file: not a directory, in a directory that exists and takes new files.
pub fn check_file(flag: &str, path: &Path) -> CliResult {
    let shown = path.display();
    if is_special(path) {
        return Ok(());
    }
    let real = resolve(path);
    if real.is_dir() {
        return Err(unwritable(format!(
            "{flag} {shown}: is a directory\n  fix: name a file, e.g. {flag} {}",
            path.join("out.csv").display()
        )));
    }
    let dir = parent_dir(&real);
    match fs::metadata(&dir) {
        Ok(m) if m.is_dir() => {}
        Ok(_) => {
            return Err(unwritable(format!(
                "{flag} {shown}: {} is a file, not a directory\n  fix: choose a path in an existing directory",
                dir.display()
            )))
        }
        Err(_) => {
            return Err(unwritable(format!(
                "{flag} {shown}: the directory {} does not exist\n  fix: create it first (mkdir -p {}) or choose another path",
                dir.display(),
                dir.display()
            )))
        }
    }
    probe(flag, path, &real)?;
    remove_stale_temps(&dir, &real);
    claim(flag, path, &dir, &real)
}

/// Removes the temporary files of `target` that a killed run left (SIGKILL cannot
/// be caught): `.NAME.upright-tmp-PID-RANDOM…` whose PID is not a running process.
/// Only where /proc lists the processes; another machine's runs on a shared
/// directory would look dead, so nothing is removed when /proc is missing.
fn remove_stale_temps(dir: &Path, target: &Path) {
    let Some(name) = target.file_name().map(|n| n.to_string_lossy().into_owned()) else {
        return;
    };
    if !Path::new("/proc/self").exists() {
        return;
    }
    let prefix = format!(".{name}.upright-tmp-");
    let Ok(entries) = fs::read_dir(dir) else {
        return;
    };
    for entry in entries.flatten() {
        let file = entry.file_name().to_string_lossy().into_owned();
        let Some((pid, random)) = file.strip_prefix(&prefix).and_then(|r| r.split_once('-')) else {
            continue;
        };
        let ours = random.len() >= 16 && random[..16].bytes().all(|b| b.is_ascii_hexdigit());
        let dead = pid
            .parse::<u32>()
            .is_ok_and(|p| p != std::process::id() && !Path::new(&format!("/proc/{p}")).exists());
        let file = entry.file_type().is_ok_and(|t| t.is_file());
        if ours && dead && file && fs::remove_file(entry.path()).is_ok() {
            errln!(
                "note: removed {}, left by a killed run (process {pid})",
                entry.path().display()
            );
        }
    }
}

/// Refuses a second output of the run that names the same file as an earlier one
/// (`--output x.csv --summary x.csv`: the second would silently replace the first).
fn claim(flag: &str, path: &Path, dir: &Path, real: &Path) -> CliResult {
    static CLAIMED: Mutex<Vec<(PathBuf, String)>> = Mutex::new(Vec::new());
    let key = fs::canonicalize(dir)
        .unwrap_or_else(|_| dir.to_path_buf())
        .join(real.file_name().unwrap_or_default());
    let mut claimed = CLAIMED.lock().unwrap_or_else(|e| e.into_inner());
    if let Some((_, other)) = claimed.iter().find(|(k, _)| *k == key) {
        return Err(CliError::Input(format!(
            "{flag} {}: the same file as {other}\n  fix: give each output its own file",
            path.display()
        )));
    }
    claimed.push((key, format!("{flag} {}", path.display())));
    Ok(())
}

/// Checks, before anything runs, that `dir` (given with `flag`) is a directory, or
/// can be created as one.
pub fn check_dir(flag: &str, dir: &Path) -> CliResult {
    let shown = dir.display();
    let mut existing = dir;
    while !existing.as_os_str().is_empty() && fs::symlink_metadata(existing).is_err() {
        existing = existing.parent().unwrap_or(Path::new(""));
    }
    if existing.as_os_str().is_empty() {
        existing = Path::new(".");
    }
    if !existing.is_dir() {
        return Err(unwritable(format!(
            "{flag} {shown}: {} is not a directory\n  fix: name a directory for the figures, e.g. {flag} figs",
            existing.display()
        )));
    }
    probe(flag, dir, &existing.join("probe"))
}

/// Creates and removes a temporary file where `real` would be written.
fn probe(flag: &str, path: &Path, real: &Path) -> CliResult {
    let (f, tmp) = create_temp(real).map_err(|e| {
        unwritable(format!(
            "{flag} {}: cannot write there ({})\n  fix: choose a directory you can write to",
            path.display(),
            e.root_cause()
        ))
    })?;
    drop(f);
    discard(&tmp);
    Ok(())
}

/// An output that cannot be written: exit status 1 (README, "Exit status").
fn unwritable(message: String) -> CliError {
    CliError::Other(anyhow::anyhow!(message))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A FIFO (like /dev/null or /dev/stdout, not a regular file) is written in place:
    /// the reader gets the bytes and the FIFO is still a FIFO afterwards. Renaming over
    /// it would have replaced it with a regular file.
    #[test]
    fn special_files_are_written_in_place_not_replaced() {
        let dir = tempfile::tempdir().unwrap();
        let fifo = dir.path().join("pipe");
        let made = std::process::Command::new("mkfifo").arg(&fifo).status();
        if !made.is_ok_and(|s| s.success()) {
            eprintln!("mkfifo unavailable; skipped");
            return;
        }
        assert!(is_special(&fifo));
        let reader = {
            let fifo = fifo.clone();
            std::thread::spawn(move || fs::read(fifo).unwrap())
        };
        write_atomic(&fifo, b"rows\n").unwrap();
        assert_eq!(reader.join().unwrap(), b"rows\n");
        assert!(is_special(&fifo), "the FIFO must not have been replaced");
        assert!(!is_special(&dir.path().join("absent")));
    }

    /// Starting the writeback early changes nothing in the file: bytes written
    /// in uneven pieces across several [`WRITEBACK_BYTES`] read back the same, and
    /// the writeback was started along the way (on Linux).
    #[test]
    fn early_writeback_keeps_every_byte() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("big.csv");
        let mut f = OutputFile::new(fs::File::create(&path).unwrap(), true);
        let want: Vec<u8> = (0..5 * WRITEBACK_BYTES / 2)
            .map(|i| (i % 251) as u8)
            .collect();
        for piece in want.chunks(1_000_003) {
            f.write_all(piece).unwrap();
        }
        f.flush().unwrap();
        if cfg!(target_os = "linux") {
            assert_eq!(
                f.started,
                2 * WRITEBACK_BYTES.div_ceil(1_000_003) * 1_000_003
            );
        }
        drop(f);
        assert!(fs::read(&path).unwrap() == want, "the bytes differ");
    }

    /// Making the bytes durable on a thread while they are written (on a clone of
    /// the descriptor) changes nothing in the file: bytes written in uneven pieces
    /// across several requests read back the same; and the thread did sync, and
    /// reported its syncs when the file was synced.
    #[test]
    fn durability_requests_keep_every_byte() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("big.csv");
        let mut f = OutputFile::new(fs::File::create(&path).unwrap(), true);
        f.durable_every = WRITEBACK_BYTES;
        let want: Vec<u8> = (0..7 * WRITEBACK_BYTES / 2)
            .map(|i| (i % 253) as u8)
            .collect();
        for piece in want.chunks(999_983) {
            f.write_all(piece).unwrap();
        }
        assert!(f.syncer.is_some(), "no sync was requested");
        assert!(
            f.requested >= 3 * WRITEBACK_BYTES,
            "{} requested",
            f.requested
        );
        f.sync_all().unwrap();
        assert!(f.synced >= 1, "the sync thread did no sync");
        drop(f);
        assert!(fs::read(&path).unwrap() == want, "the bytes differ");
    }

    /// Temporary names are unpredictable (64 random bits), the files new (O_EXCL)
    /// and private (0600) while written.
    #[test]
    fn temporary_files_are_random_exclusive_and_private() {
        let dir = tempfile::tempdir().unwrap();
        let target = dir.path().join("x.csv");
        let (_a, pa) = create_temp(&target).unwrap();
        let (_b, pb) = create_temp(&target).unwrap();
        assert_ne!(pa, pb);
        let prefix = format!(".x.csv.upright-tmp-{}-", std::process::id());
        for p in [&pa, &pb] {
            let name = p.file_name().unwrap().to_string_lossy().into_owned();
            let random = name
                .strip_prefix(&prefix)
                .unwrap()
                .strip_suffix(".csv")
                .unwrap();
            assert_eq!(random.len(), 16, "{name}");
            let mode = fs::metadata(p).unwrap().permissions().mode() & 0o777;
            assert_eq!(mode, 0o600);
        }
        discard(&pa);
        discard(&pb);
        assert_eq!(fs::read_dir(dir.path()).unwrap().count(), 0);
    }

    #[test]
    fn resolve_follows_relative_and_dangling_links() {
        let dir = tempfile::tempdir().unwrap();
        let link = dir.path().join("link.csv");
        std::os::unix::fs::symlink("sub/real.csv", &link).unwrap();
        assert_eq!(resolve(&link), dir.path().join("sub/real.csv"));
        let plain = dir.path().join("plain.csv");
        assert_eq!(resolve(&plain), plain);
    }
}
