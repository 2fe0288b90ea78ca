//! Conversion between the toolchain's byte offsets and LSP positions (zero-based line, UTF-16 code units).
//!
//! Spans in the AST and in diagnostics are byte offsets into the UTF-8 text; the protocol counts characters
//! in UTF-16 code units (the default `positionEncoding`, and the only one every client supports). The index
//! keeps the byte offset at which each line starts; a position's line is a binary search, its character the
//! UTF-16 length of the text between the line start and the offset. Both directions clamp instead of
//! failing: an offset inside a multi-byte character moves back to the character's start, a character past
//! the end of its line means the end of the line (as the specification says), and a line past the end of
//! the text means the end of the text. A line ends at `\n`; a `\r` before it is not part of the line.

use lsp_types::{Position, Range};

/// Line starts of one text, for converting offsets both ways.
#[derive(Clone, Debug)]
pub struct PositionIndex {
    /// Byte offset of the first character of each line; the first is 0.
    line_starts: Vec<usize>,
}

impl PositionIndex {
    pub fn new(text: &str) -> PositionIndex {
        let mut line_starts = vec![0];
        line_starts.extend(
            text.bytes()
                .enumerate()
                .filter(|(_, byte)| *byte == b'\n')
                .map(|(offset, _)| offset + 1),
        );
        PositionIndex { line_starts }
    }

    /// The LSP position of a byte offset into `text` (the text the index was built from).
    pub fn position(&self, text: &str, offset: u32) -> Position {
        let offset = floor_char_boundary(text, offset as usize);
        let line_idx = self.line_starts.partition_point(|&start| start <= offset);
        let line_idx = line_idx.saturating_sub(1);
        let line_start = self.line_starts.get(line_idx).copied().unwrap_or(0);
        let character: usize = text
            .get(line_start..offset)
            .map_or(0, |line| line.chars().map(char::len_utf16).sum());
        Position::new(to_u32(line_idx), to_u32(character))
    }

    /// The LSP range of a byte span.
    pub fn range(&self, text: &str, span: coco_grammar::Span) -> Range {
        Range::new(
            self.position(text, span.start),
            self.position(text, span.end.max(span.start)),
        )
    }

    /// The byte offset of an LSP position, clamped to the text.
    pub fn offset(&self, text: &str, position: Position) -> usize {
        let Some(&line_start) = self.line_starts.get(position.line as usize) else {
            return text.len();
        };
        let line_end = self
            .line_starts
            .get(position.line as usize + 1)
            .map_or(text.len(), |next_start| next_start - 1);
        let line = text.get(line_start..line_end).unwrap_or("");
        let line = line.strip_suffix('\r').unwrap_or(line);
        let wanted = position.character as usize;
        let mut n_units = 0;
        for (byte_idx, ch) in line.char_indices() {
            if n_units >= wanted {
                return line_start + byte_idx;
            }
            n_units += ch.len_utf16();
        }
        line_start + line.len()
    }
}

/// The largest character boundary of `text` at or before `offset`.
fn floor_char_boundary(text: &str, offset: usize) -> usize {
    let mut offset = offset.min(text.len());
    while !text.is_char_boundary(offset) {
        offset -= 1;
    }
    offset
}

fn to_u32(value: usize) -> u32 {
    u32::try_from(value).unwrap_or(u32::MAX)
}

#[cfg(test)]
mod tests {
    use super::*;
    use coco_grammar::Span;

    #[test]
    fn ascii_offsets_map_to_lines_and_columns() {
        let text = "a.\nbb :- a.\n";
        let index = PositionIndex::new(text);
        assert_eq!(index.position(text, 0), Position::new(0, 0));
        assert_eq!(index.position(text, 3), Position::new(1, 0));
        assert_eq!(index.position(text, 6), Position::new(1, 3));
        assert_eq!(index.position(text, 12), Position::new(2, 0));
        assert_eq!(index.offset(text, Position::new(1, 3)), 6);
        assert_eq!(index.offset(text, Position::new(2, 0)), 12);
    }

    #[test]
    fn non_ascii_counts_utf16_units() {
        // `é` is 2 bytes and 1 unit, `😀` is 4 bytes and 2 units (a surrogate pair).
        let text = "% é😀\nfoo.\n";
        let index = PositionIndex::new(text);
        let after_emoji = "% é😀".len() as u32;
        assert_eq!(after_emoji, 8);
        assert_eq!(index.position(text, after_emoji), Position::new(0, 5));
        assert_eq!(index.position(text, 4), Position::new(0, 3));
        assert_eq!(index.offset(text, Position::new(0, 5)), 8);
        assert_eq!(index.offset(text, Position::new(0, 3)), 4);
        // Inside the emoji's bytes: back to its start.
        assert_eq!(index.position(text, 6), Position::new(0, 3));
        // Between the two halves of the surrogate pair: the end of the character.
        assert_eq!(index.offset(text, Position::new(0, 4)), 8);
        assert_eq!(
            index.range(text, Span::new(9, 12)),
            Range::new(Position::new(1, 0), Position::new(1, 3))
        );
    }

    #[test]
    fn out_of_range_positions_clamp() {
        let text = "ab\r\ncd";
        let index = PositionIndex::new(text);
        assert_eq!(index.offset(text, Position::new(0, 99)), 2);
        assert_eq!(index.offset(text, Position::new(1, 99)), 6);
        assert_eq!(index.offset(text, Position::new(7, 0)), 6);
        assert_eq!(index.position(text, 999), Position::new(1, 2));
        assert_eq!(index.position("", 5), Position::new(0, 0));
    }
}
