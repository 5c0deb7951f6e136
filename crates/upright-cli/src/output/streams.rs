//! stdout and stderr that never panic. `println!` panics when stdout is a closed
//! pipe or a full disk; every line the command prints goes through [`out!`](crate::out!) and
//! [`outln!`](crate::outln!) (stdout) or [`errln!`](crate::errln!) (stderr) instead.
//!
//! - stdout closed by its reader (EPIPE, `upright … | head -1`): the reader's
//!   choice, not a failure. Further stdout text is dropped, the run completes (its
//!   files are still written) and the exit status is the run's own.
//! - any other stdout error (ENOSPC, `> /dev/full`): an error, exit status 1, with
//!   one line on stderr (`error: cannot write to stdout: No space left on device …`).
//! - stderr: best effort. A full or closed stderr cannot report anything, so its
//!   errors are ignored; they never panic nor change the exit status.

use crate::error::{CliError, CliResult};
use std::fmt;
use std::io::{self, Write};
use std::sync::atomic::{AtomicBool, Ordering};

static STDOUT_CLOSED: AtomicBool = AtomicBool::new(false);

/// Whether stdout's reader has gone away (a broken pipe was seen).
pub fn stdout_closed() -> bool {
    STDOUT_CLOSED.load(Ordering::SeqCst)
}

/// What a failed stdout write means: `Ok` (and stdout dropped from now on) for a
/// closed pipe, an error for anything else.
pub fn stdout_error(e: io::Error) -> CliResult {
    if e.kind() == io::ErrorKind::BrokenPipe {
        STDOUT_CLOSED.store(true, Ordering::SeqCst);
        Ok(())
    } else {
        Err(CliError::Other(anyhow::anyhow!(
            "cannot write to stdout: {e}"
        )))
    }
}

/// Writes to stdout and flushes (see the module doc for the errors).
pub fn stdout_fmt(args: fmt::Arguments) -> CliResult {
    if stdout_closed() {
        return Ok(());
    }
    let mut out = io::stdout().lock();
    match out.write_fmt(args).and_then(|()| out.flush()) {
        Ok(()) => Ok(()),
        Err(e) => stdout_error(e),
    }
}

/// Writes to stderr, ignoring errors.
pub fn stderr_fmt(args: fmt::Arguments) {
    let mut err = io::stderr().lock();
    let _ = err.write_fmt(args).and_then(|()| err.flush());
}

/// `print!` to stdout; evaluates to a [`CliResult`].
#[macro_export]
macro_rules! out {
    ($($t:tt)*) => { $crate::output::streams::stdout_fmt(format_args!($($t)*)) };
}

/// `println!` to stdout; evaluates to a [`CliResult`].
#[macro_export]
macro_rules! outln {
    () => { $crate::output::streams::stdout_fmt(format_args!("\n")) };
    ($($t:tt)*) => { $crate::output::streams::stdout_fmt(format_args!("{}\n", format_args!($($t)*))) };
}

/// `eprintln!` that never panics.
#[macro_export]
macro_rules! errln {
    ($($t:tt)*) => { $crate::output::streams::stderr_fmt(format_args!("{}\n", format_args!($($t)*))) };
}

/// `eprint!` that never panics.
#[macro_export]
macro_rules! err {
    ($($t:tt)*) => { $crate::output::streams::stderr_fmt(format_args!($($t)*)) };
}
