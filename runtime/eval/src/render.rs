//! Rendering of diagnostics for people (text with source snippets, via ariadne) and for tools (JSON).
//!
//! Both renderers take diagnostics together with the [`SourceMap`] their spans point into (each span names
//! its source: the file, a `--set` clause, a REPL line); neither does IO, so the CLI, the REPL and the tests
//! share them. Text rendering draws each diagnostic as an ariadne
//! report under a rustc-style header line (`error[E0101]: unknown predicate`), with the primary label, the
//! secondary labels, `help` and the notes. Colour is a parameter: the caller decides (the CLI turns it on
//! only for a terminal without `NO_COLOR`).
//!
//! Spans come from earlier phases and are trusted as little as user input: before ariadne sees one, it is
//! clamped to the text, widened to whole characters, and an empty span at the end of the file points at the
//! last character. Ariadne also counts line separators that the rest of the toolchain does not (a lone
//! `\r`, vertical tab, form feed, U+0085, U+2028, U+2029); they are replaced by look-alikes of the same
//! byte length in ariadne's copy of the text, so that the line:column it prints is the one
//! [`LineIndex`] gives and the JSON reports.

use ariadne::{CharSet, Color, Config, IndexType, Label, Report, ReportKind};
use coco_grammar::{Diagnostic, FileId, LineIndex, Severity, SourceMap, Span};
use serde::Serialize;
use std::ops::Range;

/// Renders diagnostics as text, one report per diagnostic, separated by blank lines, each snippet taken from
/// the source its span names. Returns the empty string for no diagnostics.
pub fn render_text(diagnostics: &[Diagnostic], sources: &SourceMap, color: bool) -> String {
    // Ariadne's copy of each source, keyed by the source's name (names are unique within a map).
    let display_sources: Vec<(String, String)> = sources
        .iter()
        .map(|(_, source)| {
            (
                source.name.clone(),
                neutralise_line_separators(&source.text),
            )
        })
        .collect();
    let reports: Vec<String> = diagnostics
        .iter()
        .map(|diagnostic| render_one(diagnostic, sources, &display_sources, color))
        .collect();
    reports.join("\n")
}

/// One diagnostic in the JSON output. Positions are 1-based; columns count characters; the end position is
/// the one just after the span (exclusive), as editors expect.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct JsonDiagnostic {
    pub file: String,
    pub code: String,
    pub severity: Severity,
    pub message: String,
    pub line: usize,
    pub column: usize,
    pub end_line: usize,
    pub end_column: usize,
    pub help: Option<String>,
    pub notes: Vec<String>,
    pub labels: Vec<JsonLabel>,
}

/// A secondary label in the JSON output, positioned like [`JsonDiagnostic`].
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct JsonLabel {
    pub message: String,
    pub line: usize,
    pub column: usize,
    pub end_line: usize,
    pub end_column: usize,
}

/// The JSON records of diagnostics, each with the name of the source it points into; the CLI concatenates
/// the records of all files into one array.
pub fn json_diagnostics(diagnostics: &[Diagnostic], sources: &SourceMap) -> Vec<JsonDiagnostic> {
    let empty = LineIndex::new("");
    let line_index_of = |span: Span| {
        sources
            .get(span.file)
            .map_or(&empty, |source| source.line_index())
    };
    diagnostics
        .iter()
        .map(|diagnostic| {
            let line_index = line_index_of(diagnostic.span);
            let (line, column, end_line, end_column) = positions(line_index, diagnostic.span);
            JsonDiagnostic {
                file: sources.name(diagnostic.span.file).to_string(),
                code: diagnostic.code.as_str().to_string(),
                severity: diagnostic.severity,
                message: diagnostic.message.clone(),
                line,
                column,
                end_line,
                end_column,
                help: diagnostic.help.clone(),
                notes: diagnostic.notes.clone(),
                labels: diagnostic
                    .secondary
                    .iter()
                    .map(|label| {
                        let (line, column, end_line, end_column) =
                            positions(line_index_of(label.span), label.span);
                        JsonLabel {
                            message: label.message.clone(),
                            line,
                            column,
                            end_line,
                            end_column,
                        }
                    })
                    .collect(),
            }
        })
        .collect()
}

