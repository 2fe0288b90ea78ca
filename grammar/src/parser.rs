//! The parser driver: lex, parse with the generated LR parser, recover, classify.
//!
//! Lexing errors are reported and the offending token is dropped, so the parser never sees them. The LR
//! parser recovers from a syntax error by skipping to the next `.`; each recovery becomes one diagnostic. The
//! parsed clause terms are then classified (classify.rs) into items. No step panics on any input.

use crate::ast::{ArithOp, SourceFile, Term, TermKind};
use crate::classify;
use crate::codes::Code;
use crate::diagnostic::Diagnostic;
use crate::span::{FileId, Span};
use crate::token::Tok;
use lalrpop_util::{lalrpop_mod, ParseError};
use logos::Logos;
use std::collections::{BTreeSet, VecDeque};

lalrpop_mod!(
    #[allow(
        clippy::all,
        clippy::pedantic,
        clippy::panic,
        clippy::unwrap_used,
        clippy::expect_used,
        unused
    )]
    generated,
    "/grammar.rs"
);

/// The grammar's user error type: never produced (lexing errors are filtered out before parsing).
#[derive(Clone, Debug, PartialEq)]
pub struct Recovered;

pub(crate) fn op1(name: &str, arg: Term, span: Span) -> Term {
    Term::new(TermKind::Compound(name.to_string(), vec![arg]), span)
}

pub(crate) fn op2(name: &str, lhs: Term, rhs: Term, span: Span) -> Term {
    Term::new(TermKind::Compound(name.to_string(), vec![lhs, rhs]), span)
}

pub(crate) fn arith(op: ArithOp, lhs: Term, rhs: Term, span: Span) -> Term {
    Term::new(TermKind::BinOp(op, Box::new(lhs), Box::new(rhs)), span)
}

/// How deep a clause's terms may nest (a chain of `,` or `;` counts once). Every later phase walks terms
/// recursively; this bound keeps them far from the end of any thread's stack.
pub const MAX_TERM_DEPTH: usize = 1_000;

/// A `%!` doc comment: its span and text.
pub(crate) struct DocComment {
    pub span: Span,
    pub text: String,
}

