//! Byte-offset spans into a source, and the line/column index used to report them.
//!
//! Every AST node carries a `Span`; later phases keep spans (or origin ids that map back to one), so that a
//! problem found at grounding or evaluation time can still point at the source line. The source is part of
//! the span (a [`FileId`] into the [`crate::source::SourceMap`]), as in Typst and Ruff: a clause given with
//! `--set`, a `--query` atom or a line typed at the REPL is a source of its own, so a diagnostic in it points
//! into the text the user typed, under that source's label.

use serde::Serialize;

/// The index of a source in its [`crate::source::SourceMap`]. `FileId::default()` is the first source
/// added, which is the program file wherever there is one.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize)]
pub struct FileId(pub u32);

/// A half-open byte range `start..end` in one source. Spans order by source, then position.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize)]
pub struct Span {
    pub file: FileId,
    pub start: u32,
    pub end: u32,
}

impl Span {
    /// A span in the first source (`FileId::default()`).
    pub fn new(start: usize, end: usize) -> Span {
        Span::in_file(FileId::default(), start, end)
    }

    /// A span in source `file`.
    pub fn in_file(file: FileId, start: usize, end: usize) -> Span {
        Span {
            file,
            start: start as u32,
            end: end as u32,
        }
    }

    /// The smallest span covering both (in `self`'s source: spans of two sources do not combine).
    pub fn to(self, other: Span) -> Span {
        if self.file != other.file {
            return self;
        }
        Span {
            file: self.file,
            start: self.start.min(other.start),
            end: self.end.max(other.end),
        }
    }

    pub fn range(self) -> std::ops::Range<usize> {
        self.start as usize..self.end as usize
    }
}

/// Maps byte offsets to 1-based line and column numbers (columns count characters, not bytes).
#[derive(Clone, Debug)]
pub struct LineIndex {
    line_starts: Vec<usize>,
    text: String,
}

impl LineIndex {
    pub fn new(text: &str) -> LineIndex {
        let mut line_starts = vec![0];
        for (offset, byte) in text.bytes().enumerate() {
            if byte == b'\n' {
                line_starts.push(offset + 1);
            }
        }
        LineIndex {
            line_starts,
            text: text.to_string(),
        }
    }

    /// 1-based (line, column) of a byte offset; offsets past the end clamp to the end.
    pub fn line_col(&self, offset: u32) -> (usize, usize) {
        let offset = (offset as usize).min(self.text.len());
        let line_idx = match self.line_starts.binary_search(&offset) {
            Ok(idx) => idx,
            Err(idx) => idx - 1,
        };
        let line_start = self.line_starts[line_idx];
        let column = self
            .text
            .get(line_start..offset)
            .map_or(offset - line_start, |s| s.chars().count());
        (line_idx + 1, column + 1)
    }
}
