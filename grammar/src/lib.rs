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
pub mod span;
pub mod token;

pub use codes::Code;
pub use diagnostic::{Diagnostic, Label, Severity};
pub use span::{LineIndex, Span};

/// Parses a whole file, tolerantly: the result holds every item that parsed, the diagnostics every
/// problem. Callers that need a clean file (the CLI) check `diagnostic::has_errors`.
pub fn parse(source: &str) -> (ast::SourceFile, Vec<Diagnostic>) {
    parser::parse(source)
}