pub fn parse(file: FileId, source: &str) -> (SourceFile, Vec<Diagnostic>) {
    let mut diagnostics = Vec::new();
    let mut doc_comments = Vec::new();
    let mut recoveries = Vec::new();
    let mut error_locations = Vec::new();
    // The lexer feeds the parser directly: a source's tokens are not collected first (at 10^6 goals
    // that vector and its copy were a third of the parse's peak memory). Only a syntax error needs the
    // tokens again, and then they are lexed again (`significant_tokens`).
    let parsed = {
        let mut lexer = Tok::lexer(source);
        let mut tokens = adapted(std::iter::from_fn(|| loop {
            let result = lexer.next()?;
            let span = lexer.span();
            match result {
                Ok(Tok::DocComment(text)) => doc_comments.push(DocComment {
                    span: Span::in_file(file, span.start, span.end),
                    text,
                }),
                Ok(Tok::Comment) => {}
                Ok(tok) => return Some((span.start, tok, span.end)),
                Err(error) => lex_error(&mut diagnostics, &error, file, span, source),
            }
        }))
        .map(Ok::<_, Recovered>);
        let parsed = generated::ProgramParser::new().parse(&mut recoveries, file, &mut tokens);
        // A syntax error without recovery ends the parse early: the rest of the source is still lexed,
        // for its lexing errors and doc comments.
        tokens.for_each(drop);
        parsed
    };
    let clauses = match parsed {
        Ok(clauses) => clauses,
        Err(error) => {
            // Recovery failed: no `.` follows the error, so the tail of the file is one broken clause. Parse
            // again up to the last `.` before the error, so that the items before it are kept.
            let location = error_location(&error);
            error_locations.push(location);
            diagnostics.push(parse_diagnostic(error, file, source));
            let mut tokens = significant_tokens(source);
            let last_dot = tokens
                .iter()
                .rposition(|(start, tok, _)| *tok == Tok::Dot && *start < location);
            tokens.truncate(last_dot.map_or(0, |idx| idx + 1));
            recoveries.clear();
            generated::ProgramParser::new()
                .parse(
                    &mut recoveries,
                    file,
                    tokens.into_iter().map(Ok::<_, Recovered>),
                )
                .unwrap_or_default()
        }
    };
    for recovery in recoveries {
        error_locations.push(error_location(&recovery.error));
        diagnostics.push(parse_diagnostic(recovery.error, file, source));
    }

    let mut too_deep_names = BTreeSet::new();
    let clauses: Vec<Term> = clauses
        .into_iter()
        .flatten()
        .filter(|clause| {
            let depth = clause.depth();
            if depth <= MAX_TERM_DEPTH {
                return true;
            }
            // The dropped clause may define or use these, like a clause skipped after a syntax error.
            too_deep_names.extend(clause.names());
            diagnostics.push(
                Diagnostic::new(
                    Code::TermTooDeep,
                    Span::in_file(
                        file,
                        clause.span.start as usize,
                        clause.span.start as usize + 1,
                    ),
                    format!("this clause nests {depth} levels deep"),
                )
                .with_label("the clause starts here")
                .with_help(format!(
                    "terms may nest at most {MAX_TERM_DEPTH} levels; split the clause or the term"
                )),
            );
            false
        })
        .collect();
    let (mut file_ast, dropped_starts) =
        classify::classify(clauses, &doc_comments, &mut diagnostics);
    error_locations.extend(dropped_starts);
    if !error_locations.is_empty() {
        file_ast.unparsed_names = unparsed_names(&significant_tokens(source), &error_locations);
    }
    file_ast.unparsed_names.extend(too_deep_names);
    diagnostics.sort_by_key(|d| (d.span.start, d.code));
    (file_ast, diagnostics)
}

/// The lexer's tokens as the grammar reads them: aggregates merged, bare operators made atoms.
fn adapted(
    tokens: impl Iterator<Item = (usize, Tok, usize)>,
) -> impl Iterator<Item = (usize, Tok, usize)> {
    BareOperators::new(AggregateTokens::new(tokens))
}

/// An operator standing alone as an operand, as ProbLog reads it: `X == +`, `X = -, Y = 1`, `- = -`.
/// An operator token after a token that expects an operand (an infix operator, `(`, `[`, `,`, `|`) and
/// before one that cannot start a term (an infix-only operator, or `.`, `,`, `)`, `]`, `|`, `}`) is
/// the atom of that name. A prefix operator before a term stays one (`X is - 1`, `- (1)`, `- - 1`), so
/// the grammar has no new rule and no new conflict. A stream adapter with one token of lookahead.
struct BareOperators<I: Iterator<Item = (usize, Tok, usize)>> {
    tokens: std::iter::Peekable<I>,
    /// Whether the previous token expects an operand after it.
    expects_operand: bool,
}

impl<I: Iterator<Item = (usize, Tok, usize)>> BareOperators<I> {
    fn new(tokens: I) -> Self {
        BareOperators {
            tokens: tokens.peekable(),
            expects_operand: false,
        }
    }
}

impl<I: Iterator<Item = (usize, Tok, usize)>> Iterator for BareOperators<I> {
    type Item = (usize, Tok, usize);

    fn next(&mut self) -> Option<Self::Item> {
        let (start, tok, end) = self.tokens.next()?;
        let ends_operand = |next: &Tok| {
            crate::token::infix_only(next)
                || matches!(
                    next,
                    Tok::Dot | Tok::Comma | Tok::RParen | Tok::RBracket | Tok::Bar | Tok::RBrace
                )
        };
        let bare = match crate::token::operator_atom(&tok) {
            Some(name)
                if self.expects_operand
                    && self
                        .tokens
                        .peek()
                        .is_some_and(|(_, next, _)| ends_operand(next)) =>
            {
                Some(name)
            }
            _ => None,
        };
        let tok = match bare {
            Some(name) => Tok::QuotedName(name.to_string()),
            None => tok,
        };
        self.expects_operand = crate::token::infix_only(&tok)
            || matches!(
                tok,
                Tok::LParen
                    | Tok::LBracket
                    | Tok::LBrace
                    | Tok::Comma
                    | Tok::Bar
                    | Tok::Plus
                    | Tok::Minus
                    | Tok::NotProvable
                    | Tok::Not
                    | Tok::BitNot
            );
        Some((start, tok, end))
    }
}

