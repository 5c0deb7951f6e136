//! Writing a trajectory as CSV: a header, then one row per integration node.
//! Undefined cells (the stiffness where θ ≈ 0) are left empty, never "NaN".

use crate::atomic::write_atomic_with;
use anyhow::Result;
use std::io::{BufWriter, Write};
use std::path::Path;
use upright::trajectory::{Trajectory, TRAJECTORY_COLUMNS};

/// Writes `trajectory` to `path` atomically.
pub fn write_trajectory_csv(path: &Path, trajectory: &Trajectory) -> Result<()> {
    write_atomic_with(path, |f| {
        let mut w = BufWriter::new(f);
        writeln!(w, "{}", TRAJECTORY_COLUMNS.join(","))?;
        for i in 0..trajectory.len() {
            let row = trajectory.row(i);
            for (j, v) in row.iter().enumerate() {
                if j > 0 {
                    w.write_all(b",")?;
                }
                if v.is_finite() {
                    write!(w, "{v}")?;
                }
            }
            w.write_all(b"\n")?;
        }
        w.flush()?;
        Ok(())
    })
}
