//! The parser driver: lex, parse with the generated LR parser, recover, classify.
//!
//! Lexing errors are reported and the offending token is dropped, so the parser never sees them. The LR
//! parser recovers from a syntax error by skipping to the next `.`; each recovery becomes one diagnostic. The
//! parsed clause terms are then classified (classify.rs) into items. No step panics on any input.

use crate::ast::{ArithOp, SourceFile, Term, TermKind};
use crate::classify;
use crate::codes::Code;
use crate::diagnostic::Diagnostic;
use crate::span::Span;
use crate::token::Tok;
use lalrpop_util::{lalrpop_mod, ParseError};
use logos::Logos;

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

pub(crate) fn op1(name: &str, arg: Term, start: usize, end: usize) -> Term {
    Term::new(
        TermKind::Compound(name.to_string(), vec![arg]),
        Span::new(start, end),
    )
}

pub(crate) fn op2(name: &str, lhs: Term, rhs: Term, start: usize, end: usize) -> Term {
    Term::new(
        TermKind::Compound(name.to_string(), vec![lhs, rhs]),
        Span::new(start, end),
    )
}

pub(crate) fn arith(op: ArithOp, lhs: Term, rhs: Term, start: usize, end: usize) -> Term {
    Term::new(
        TermKind::BinOp(op, Box::new(lhs), Box::new(rhs)),
        Span::new(start, end),
    )
}

/// A `%!` doc comment: its span and text.
pub(crate) struct DocComment {
    pub span: Span,
    pub text: String,
}

pub fn parse(source: &str) -> (SourceFile, Vec<Diagnostic>) {
    let mut diagnostics = Vec::new();
    let mut tokens = Vec::new();
    let mut doc_comments = Vec::new();
    let mut lexer = Tok::lexer(source);
    while let Some(result) = lexer.next() {
        let span = lexer.span();
        match result {
            Ok(Tok::DocComment(text)) => doc_comments.push(DocComment {
                span: Span::new(span.start, span.end),
                text,
            }),
            Ok(Tok::Comment) => {}
            Ok(tok) => tokens.push((span.start, tok, span.end)),
            Err(error) => diagnostics.push(lex_diagnostic(
                &error,
                Span::new(span.start, span.end),
                source,
            )),
        }
    }

    let mut recoveries = Vec::new();
    let clauses = match generated::ProgramParser::new().parse(
        &mut recoveries,
        tokens.iter().cloned().map(Ok::<_, Recovered>),
    ) {
        Ok(clauses) => clauses,
        Err(error) => {
            // Recovery failed: no `.` follows the error, so the tail of the file is one broken clause. Parse
            // again up to the last `.` before the error, so that the items before it are kept.
            let location = error_location(&error);
            diagnostics.push(parse_diagnostic(error, source));
            let last_dot = tokens
                .iter()
                .rposition(|(start, tok, _)| *tok == Tok::Dot && *start < location);
            tokens.truncate(last_dot.map_or(0, |idx| idx + 1));
            recoveries.clear();
            generated::ProgramParser::new()
                .parse(&mut recoveries, tokens.into_iter().map(Ok::<_, Recovered>))
                .unwrap_or_default()
        }
    };
    for recovery in recoveries {
        diagnostics.push(parse_diagnostic(recovery.error, source));
    }

    let file = classify::classify(
        clauses.into_iter().flatten().collect(),
        &doc_comments,
        &mut diagnostics,
    );
    diagnostics.sort_by_key(|d| (d.span.start, d.code));
    (file, diagnostics)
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
        _ => (
            format!(
                "unexpected character `{}`",
                text.chars().next().unwrap_or('?')
            ),
            "not part of the language".to_string(),
        ),
    };
    Diagnostic::new(error.code(), span, message).with_label(label)
}

fn parse_diagnostic(error: ParseError<usize, Tok, Recovered>, source: &str) -> Diagnostic {
    match error {
        ParseError::InvalidToken { location } => Diagnostic::new(
            Code::SyntaxError,
            Span::new(location, location + 1),
            "invalid token",
        ),
        ParseError::UnrecognizedEof { location, expected } => {
            let end = source.len();
            let start = location.min(end);
            Diagnostic::new(
                Code::UnexpectedEof,
                Span::new(start, end.max(start)),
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
                Span::new(start, end),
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
            Span::new(start, end),
            format!("unexpected {tok}"),
        ),
        ParseError::User { error: Recovered } => Diagnostic::new(
            Code::Internal,
            Span::new(0, 0),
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