/// ProbLog's aggregate heads, `p(X, sum<V>) :- Body.`: the tokens `<`, a variable and `>` after an atom
/// and before `,` or `)` become one `Tok::AggregateVar`, which the grammar reads as the term `sum<V>`.
/// Nothing else changes: `sum < V >` cannot end an argument in Prolog's syntax (`<` and `>` are `xfx`).
/// A stream adapter with five tokens of lookahead, so the lexer still feeds the parser directly.
struct AggregateTokens<I: Iterator<Item = (usize, Tok, usize)>> {
    tokens: I,
    lookahead: VecDeque<(usize, Tok, usize)>,
}

impl<I: Iterator<Item = (usize, Tok, usize)>> AggregateTokens<I> {
    fn new(tokens: I) -> Self {
        AggregateTokens {
            tokens,
            lookahead: VecDeque::with_capacity(5),
        }
    }
}

impl<I: Iterator<Item = (usize, Tok, usize)>> Iterator for AggregateTokens<I> {
    type Item = (usize, Tok, usize);

    fn next(&mut self) -> Option<Self::Item> {
        while self.lookahead.len() < 5 {
            match self.tokens.next() {
                Some(token) => self.lookahead.push_back(token),
                None => break,
            }
        }
        let first = self.lookahead.pop_front()?;
        let merged = match (
            &first.1,
            self.lookahead.front(),
            self.lookahead.get(1),
            self.lookahead.get(2),
            self.lookahead.get(3),
        ) {
            (
                Tok::Name(_) | Tok::QuotedName(_),
                Some((start, Tok::Lt, _)),
                Some((_, Tok::Var(var), _)),
                Some((_, Tok::Gt, end)),
                Some((_, Tok::Comma | Tok::RParen, _)),
            ) => Some((*start, Tok::AggregateVar(var.clone()), *end)),
            _ => None,
        };
        if let Some(merged) = merged {
            self.lookahead.drain(..3);
            self.lookahead.push_front(merged);
        }
        Some(first)
    }
}

/// A lexing error: one diagnostic, or the previous one extended. A run of characters the lexer rejects one
/// by one (a pasted binary, a long line of stray symbols) is one diagnostic, not one per character.
fn lex_error(
    diagnostics: &mut Vec<Diagnostic>,
    error: &crate::token::LexError,
    file: FileId,
    span: std::ops::Range<usize>,
    source: &str,
) {
    let extends_previous = diagnostics.last().is_some_and(|last: &Diagnostic| {
        last.code == error.code()
            && last.code == Code::UnexpectedCharacter
            && last.span.end as usize == span.start
    });
    match diagnostics.last_mut() {
        Some(last) if extends_previous => {
            last.span.end = span.end as u32;
            last.label = "not part of the language".to_string();
            last.message = "unexpected characters".to_string();
        }
        _ => diagnostics.push(lex_diagnostic(
            error,
            Span::in_file(file, span.start, span.end),
            source,
        )),
    }
}

/// The tokens the parser reads (no comments, no lexing errors), for the work after a syntax error.
fn significant_tokens(source: &str) -> Vec<(usize, Tok, usize)> {
    let mut lexer = Tok::lexer(source);
    adapted(std::iter::from_fn(|| loop {
        match lexer.next()? {
            Ok(Tok::DocComment(_) | Tok::Comment) | Err(_) => {}
            Ok(tok) => return Some((lexer.span().start, tok, lexer.span().end)),
        }
    }))
    .collect()
}

