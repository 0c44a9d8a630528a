//! Errors: bad input (the user's to fix, always located) is kept apart from internal failure
//! (ours to fix).

use std::path::PathBuf;

/// Everything that can go wrong in quadpave.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A file could not be read or written.
    #[error("{}: {source}", path.display())]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// A file could not be parsed; `line` and `column` are 1-based (0 when unknown).
    #[error("{file}:{line}:{column}: {message}")]
    Parse {
        file: String,
        line: usize,
        column: usize,
        message: String,
    },
    /// The domain is not a valid meshing domain; the message says what and where
    /// (which loop, which edge, which coordinate).
    #[error("invalid domain: {0}")]
    InvalidDomain(String),
    /// The options are inconsistent.
    #[error("invalid option: {0}")]
    InvalidOption(String),
    /// A failure inside quadpave on a valid input: a bug, please report it with the input.
    #[error("internal error (please report this with the input): {0}")]
    Internal(String),
    /// An invariant that [`crate::MeshOptions::check_front`] checks after every paving step
    /// broke (debug builds): a bug. Unlike [`Error::Internal`] it is never retried with
    /// another paving strategy, which would hide it.
    #[error("internal error (please report this with the input): invariant broken {0}")]
    Invariant(String),
    /// The work was cancelled (time-out or interrupt).
    #[error("cancelled: {0}")]
    Cancelled(String),
}

impl Error {
    /// True when the user's input (file, domain, options) is at fault.
    pub fn is_input_error(&self) -> bool {
        matches!(
            self,
            Error::Io { .. }
                | Error::Parse { .. }
                | Error::InvalidDomain(_)
                | Error::InvalidOption(_)
        )
    }

    pub fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        Error::Io {
            path: path.into(),
            source,
        }
    }
}

pub type Result<T, E = Error> = std::result::Result<T, E>;
