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

/// Turns byte offsets of one text into lines and columns. Line starts are found once; a column
/// is counted from the last place asked for when it lies earlier on the same line, so a parser
/// asking in file order does linear work in all, even on a single very long line.
pub struct TextIndex<'a> {
    bytes: &'a [u8],
    line_starts: Vec<usize>,
    last: std::cell::Cell<(usize, TextPos)>,
}

impl<'a> TextIndex<'a> {
    pub fn new(text: &'a str) -> Self {
        let bytes = text.as_bytes();
        let line_starts = std::iter::once(0)
            .chain(newline_offsets(bytes).map(|i| i + 1))
            .collect();
        TextIndex {
            bytes,
            line_starts,
            last: std::cell::Cell::new((0, TextPos { line: 1, col: 1 })),
        }
    }

    /// The line and column of byte `offset` (columns count characters; an offset inside a
    /// character counts that character as begun).
    pub fn pos(&self, offset: usize) -> TextPos {
        let offset = offset.min(self.bytes.len());
        let line = self.line_starts.partition_point(|&s| s <= offset);
        let line_start = self.line_starts[line - 1];
        let (last_offset, last_pos) = self.last.get();
        let (from, col) = if last_pos.line == line && last_offset <= offset {
            (last_offset, last_pos.col)
        } else {
            (line_start, 1)
        };
        let col = col + count_chars(&self.bytes[from..offset]);
        let pos = TextPos { line, col };
        self.last.set((offset, pos));
        pos
    }

    /// The place just after the last byte.
    pub fn end(&self) -> TextPos {
        self.pos(self.bytes.len())
    }
}

fn newline_offsets(bytes: &[u8]) -> impl Iterator<Item = usize> + '_ {
    bytes
        .iter()
        .enumerate()
        .filter_map(|(i, &b)| (b == b'\n').then_some(i))
}

/// Characters begun in a run of UTF-8 bytes: every byte that is not a continuation byte.
fn count_chars(bytes: &[u8]) -> usize {
    bytes.iter().filter(|&&b| b & 0xC0 != 0x80).count()
}

/// A value from a file, cut short for a message: a file may hold a value of millions of
/// characters.
pub fn short(value: &str) -> std::borrow::Cow<'_, str> {
    const MAX: usize = 40;
    match value.char_indices().nth(MAX) {
        None => value.into(),
        Some((cut, _)) => format!(
            "{}... ({} characters)",
            &value[..cut],
            value.chars().count()
        )
        .into(),
    }
}

/// [`short`] in quotes.
pub fn quoted(value: &str) -> String {
    format!("\"{}\"", short(value))
}

pub type Result<T, E = Error> = std::result::Result<T, E>;