/// The atoms named in the clauses the parser had to skip: for each error, the tokens from just after the
/// last `.` before it to the next `.` after it. The checker runs on the clauses that did parse, and uses
/// these names to keep quiet about what the skipped clauses may have defined or used ("unknown
/// predicate", "never used"), so one syntax error does not hide the other problems, nor add false ones.
fn unparsed_names(tokens: &[(usize, Tok, usize)], error_locations: &[usize]) -> BTreeSet<String> {
    let mut names = BTreeSet::new();
    for &location in error_locations {
        let first = tokens
            .iter()
            .rposition(|(start, tok, _)| *tok == Tok::Dot && *start < location)
            .map_or(0, |idx| idx + 1);
        for (start, tok, _) in tokens.get(first..).unwrap_or(&[]) {
            match tok {
                Tok::Name(name) | Tok::QuotedName(name) => {
                    names.insert(name.clone());
                }
                Tok::Dot if *start >= location => break,
                _ => {}
            }
        }
    }
    names
}

fn error_location(error: &ParseError<usize, Tok, Recovered>) -> usize {
    match error {
        ParseError::InvalidToken { location } | ParseError::UnrecognizedEof { location, .. } => {
            *location
        }
        ParseError::UnrecognizedToken {
            token: (start, _, _),
            ..
        }
        | ParseError::ExtraToken {
            token: (start, _, _),
        } => *start,
        ParseError::User { .. } => 0,
    }
}

fn lex_diagnostic(error: &crate::token::LexError, span: Span, source: &str) -> Diagnostic {
    let text = source.get(span.range()).unwrap_or("");
    let (message, label) = match error.code() {
        Code::UnterminatedComment => (
            "unterminated block comment".to_string(),
            "this `/*` is never closed".to_string(),
        ),
        Code::UnterminatedString => (
            "unterminated quoted text".to_string(),
            "the closing quote is missing on this line".to_string(),
        ),
        Code::InvalidNumber => (
            format!("invalid number `{text}`"),
            "does not fit in a 64-bit number".to_string(),
        ),
        Code::UnknownEscape => {
            let escape = match error {
                crate::token::LexError::UnknownEscape(escape) => escape.as_str(),
                _ => "\\",
            };
            (
                format!("undefined escape sequence `{escape}`"),
                "in this quoted text; write `\\\\` for a backslash".to_string(),
            )
        }
        _ => (
            format!(
                "unexpected character {}",
                describe_character(text.chars().next().unwrap_or('?'))
            ),
            "not part of the language".to_string(),
        ),
    };
    Diagnostic::new(error.code(), span, message).with_label(label)
}

/// A character as a message shows it: visible ones in backticks, invisible or confusable ones (NUL,
/// zero-width and bidirectional controls, no-break space) by code point and name, never raw.
fn describe_character(character: char) -> String {
    let name = match character {
        '\u{0}' => Some("NUL"),
        '\u{A0}' => Some("NO-BREAK SPACE"),
        '\u{AD}' => Some("SOFT HYPHEN"),
        '\u{200B}' => Some("ZERO WIDTH SPACE"),
        '\u{200C}' => Some("ZERO WIDTH NON-JOINER"),
        '\u{200D}' => Some("ZERO WIDTH JOINER"),
        '\u{2028}' => Some("LINE SEPARATOR"),
        '\u{2029}' => Some("PARAGRAPH SEPARATOR"),
        '\u{202A}'..='\u{202E}' | '\u{2066}'..='\u{2069}' => Some("BIDIRECTIONAL CONTROL"),
        '\u{FEFF}' => Some("BYTE ORDER MARK"),
        c if c.is_control() => Some("CONTROL CHARACTER"),
        c if c.is_whitespace() && c != ' ' => Some("WHITESPACE CHARACTER"),
        _ => None,
    };
    match name {
        Some(name) => format!("U+{:04X} ({name})", u32::from(character)),
        None => format!("`{character}`"),
    }
}

