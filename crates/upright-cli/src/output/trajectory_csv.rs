//! Writing a trajectory as CSV: a header, then one row per integration node.
//! Undefined cells (the stiffness where θ ≈ 0) are left empty, never "NaN".

use crate::output::atomic::write_atomic_with;
use crate::output::numbers::write_num;
use anyhow::Result;
use std::io::{BufWriter, Write};
use std::path::Path;
use upright::sim::{Trajectory, TRAJECTORY_COLUMNS};

/// Writes `trajectory` to `path` atomically.
pub fn write_trajectory_csv(path: &Path, trajectory: &Trajectory) -> Result<()> {
    write_atomic_with(path, |f| {
        let mut w = BufWriter::new(f);
        writeln!(w, "{}", TRAJECTORY_COLUMNS.join(","))?;
        let mut line = String::new();
        for i in 0..trajectory.len() {
            line.clear();
            for (j, v) in trajectory.row(i).iter().enumerate() {
                if j > 0 {
                    line.push(',');
                }
                write_num(&mut line, *v)?;
            }
            line.push('\n');
            w.write_all(line.as_bytes())?;
        }
        w.flush()?;
        Ok(())
    })
}
