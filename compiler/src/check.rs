//! The checker: name resolution and type checking of a parsed constitution, before grounding.
//!
//! `check` first collects the symbol table (`symbols`): every predicate a clause head defines, with its kind
//! (logical, probabilistic, distributional), then every place a body, query or evidence uses a predicate.
//! The phases then run over the whole file and each adds diagnostics without stopping at the first problem:
//! `resolve` (unknown, misspelled, unsupported and redefined predicates), `safety` (range restriction,
//! bindings under negation and arithmetic, singletons), `numeric` (probabilities, distributions, arithmetic
//! operands), `doubt` (doubt feature declarations) and `structure` (the entry clause, stratification through
//! negation, unused predicates). The result is sorted by position, so output is the same on every run.

mod arith;
mod doubt;
pub(crate) mod graph;
pub(crate) mod negative_heads;
mod numeric;
mod resolve;
mod safety;
mod structure;
mod symbols;
#[cfg(test)]
#[allow(clippy::disallowed_methods)]
// The data-driven tests read their files; the checker does not.
mod tests;

pub use symbols::{
    BuiltinSymbol, DoubtFeatureSymbol, PredicateKey, PredicateKind, PredicateSymbol, SymbolAt,
    Symbols, Use, UseSite,
};

use crate::stdlib;
use coco_grammar::{ast, Diagnostic};

/// What the caller needs from the check.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct CheckConfig {
    /// A missing `constitution/2` entry clause in a program without a query is an error (for `coco
    /// eval`), not warning W0401.
    pub require_constitution: bool,
}

/// Everything the checker found: the problems, and the symbol table for the language server.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct CheckReport {
    /// Sorted by span start, then code.
    pub diagnostics: Vec<Diagnostic>,
    pub symbols: Symbols,
}

/// Checks a file against the stdlib builtins (parsed once per process). The driver is the only caller.
pub(crate) fn check(file: &ast::SourceFile, config: &CheckConfig) -> CheckReport {
    let builtins = stdlib::builtins();
    let builtins = &builtins;
    let mut diagnostics = builtins.diagnostics.clone();
    let symbols = symbols::collect(file, builtins, &mut diagnostics);
    resolve::check(file, &symbols, &mut diagnostics);
    safety::check(file, &symbols, &mut diagnostics);
    numeric::check(file, &symbols, &mut diagnostics);
    doubt::check(file, &mut diagnostics);
    structure::check(file, &symbols, config, &mut diagnostics);
    diagnostics.sort_by(|a, b| {
        (a.span.file, a.span.start, a.code, a.span.end).cmp(&(
            b.span.file,
            b.span.start,
            b.code,
            b.span.end,
        ))
    });
    CheckReport {
        diagnostics,
        symbols,
    }
}
