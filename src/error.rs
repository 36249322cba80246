//! The one error type of the crate: every failure a user can cause ends here, with a message
//! that names the file, line or argument at fault.

use std::path::PathBuf;

/// Everything that can go wrong in gaitmap.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A file could not be opened, read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file involved.
        path: PathBuf,
        /// What the operating system said.
        source: std::io::Error,
    },
    /// A line of an input file is malformed.
    #[error("{path}:{line}: {msg}")]
    Parse {
        /// The input file.
        path: PathBuf,
        /// 1-based line number.
        line: usize,
        /// What is wrong with it.
        msg: String,
    },
    /// An input file is wrong as a whole (not tied to one line).
    #[error("{path}: {msg}")]
    Input {
        /// The input file.
        path: PathBuf,
        /// What is wrong with it.
        msg: String,
    },
    /// A command-line argument or parameter is out of range.
    #[error("invalid {name}: {msg}")]
    Param {
        /// The argument or parameter name, as the user typed it.
        name: String,
        /// What is wrong with it.
        msg: String,
    },
    /// A `.gmap` file is truncated, corrupted or from a newer version.
    #[error("{path}: {msg}")]
    Format {
        /// The map file.
        path: PathBuf,
        /// What is wrong with it.
        msg: String,
    },
    /// A backend is not available on this machine.
    #[error("backend {backend}: {msg}")]
    Backend {
        /// The backend's name.
        backend: String,
        /// Why it cannot run.
        msg: String,
    },
    /// The planner found no plan. `exhausted`: it stopped at its expansion or memory budget, so
    /// a plan may still exist; otherwise it explored every state it could reach.
    #[error("{msg}")]
    Search {
        /// Whether a budget stopped the search (rather than the open list emptying).
        exhausted: bool,
        /// What happened and what to try.
        msg: String,
    },
    /// A picture could not be drawn or encoded.
    #[error("drawing the picture failed: {msg}")]
    Render {
        /// What the drawing library said.
        msg: String,
    },
    /// The user interrupted a long job; nothing was left half-written.
    #[error("interrupted; no output was written")]
    Interrupted,
}

/// Result alias used throughout gaitmap.
pub type Result<T, E = Error> = std::result::Result<T, E>;

impl Error {
    /// Shorthand for a parameter error.
    pub fn param(name: impl Into<String>, msg: impl Into<String>) -> Self {
        Error::Param { name: name.into(), msg: msg.into() }
    }

    /// Shorthand for an I/O error on a path.
    pub fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        Error::Io { path: path.into(), source }
    }
}
