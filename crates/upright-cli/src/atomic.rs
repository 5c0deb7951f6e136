//! Output files appear complete or not at all: write to a temporary file beside the
//! target, then rename it over the target. A failing run leaves an existing file as
//! it was.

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

/// Writes `bytes` to `target` atomically.
pub fn write_atomic(target: &Path, bytes: &[u8]) -> Result<()> {
    write_atomic_with(target, |f| f.write_all(bytes).map_err(Into::into))
}

/// Creates a temporary file, lets `fill` write it, then renames it to `target`.
/// On any error the temporary file is removed and `target` is untouched.
pub fn write_atomic_with(
    target: &Path,
    fill: impl FnOnce(&mut fs::File) -> Result<()>,
) -> Result<()> {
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
