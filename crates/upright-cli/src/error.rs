//! The command's two kinds of failure, and their exit statuses.

use std::fmt;

/// A failure of the command.
#[derive(Debug)]
pub enum CliError {
    /// The user's input is wrong: exit status 2. The message names the fix.
    Input(String),
    /// Anything else (I/O, a broken computation): exit status 1.
    Other(anyhow::Error),
}

impl CliError {
    /// The process exit status for this error.
    pub fn exit_code(&self) -> i32 {
        match self {
            CliError::Input(_) => 2,
            CliError::Other(_) => 1,
        }
    }
}

impl fmt::Display for CliError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            CliError::Input(m) => write!(f, "{m}"),
            CliError::Other(e) => write!(f, "{e:#}"),
        }
    }
}

impl From<anyhow::Error> for CliError {
    fn from(e: anyhow::Error) -> Self {
        CliError::Other(e)
    }
}

impl From<upright::files::FileError> for CliError {
    fn from(e: upright::files::FileError) -> Self {
        CliError::Input(e.to_string())
    }
}

impl From<upright::SimulationError> for CliError {
    fn from(e: upright::SimulationError) -> Self {
        match e {
            upright::SimulationError::Invalid(p) => CliError::Input(p.to_string()),
            other => CliError::Input(other.to_string()),
        }
    }
}

/// Result of a command.
pub type CliResult<T = ()> = Result<T, CliError>;
