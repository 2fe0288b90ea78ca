//! The front of the toolchain as one call: source text in, every diagnostic of the file out.
//!
//! `coco check`, the test harness and (later) the REPL and the language server go through
//! [`check_source`], so they all report the same problems in the same order. The checker runs on the
//! parsed file here and nowhere else. The checker runs
//! only on a file without syntax errors: a tolerant parse drops the clauses it could not read, and checking
//! the rest would report their absence as a second, misleading problem (an "unknown predicate" for a
//! predicate whose only clause had a typo).
//!
//! The result is sorted by position, then code, so the output is deterministic whatever order the phases
//! found the problems in.

use coco_grammar::diagnostic::has_errors;
use coco_grammar::Diagnostic;

/// What the caller asks of a check.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct CheckConfig {
    /// A missing `constitution/2` entry clause is an error (evaluating a landscape needs one) rather than
    /// the default warning.
    pub require_constitution: bool,
}

/// Parses and checks one file. `file_name` names the file for phases that mention it in a message; the
/// spans of the diagnostics are byte offsets into `text`.
pub fn check_source(file_name: &str, text: &str, config: &CheckConfig) -> Vec<Diagnostic> {
    let _ = file_name;
    let (source_file, mut diagnostics) = coco_grammar::parse(text);
    if !has_errors(&diagnostics) {
        let check_config = coco_compiler::check::CheckConfig {
            require_constitution: config.require_constitution,
        };
        diagnostics.extend(coco_compiler::check::check(&source_file, &check_config).diagnostics);
    }
    sort_diagnostics(&mut diagnostics);
    diagnostics
}

/// Counts of a set of diagnostics, for summaries and exit codes.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Counts {
    pub errors: usize,
    pub warnings: usize,
}

impl Counts {
    pub fn of(diagnostics: &[Diagnostic]) -> Counts {
        let errors = diagnostics
            .iter()
            .filter(|diagnostic| diagnostic.is_error())
            .count();
        Counts {
            errors,
            warnings: diagnostics.len() - errors,
        }
    }
}

impl std::ops::Add for Counts {
    type Output = Counts;

    fn add(self, other: Counts) -> Counts {
        Counts {
            errors: self.errors + other.errors,
            warnings: self.warnings + other.warnings,
        }
    }
}

/// Sorts by primary span start, then end, then code; stable, so equal keys keep the phases' order.
pub fn sort_diagnostics(diagnostics: &mut [Diagnostic]) {
    diagnostics
        .sort_by_key(|diagnostic| (diagnostic.span.start, diagnostic.span.end, diagnostic.code));
}

#[cfg(test)]
mod tests {
    use super::*;
    use coco_grammar::{Code, Span};

    #[test]
    fn sorting_is_by_position_then_code() {
        let mut diagnostics = vec![
            Diagnostic::new(Code::SingletonVariable, Span::new(10, 11), "b"),
            Diagnostic::new(Code::UnknownPredicate, Span::new(10, 11), "a"),
            Diagnostic::new(Code::SyntaxError, Span::new(2, 3), "c"),
        ];
        sort_diagnostics(&mut diagnostics);
        let codes: Vec<&str> = diagnostics
            .iter()
            .map(|diagnostic| diagnostic.code.as_str())
            .collect();
        assert_eq!(codes, ["E0010", "E0101", "W0502"]);
        assert_eq!(
            Counts::of(&diagnostics),
            Counts {
                errors: 2,
                warnings: 1
            }
        );
    }

    #[test]
    fn a_well_formed_file_has_no_diagnostics() {
        let diagnostics = check_source(
            "ok.coco",
            "a.\nb :- a.\nquery(b).\n",
            &CheckConfig::default(),
        );
        assert_eq!(diagnostics, Vec::new());
    }
}
