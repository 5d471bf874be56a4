//! What can go wrong in a run, in one type: options that do not fit, a solver that refuses its
//! set-up, the messaging, the outputs. Solver failures during a closed loop are not errors:
//! they are recorded in the history and the controller falls back on its previous plan.

use std::io;
use std::path::PathBuf;

/// A run could not be set up, carried out or written.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// An option is out of range, or options do not fit together.
    #[error("--{option}: {reason}")]
    Config {
        /// The option, as on the command line (without `--`).
        option: &'static str,
        /// What is wrong, and what to do instead.
        reason: String,
    },
    /// A solver refused its options or an input.
    #[error(transparent)]
    Solver(#[from] ocp_runtime::Error),
    /// zenoh could not be configured, opened, or used, or a message could not be encoded.
    #[error("zenoh: {0}")]
    Zenoh(String),
    /// A robot process could not be started.
    #[error("cannot start robot process `{}`: {source}", exe.display())]
    Spawn {
        /// The executable.
        exe: PathBuf,
        /// The I/O error.
        source: io::Error,
    },
    /// A message due never came.
    #[error("timed out: {0}")]
    Timeout(String),
    /// A file or a folder could not be written.
    #[error("cannot write `{}`: {source}", path.display())]
    Io {
        /// The file or folder.
        path: PathBuf,
        /// The I/O error.
        source: io::Error,
    },
    /// A figure could not be drawn or written.
    #[error("cannot draw `{}`: {message}", path.display())]
    Plot {
        /// The file being written.
        path: PathBuf,
        /// What the plotting backend said.
        message: String,
    },
}

impl Error {
    /// An [`Error::Config`] of `option`.
    pub(crate) fn config(option: &'static str, reason: impl Into<String>) -> Self {
        Self::Config {
            option,
            reason: reason.into(),
        }
    }

    /// An [`Error::Zenoh`] with the message of `e`.
    pub(crate) fn zenoh(e: impl std::fmt::Display) -> Self {
        Self::Zenoh(e.to_string())
    }
}
