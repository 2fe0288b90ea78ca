//! coco-grammar: the lexer (logos), the grammar (lalrpop, generated into OUT_DIR), the AST and spans of the
//! CoCo constitution language, and the toolchain's one `Diagnostic` type.
//!
//! Architecture invariant: this crate knows no meaning. It does not resolve names, evaluate numbers or check
//! probabilities; it turns text into a `SourceFile` and reports what does not parse. Parsing never panics
//! and recovers at the next `.`, so several syntax errors in one file are all reported.

pub mod ast;
mod classify;
pub mod codes;
pub mod diagnostic;
mod parser;
pub mod print;
pub mod source;
pub mod span;
pub mod token;

pub use codes::Code;
pub use diagnostic::{Diagnostic, Label, Severity};
pub use source::{Source, SourceKind, SourceMap};
pub use span::{FileId, LineIndex, Span};

/// Parses a whole source, tolerantly: the result holds every item that parsed, the diagnostics every
/// problem, and every span is in source `file`. Callers that need a clean file check
/// `diagnostic::has_errors`.
pub fn parse(file: FileId, source: &str) -> (ast::SourceFile, Vec<Diagnostic>) {
    parser::parse(file, source)
}

/// Whether `source` has a name token (plain or quoted, escapes read) among `names`: a lexer pass that
/// lets a caller skip parsing a large source for a directive it does not contain.
pub fn mentions(source: &str, names: &[&str]) -> bool {
    use logos::Logos;
    token::Tok::lexer(source).any(|token| match token {
        Ok(token::Tok::Name(name) | token::Tok::QuotedName(name)) => names.contains(&name.as_str()),
        _ => false,
    })
}

/// Parses a source that holds one atom (a `--query` or `--evidence` value, the REPL's `?- QUERY`): the small
/// parser for values given outside a file. The text is read as if it ended with `.`; every span is in source
/// `file`. `None` (with an E0017 diagnostic, or the syntax errors) when the text is not exactly one atom.
pub fn parse_atom(file: FileId, text: &str) -> (Option<ast::Term>, Vec<Diagnostic>) {
    let (parsed, mut diagnostics) = parser::parse(file, &format!("{text}."));
    let whole = Span::in_file(file, 0, text.len());
    let not_an_atom = || {
        Diagnostic::new(Code::NotAnAtom, whole, format!("`{text}` is not an atom"))
            .with_label("expected one atom, such as `alarm` or `calls(john)`")
    };
    // The text was read as a clause; "a clause head must be an atom" says the same less clearly.
    if diagnostics.iter().any(|d| d.code == Code::InvalidHead) {
        diagnostics.retain(|d| d.code != Code::InvalidHead);
        diagnostics.push(not_an_atom());
        return (None, diagnostics);
    }
    if diagnostic::has_errors(&diagnostics) {
        return (None, diagnostics);
    }
    match parsed.items.as_slice() {
        [ast::Item::Clause(ast::Clause {
            head: ast::Head::Atom { prob: None, atom },
            body: None,
            ..
        })] if atom.functor().is_some() => (Some(atom.clone()), diagnostics),
        _ => {
            diagnostics.push(not_an_atom());
            (None, diagnostics)
        }
    }
}
