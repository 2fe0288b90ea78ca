//! Inline expectations in test programs, and matching them against the diagnostics a phase produced.
//!
//! A trailing comment `% error[E0101]` (or `% warning[W0502]`, several allowed on one line, separated by
//! spaces, optionally followed by free text such as `: unknown predicate`) says: a diagnostic with that
//! severity and code has its primary span starting on this line. Matching is a multiset comparison per
//! (line, severity, code): every diagnostic consumes one expectation; a diagnostic that finds none is
//! unexpected, an expectation that no diagnostic consumed is missing, and either fails the test. The report
//! shows the unexpected diagnostics rendered in full, so that a failing test reads like `coco check`.
//!
//! The `%` that starts the comment is the first one on the line outside a quoted atom or string; only the
//! comment's text is searched, so a code mentioned in a quoted atom is not an expectation.

use coco_eval::render::render_text;
use coco_grammar::{Diagnostic, LineIndex, Severity};
use std::collections::BTreeMap;

/// One expected diagnostic: the 1-based line its primary span starts on, its severity and code.
#[derive(Clone, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub struct Expectation {
    pub line: usize,
    pub severity: String,
    pub code: String,
}

impl std::fmt::Display for Expectation {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "line {}: {}[{}]", self.line, self.severity, self.code)
    }
}

/// Every expectation written in `source`, in line order.
pub fn parse_expectations(source: &str) -> Vec<Expectation> {
    let mut expectations = Vec::new();
    for (line_idx, line) in source.lines().enumerate() {
        let Some(comment) = trailing_comment(line) else {
            continue;
        };
        for word in comment.split_whitespace() {
            if let Some((severity, code)) = expectation_word(word) {
                expectations.push(Expectation {
                    line: line_idx + 1,
                    severity,
                    code,
                });
            }
        }
    }
    expectations
}

/// Compares what the phase produced with what the file expects; `Err` holds a readable report.
pub fn match_expectations(
    file_name: &str,
    source: &str,
    diagnostics: &[Diagnostic],
) -> Result<(), String> {
    let line_index = LineIndex::new(source);
    let mut open: BTreeMap<Expectation, usize> = BTreeMap::new();
    for expectation in parse_expectations(source) {
        *open.entry(expectation).or_insert(0) += 1;
    }
    let mut unexpected: Vec<&Diagnostic> = Vec::new();
    for diagnostic in diagnostics {
        let key = Expectation {
            line: line_index.line_col(diagnostic.span.start).0,
            severity: severity_name(diagnostic.severity).to_string(),
            code: diagnostic.code.as_str().to_string(),
        };
        match open.get_mut(&key) {
            Some(count) if *count > 0 => *count -= 1,
            _ => unexpected.push(diagnostic),
        }
    }
    let missing: Vec<String> = open
        .iter()
        .flat_map(|(expectation, count)| (0..*count).map(move |_| expectation.to_string()))
        .collect();
    if unexpected.is_empty() && missing.is_empty() {
        return Ok(());
    }
    let mut report = String::new();
    if !missing.is_empty() {
        report.push_str("expected but not produced:\n");
        for expectation in &missing {
            report.push_str(&format!("  {expectation}\n"));
        }
    }
    if !unexpected.is_empty() {
        report.push_str("produced but not expected:\n");
        let owned: Vec<Diagnostic> = unexpected.into_iter().cloned().collect();
        report.push_str(&render_text(
            &owned,
            &coco_grammar::SourceMap::single(file_name, source),
            false,
        ));
    }
    Err(report)
}

fn severity_name(severity: Severity) -> &'static str {
    severity.as_str()
}

/// `error[E0101]` -> ("error", "E0101"); a trailing `:` or `,` is allowed.
fn expectation_word(word: &str) -> Option<(String, String)> {
    let word = word.trim_end_matches([':', ',']);
    let (severity, rest) = word.split_once('[')?;
    let code = rest.strip_suffix(']')?;
    let severity_ok = severity == "error" || severity == "warning";
    let code_ok = code.len() == 5
        && code.starts_with(['E', 'W'])
        && code
            .chars()
            .skip(1)
            .all(|character| character.is_ascii_digit());
    (severity_ok && code_ok).then(|| (severity.to_string(), code.to_string()))
}

/// The text after the first `%` outside quotes, if the line has a comment. A quote still open at the end
/// of the line is an unterminated one (itself a test subject), and the comment starts at the first `%`
/// inside it.
fn trailing_comment(line: &str) -> Option<&str> {
    let mut quote: Option<char> = None;
    let mut first_quoted_percent: Option<usize> = None;
    for (offset, character) in line.char_indices() {
        match (quote, character) {
            (None, '%') => return line.get(offset + 1..),
            (None, '\'' | '"') => {
                quote = Some(character);
                first_quoted_percent = None;
            }
            (Some(open), _) if character == open => quote = None,
            (Some(_), '%') if first_quoted_percent.is_none() => first_quoted_percent = Some(offset),
            _ => {}
        }
    }
    let offset = first_quoted_percent.filter(|_| quote.is_some())?;
    line.get(offset + 1..)
}

/// A check of the matcher: `Err` says what went wrong.
pub type SelfCheck = fn() -> Result<(), String>;

/// Checks of the matcher itself, run as trials by the harness (a `harness = false` crate runs no
/// `#[test]` functions).
pub fn self_checks() -> Vec<(&'static str, SelfCheck)> {
    vec![
        (
            "finds_codes_after_the_comment_sign_only",
            finds_codes_after_the_comment_sign_only,
        ),
        (
            "reports_missing_and_unexpected",
            reports_missing_and_unexpected,
        ),
    ]
}

fn finds_codes_after_the_comment_sign_only() -> Result<(), String> {
    let source = "a :- b.  % error[E0101] warning[W0502]: text\n'x % error[E0001]'.\nc. % error[E0010],\nd('e.  % error[E0003]\n";
    let lines: Vec<String> = parse_expectations(source)
        .iter()
        .map(ToString::to_string)
        .collect();
    let expected = [
        "line 1: error[E0101]",
        "line 1: warning[W0502]",
        "line 3: error[E0010]",
        "line 4: error[E0003]",
    ];
    if lines == expected {
        Ok(())
    } else {
        Err(format!("parsed {lines:?}, expected {expected:?}"))
    }
}

fn reports_missing_and_unexpected() -> Result<(), String> {
    use coco_grammar::{Code, Span};
    let source = "a :- b.  % error[E0101]\nc :- d.\n";
    let on_line_two = Diagnostic::new(
        Code::UnknownPredicate,
        Span::new(26, 27),
        "unknown predicate",
    );
    let report = match_expectations("t.coco", source, &[on_line_two])
        .err()
        .unwrap_or_default();
    if !report.contains("expected but not produced:\n  line 1: error[E0101]")
        || !report.contains("produced but not expected:\nerror[E0101]")
    {
        return Err(format!("unexpected report:\n{report}"));
    }
    let on_line_one = Diagnostic::new(Code::UnknownPredicate, Span::new(5, 6), "unknown predicate");
    match_expectations("t.coco", source, &[on_line_one])
}
