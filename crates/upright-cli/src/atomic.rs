//! Output files appear complete or not at all: write to a temporary file beside the
//! target, then rename it over the target. A failing run leaves an existing file as
//! it was. A target that exists and is not a regular file (`/dev/null`,
//! `/dev/stdout`, a FIFO) is written in place: renaming over it would replace the
//! device with a file.

use anyhow::{Context, Result};
use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};

/// A temporary path in the same directory as `target` (so the rename is atomic).
pub fn temp_path_for(target: &Path) -> PathBuf {
    let name = target
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "output".into());
    let tmp = format!(".{name}.upright-tmp-{}", std::process::id());
    target.with_file_name(tmp)
}

/// Whether `target` exists and is something other than a regular file or a
/// directory: a device or a FIFO, written in place and never replaced.
pub fn is_special(target: &Path) -> bool {
    fs::metadata(target).is_ok_and(|m| !m.is_file() && !m.is_dir())
}

/// Writes `bytes` to `target` atomically.
pub fn write_atomic(target: &Path, bytes: &[u8]) -> Result<()> {
    write_atomic_with(target, |f| f.write_all(bytes).map_err(Into::into))
}

/// Creates a temporary file, lets `fill` write it, then renames it to `target`.
/// On any error the temporary file is removed and `target` is untouched. A special
/// target (see [`is_special`]) is opened and written in place instead.
pub fn write_atomic_with(
    target: &Path,
    fill: impl FnOnce(&mut fs::File) -> Result<()>,
) -> Result<()> {
    if is_special(target) {
        let mut f = fs::OpenOptions::new()
            .write(true)
            .open(target)
            .with_context(|| format!("cannot open {}", target.display()))?;
        return fill(&mut f);
    }
    let tmp = temp_path_for(target);
    let result = (|| {
        let mut f =
            fs::File::create(&tmp).with_context(|| format!("cannot create {}", tmp.display()))?;
        fill(&mut f)?;
        f.sync_all().ok();
        fs::rename(&tmp, target).with_context(|| format!("cannot write {}", target.display()))
    })();
    if result.is_err() {
        let _ = fs::remove_file(&tmp);
    }
    result
}

/// Lets `render` write to a temporary path (for libraries that want a path, like
/// plotters), then renames it to `target`. On error the temporary file is removed.
pub fn render_atomic(target: &Path, render: impl FnOnce(&Path) -> Result<()>) -> Result<()> {
    if is_special(target) {
        // Render to a temporary file elsewhere, then copy it into the device.
        let dir = std::env::temp_dir();
        let name = target
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        let tmp = dir
            .join(format!(".{name}.upright-tmp-{}", std::process::id()))
            .with_extension(target.extension().unwrap_or_default());
        let result = render(&tmp).and_then(|()| {
            let bytes = fs::read(&tmp).with_context(|| format!("cannot read {}", tmp.display()))?;
            write_atomic(target, &bytes)
        });
        let _ = fs::remove_file(&tmp);
        return result;
    }
    let ext = target
        .extension()
        .map(|e| e.to_string_lossy().into_owned())
        .unwrap_or_default();
    // Keep the extension: image encoders choose the format from it.
    let tmp = temp_path_for(target).with_extension(ext);
    let result = render(&tmp).and_then(|()| {
        fs::rename(&tmp, target).with_context(|| format!("cannot write {}", target.display()))
    });
    if result.is_err() {
        let _ = fs::remove_file(&tmp);
    }
    result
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
}
