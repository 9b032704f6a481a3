//! The library's error type. Every variant that comes from a file names the file, and where the
//! problem has a place in it, the line and column, so a message says what to fix and where.

use std::path::PathBuf;

/// Errors from loading, validating and animating.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    // `reason`, not `source`: the message already holds it, and error chains would print it twice.
    #[error("{}: cannot read: {reason}", file.display())]
    Io {
        file: PathBuf,
        reason: std::io::Error,
    },

    /// A problem at a known place in a text file.
    #[error("{}:{line}:{col}: {message}", file.display())]
    At {
        file: PathBuf,
        line: usize,
        col: usize,
        message: String,
    },

    /// A problem with a whole file (a skeleton with a cycle, a clip with no keys).
    #[error("{}: {message}", file.display())]
    InFile { file: PathBuf, message: String },

    #[error(transparent)]
    Gpu(#[from] crate::gpu::GpuError),

    /// A problem with data built in memory, outside any file.
    #[error("{0}")]
    Invalid(String),
}

impl Error {
    pub fn at(file: impl Into<PathBuf>, pos: TextPos, message: impl Into<String>) -> Self {
        Error::At {
            file: file.into(),
            line: pos.line,
            col: pos.col,
            message: message.into(),
        }
    }

    pub fn in_file(file: impl Into<PathBuf>, message: impl Into<String>) -> Self {
        Error::InFile {
            file: file.into(),
            message: message.into(),
        }
    }
}

/// A 1-based line and column in a text file.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct TextPos {
    pub line: usize,
    pub col: usize,
}

impl TextPos {
    /// The line and column of byte `offset` in `text` (columns count characters).
    pub fn of_offset(text: &str, offset: usize) -> Self {
        let offset = offset.min(text.len());
        let before = &text.as_bytes()[..offset];
        let line = before.iter().filter(|&&b| b == b'\n').count() + 1;
        let line_start = before
            .iter()
            .rposition(|&b| b == b'\n')
            .map_or(0, |i| i + 1);
        let col = String::from_utf8_lossy(&before[line_start..])
            .chars()
            .count()
            + 1;
        TextPos { line, col }
    }
}

pub type Result<T, E = Error> = std::result::Result<T, E>;