fn parse_diagnostic(
    error: ParseError<usize, Tok, Recovered>,
    file: FileId,
    source: &str,
) -> Diagnostic {
    match error {
        ParseError::InvalidToken { location } => Diagnostic::new(
            Code::SyntaxError,
            Span::in_file(file, location, location + 1),
            "invalid token",
        ),
        ParseError::UnrecognizedEof { location, expected } => {
            let end = source.len();
            let start = location.min(end);
            Diagnostic::new(
                Code::UnexpectedEof,
                Span::in_file(file, start, end.max(start)),
                "unexpected end of file",
            )
            .with_label("the clause is not finished")
            .with_help(
                expected_help(&expected).unwrap_or_else(|| "end every clause with `.`".to_string()),
            )
        }
        ParseError::UnrecognizedToken {
            token: (start, tok, end),
            expected,
        } => {
            let mut diagnostic = Diagnostic::new(
                Code::SyntaxError,
                Span::in_file(file, start, end),
                format!("unexpected {tok}"),
            )
            .with_label("not expected here");
            if let Some(help) = expected_help(&expected) {
                diagnostic = diagnostic.with_help(help);
            }
            if tok != Tok::Dot && expected.iter().any(|e| e == "\".\"") {
                diagnostic =
                    diagnostic.with_note("a clause ends with `.`; is one missing before this?");
            }
            diagnostic
        }
        ParseError::ExtraToken {
            token: (start, tok, end),
        } => Diagnostic::new(
            Code::SyntaxError,
            Span::in_file(file, start, end),
            format!("unexpected {tok}"),
        ),
        ParseError::User { error: Recovered } => Diagnostic::new(
            Code::Internal,
            Span::in_file(file, 0, 0),
            "internal error: lexer error reached the parser, please report",
        ),
    }
}

/// "expected one of ..." from lalrpop's terminal names, shortened to what a person can act on.
fn expected_help(expected: &[String]) -> Option<String> {
    let names: Vec<String> = expected
        .iter()
        .map(|name| match name.as_str() {
            "\"var\"" => "a variable".to_string(),
            "\"name\"" | "\"quoted\"" => "an atom".to_string(),
            "\"int\"" | "\"float\"" => "a number".to_string(),
            "\"string\"" => "a string".to_string(),
            other => format!("`{}`", other.trim_matches('"').replace("\\\\", "\\")),
        })
        .fold(Vec::new(), |mut acc, name| {
            if !acc.contains(&name) {
                acc.push(name);
            }
            acc
        });
    match names.len() {
        0 => None,
        1..=6 => Some(format!("expected {}", names.join(", "))),
        _ => Some(format!("expected {}, ...", names[..6].join(", "))),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The lexer feeds the parser: a syntax error that ends the parse (no `.` after it) still leaves the
    /// rest of the source lexed, so its lexing errors are reported and the clauses before it are kept,
    /// and the skipped clause's names are known (the tokens are lexed again for them).
    #[test]
    fn the_source_after_an_unrecovered_error_is_still_lexed() {
        let (file, diagnostics) = parse(FileId::default(), "a.\nb :- (c, d \u{0} e");
        let codes: Vec<Code> = diagnostics.iter().map(|d| d.code).collect();
        assert!(codes.contains(&Code::UnexpectedCharacter), "{codes:?}");
        assert_eq!(file.items.len(), 1, "{:?}", file.items);
        assert!(
            file.unparsed_names.contains("e"),
            "{:?}",
            file.unparsed_names
        );
    }

    /// `mentions` reads quoted names with their escapes, as the parser does.
    #[test]
    fn mentions_finds_plain_and_quoted_names_only() {
        assert!(crate::mentions(":- consult(x).", &["consult"]));
        assert!(crate::mentions(":- 'cons\\x75\\lt'(x).", &["consult"]));
        assert!(!crate::mentions(
            "% consult\nconsulted :- \"consult\".",
            &["consult"]
        ));
    }
}