/// Diagnostics as a JSON array (pretty-printed, one field a line).
pub fn render_json(diagnostics: &[Diagnostic], sources: &SourceMap) -> String {
    json_array(&json_diagnostics(diagnostics, sources))
}

/// Serialises records as a pretty JSON array. Serialising these plain structs cannot fail; should it ever,
/// the result is still valid JSON (an empty array) rather than a crash.
pub fn json_array(records: &[JsonDiagnostic]) -> String {
    serde_json::to_string_pretty(records).unwrap_or_else(|_| "[]".to_string())
}

fn positions(line_index: &LineIndex, span: Span) -> (usize, usize, usize, usize) {
    let (line, column) = line_index.line_col(span.start);
    let (end_line, end_column) = line_index.line_col(span.end.max(span.start));
    (line, column, end_line, end_column)
}

fn render_one(
    diagnostic: &Diagnostic,
    sources: &SourceMap,
    display_sources: &[(String, String)],
    color: bool,
) -> String {
    let header = header_line(diagnostic, color);
    let file_name = sources.name(diagnostic.span.file);
    let display_text_of = |file: FileId| {
        display_sources
            .get(file.0 as usize)
            .map_or("", |(_, text)| text.as_str())
    };
    let display_text = |span: Span| display_text_of(span.file);
    let source = display_text(diagnostic.span);
    // A diagnostic about the whole run (evidence given on the command line is impossible, a file lacks an
    // entry clause) has no place: an empty span at the start and no label. A snippet of line 1 would
    // point at something unrelated, so it is the header, the file and its help and notes.
    if diagnostic.span.start == 0
        && diagnostic.span.end == 0
        && diagnostic.label.is_empty()
        && diagnostic.secondary.is_empty()
    {
        let mut out = format!("{header}\n  in {file_name}\n");
        if let Some(help) = &diagnostic.help {
            out.push_str(&format!("  help: {}\n", one_line(help)));
        }
        for note in &diagnostic.notes {
            out.push_str(&format!("  note: {}\n", one_line(note)));
        }
        return out;
    }
    let primary = char_range(diagnostic.span, source);
    let (severity_color, secondary_color) = match diagnostic.severity {
        Severity::Error => (Color::Red, Color::Blue),
        Severity::Warning => (Color::Yellow, Color::Blue),
    };
    let file_id = file_name.to_string();
    let source_id = |span: Span| sources.name(span.file).to_string();

    // Ariadne underlines only labels that have a message, so an empty label still says something.
    let label_text = if diagnostic.label.is_empty() {
        "here".to_string()
    } else {
        one_line(&diagnostic.label)
    };
    let mut primary_label = Label::new((file_id.clone(), primary.clone()))
        .with_order(0)
        .with_message(label_text);
    if color {
        primary_label = primary_label.with_color(severity_color);
    }
    let kind = match diagnostic.severity {
        Severity::Error => ReportKind::Error,
        Severity::Warning => ReportKind::Warning,
    };
    let config = Config::default()
        .with_color(color)
        .with_index_type(IndexType::Byte)
        .with_char_set(CharSet::Unicode);
    let mut builder = Report::build(kind, (file_id.clone(), primary))
        .with_config(config)
        .with_message(one_line(&diagnostic.message))
        .with_label(primary_label);
    for (label_idx, label) in diagnostic.secondary.iter().enumerate() {
        let order = i32::try_from(label_idx + 1).unwrap_or(i32::MAX);
        let mut secondary = Label::new((
            source_id(label.span),
            char_range(label.span, display_text(label.span)),
        ))
        .with_message(one_line(&label.message));
        secondary = secondary.with_order(order);
        if color {
            secondary = secondary.with_color(secondary_color);
        }
        builder.add_label(secondary);
    }
    if let Some(help) = &diagnostic.help {
        builder.set_help(help);
    }
    for note in &diagnostic.notes {
        builder.add_note(note);
    }

    // Only the sources this diagnostic points into (ariadne indexes the lines of each one it is given).
    let mut used_files = vec![diagnostic.span.file];
    used_files.extend(diagnostic.secondary.iter().map(|label| label.span.file));
    used_files.sort();
    used_files.dedup();
    let used_sources: Vec<(String, &str)> = used_files
        .into_iter()
        .map(|file| (sources.name(file).to_string(), display_text_of(file)))
        .collect();
    let mut buffer = Vec::new();
    let body = match builder
        .finish()
        .write(ariadne::sources(used_sources), &mut buffer)
    {
        // Ariadne writes its own header line ("[E0101] Error: ..."); ours replaces it.
        Ok(()) => {
            let text = String::from_utf8_lossy(&buffer).into_owned();
            text.split_once('\n')
                .map(|(_, rest)| rest.to_string())
                .unwrap_or_default()
        }
        Err(_) => String::new(),
    };
    format!("{header}\n{body}")
}

