//! The one error type of the doubt crate. Every failure a user can cause (a bad flight log, a theta that does
//! not fit the program, a model file from another schema) becomes a `DoubtError` whose message names the
//! place: the file and line of a log row, the feature and both sides of a schema mismatch, the tensor of a
//! model file. The CLI prints it and exits non-zero; nothing in this crate panics on user input.

use std::fmt;
use std::path::{Path, PathBuf};

#[derive(Debug)]
pub enum DoubtError {
    /// The program's doubt features, a theta, or a model's schema do not fit together.
    Schema(String),
    /// A flight log or its mapping file is wrong; `line` is 1-based when the problem is one row.
    Log {
        path: PathBuf,
        line: Option<u64>,
        message: String,
    },
    /// A model file cannot be read as a doubt model.
    Model { path: PathBuf, message: String },
    /// Reading or writing a file failed.
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    /// Training or inference in candle failed (shapes, numerics).
    Training(String),
    /// A bad argument (a method name, a grid size, a sample count).
    Usage(String),
}

impl DoubtError {
    pub fn io(path: &Path, source: std::io::Error) -> DoubtError {
        DoubtError::Io {
            path: path.to_path_buf(),
            source,
        }
    }

    pub fn log_row(path: &Path, line: u64, message: impl Into<String>) -> DoubtError {
        DoubtError::Log {
            path: path.to_path_buf(),
            line: Some(line),
            message: message.into(),
        }
    }

    pub fn log_file(path: &Path, message: impl Into<String>) -> DoubtError {
        DoubtError::Log {
            path: path.to_path_buf(),
            line: None,
            message: message.into(),
        }
    }

    pub fn model(path: &Path, message: impl Into<String>) -> DoubtError {
        DoubtError::Model {
            path: path.to_path_buf(),
            message: message.into(),
        }
    }
}

impl fmt::Display for DoubtError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            DoubtError::Schema(message) => write!(f, "{message}"),
            DoubtError::Log {
                path,
                line: Some(line),
                message,
            } => write!(f, "{}:{line}: {message}", path.display()),
            DoubtError::Log {
                path,
                line: None,
                message,
            } => write!(f, "{}: {message}", path.display()),
            DoubtError::Model { path, message } => write!(f, "{}: {message}", path.display()),
            DoubtError::Io { path, source } => write!(f, "{}: {source}", path.display()),
            DoubtError::Training(message) => write!(f, "training failed: {message}"),
            DoubtError::Usage(message) => write!(f, "{message}"),
        }
    }
}

impl std::error::Error for DoubtError {}

impl From<candle_core::Error> for DoubtError {
    fn from(error: candle_core::Error) -> DoubtError {
        DoubtError::Training(error.to_string())
    }
}

/// Writes `bytes` to `path` with the toolchain's atomic writer (`coco_eval::atomic`: a temporary file
/// beside it, renamed when complete, removed on a failure or a signal).
pub fn write_atomically(path: &Path, bytes: &[u8]) -> Result<(), DoubtError> {
    coco_eval::atomic::write_with(path, |writer| writer.write_all(bytes)).map_err(|error| {
        match error {
            coco_eval::atomic::AtomicError::Io { path, source } => DoubtError::io(&path, source),
            other => DoubtError::Usage(format!("cannot write '{}': {other}", path.display())),
        }
    })
}