/// `error[E0101]: unknown predicate`, with the severity and code in bold colour when asked.
fn header_line(diagnostic: &Diagnostic, color: bool) -> String {
    let severity = diagnostic.severity.as_str();
    let code = diagnostic.code.as_str();
    let message = one_line(&diagnostic.message);
    if color {
        let ansi = match diagnostic.severity {
            Severity::Error => "31",
            Severity::Warning => "33",
        };
        format!("\x1b[1;{ansi}m{severity}[{code}]\x1b[0m\x1b[1m: {message}\x1b[0m")
    } else {
        format!("{severity}[{code}]: {message}")
    }
}

/// Messages are single lines by convention; a stray newline must not break the layout.
fn one_line(text: &str) -> String {
    text.replace(['\r', '\n'], " ")
}

/// Clamps a span to the text and to character boundaries, and gives an empty span one character to point
/// at (the next one, or the last one at the end of the text), so that ariadne always has something to draw.
fn char_range(span: Span, source: &str) -> Range<usize> {
    let len = source.len();
    let mut start = (span.start as usize).min(len);
    let mut end = (span.end as usize).clamp(start, len);
    while !source.is_char_boundary(start) {
        start -= 1;
    }
    while !source.is_char_boundary(end) {
        end += 1;
    }
    if start == end {
        if let Some(next) = source.get(end..).and_then(|rest| rest.chars().next()) {
            end += next.len_utf8();
        } else if let Some(previous) = source
            .get(..start)
            .and_then(|before| before.chars().next_back())
        {
            start -= previous.len_utf8();
        }
    }
    start..end
}

/// Replaces the characters that ariadne, but not [`LineIndex`], treats as line breaks by characters of the
/// same UTF-8 length that break nothing.
fn neutralise_line_separators(source: &str) -> String {
    let mut display = String::with_capacity(source.len());
    let mut chars = source.chars().peekable();
    while let Some(character) = chars.next() {
        match character {
            '\r' if chars.peek() == Some(&'\n') => display.push('\r'),
            '\r' | '\x0B' | '\x0C' => display.push(' '),
            '\u{0085}' => display.push('\u{00A0}'),
            '\u{2028}' | '\u{2029}' => display.push('\u{2002}'),
            other => display.push(other),
        }
    }
    display
}

#[cfg(test)]
mod tests {
    use super::*;
    use coco_grammar::Code;

    fn unknown_predicate() -> Diagnostic {
        Diagnostic::new(
            Code::UnknownPredicate,
            Span::new(16, 20),
            "unknown predicate `nope/1`",
        )
        .with_label("no clause defines `nope/1`")
        .with_secondary(Span::new(0, 4), "in this rule")
        .with_help("did you mean `note/1`?")
        .with_note("predicates are defined by clauses or stdlib builtins")
    }

    const SOURCE: &str = "rule(X) :- a(X), nope(X).\n";

    #[test]
    fn text_has_header_position_labels_help_and_notes() {
        let diagnostic = Diagnostic {
            span: Span::new(17, 21),
            ..unknown_predicate()
        };
        let text = render_text(
            &[diagnostic],
            &SourceMap::single("rules.coco", SOURCE),
            false,
        );
        assert!(
            text.starts_with("error[E0101]: unknown predicate `nope/1`\n"),
            "{text}"
        );
        assert!(text.contains("rules.coco:1:18"), "{text}");
        assert!(text.contains("no clause defines `nope/1`"), "{text}");
        assert!(text.contains("in this rule"), "{text}");
        assert!(text.contains("Help: did you mean `note/1`?"), "{text}");
        assert!(text.contains("Note: predicates are defined"), "{text}");
        assert!(!text.contains('\x1b'), "colour when not asked: {text}");
    }

    #[test]
    fn colour_only_when_asked() {
        let text = render_text(
            &[unknown_predicate()],
            &SourceMap::single("rules.coco", SOURCE),
            true,
        );
        assert!(text.starts_with("\x1b[1;31merror[E0101]"), "{text}");
    }

    #[test]
    fn warnings_say_warning() {
        let diagnostic = Diagnostic::new(
            Code::SingletonVariable,
            Span::new(5, 6),
            "singleton variable `X`",
        );
        let text = render_text(&[diagnostic], &SourceMap::single("a.coco", SOURCE), false);
        assert!(
            text.starts_with("warning[W0502]: singleton variable `X`\n"),
            "{text}"
        );
    }

    #[test]
    fn hostile_spans_render_without_panicking() {
        let source = "é(x).\r\nb\u{2028}c :- \x0Bd.";
        let spans = [
            (0, 0),
            (1, 1),
            (0, 100),
            (50, 60),
            (9, 3),
            (u32::MAX, u32::MAX),
            (3, 4),
        ];
        for (start, end) in spans {
            let diagnostic = Diagnostic::new(
                Code::SyntaxError,
                Span::new(start as usize, end as usize),
                "unexpected token",
            )
            .with_secondary(Span::new(end as usize, start as usize), "here");
            let text = render_text(&[diagnostic], &SourceMap::single("x.coco", source), false);
            assert!(text.starts_with("error[E0010]"), "{text}");
            let empty = render_text(
                &[Diagnostic::new(
                    Code::SyntaxError,
                    Span::new(start as usize, end as usize),
                    "unexpected end",
                )],
                &SourceMap::single("empty.coco", ""),
                false,
            );
            assert!(empty.starts_with("error[E0010]"), "{empty}");
        }
    }

    #[test]
    fn text_and_json_agree_on_line_and_column() {
        let source = "a.\r\nb\x0Cc.\nrule(X) :- nope(X).\n";
        let start = source.find("nope").unwrap_or(0);
        let diagnostic = Diagnostic::new(
            Code::UnknownPredicate,
            Span::new(start, start + 4),
            "unknown",
        );
        let text = render_text(
            std::slice::from_ref(&diagnostic),
            &SourceMap::single("f.coco", source),
            false,
        );
        let records = json_diagnostics(&[diagnostic], &SourceMap::single("f.coco", source));
        assert_eq!((records[0].line, records[0].column), (3, 12));
        assert!(text.contains("f.coco:3:12"), "{text}");
    }

    #[test]
    fn json_has_one_based_positions_and_all_fields() {
        let json = render_json(
            &[unknown_predicate()],
            &SourceMap::single("rules.coco", "a.\nrule(X) :- nope(X), q.\n"),
        );
        let value: serde_json::Value = serde_json::from_str(&json).unwrap_or_default();
        let record = &value[0];
        assert_eq!(record["file"], "rules.coco");
        assert_eq!(record["code"], "E0101");
        assert_eq!(record["severity"], "error");
        assert_eq!(record["message"], "unknown predicate `nope/1`");
        assert_eq!(
            (record["line"].as_u64(), record["column"].as_u64()),
            (Some(2), Some(14))
        );
        assert_eq!(
            (record["end_line"].as_u64(), record["end_column"].as_u64()),
            (Some(2), Some(18))
        );
        assert_eq!(record["help"], "did you mean `note/1`?");
        assert_eq!(record["labels"][0]["message"], "in this rule");
    }
}
