//! Doubt feature declarations: the typed interface between the constitution and the doubt model.
//!
//! Each `doubt_feature(Name, Domain)` becomes one input of the conditional normalizing flow: a categorical
//! feature one-hot encoded over its values, a continuous one scaled over its range. So a name is declared
//! once, a categorical domain lists at least one atom and no value twice, and a continuous range has
//! numeric (constant) bounds with Lo < Hi.

use super::arith;
use coco_grammar::ast::{self, DoubtDomain, TermKind};
use coco_grammar::{Code, Diagnostic, Span};
use std::collections::BTreeMap;

pub(crate) fn check(file: &ast::SourceFile, diagnostics: &mut Vec<Diagnostic>) {
    let mut first_declarations: BTreeMap<&str, Span> = BTreeMap::new();
    for item in &file.items {
        let ast::Item::DoubtFeature(feature) = item else {
            continue;
        };
        if let Some(first) = first_declarations.get(feature.name.as_str()) {
            diagnostics.push(
                Diagnostic::new(
                    Code::DoubtFeatureRedeclared,
                    feature.name_span,
                    format!("doubt feature `{}` is declared twice", feature.name),
                )
                .with_label("declared again here")
                .with_secondary(*first, "first declared here")
                .with_help("remove one declaration, or give this feature another name"),
            );
        } else {
            first_declarations.insert(&feature.name, feature.name_span);
        }
        match &feature.domain {
            DoubtDomain::Categorical(values) => check_categorical(feature, values, diagnostics),
            DoubtDomain::Continuous(lo, hi) => check_continuous(lo, hi, diagnostics),
        }
    }
}

fn check_categorical(
    feature: &ast::DoubtFeature,
    values: &[ast::Term],
    diagnostics: &mut Vec<Diagnostic>,
) {
    if values.is_empty() {
        diagnostics.push(
            Diagnostic::new(
                Code::DoubtDomainInvalid,
                feature.span,
                format!("doubt feature `{}` has no values", feature.name),
            )
            .with_label("empty categorical domain")
            .with_help("list at least one value: `{tuning_0, tuning_1}`"),
        );
        return;
    }
    let mut seen: BTreeMap<&str, Span> = BTreeMap::new();
    for value in values {
        let TermKind::Atom(name) = &value.kind else {
            diagnostics.push(
                Diagnostic::new(
                    Code::DoubtDomainInvalid,
                    value.span,
                    format!(
                        "categorical value `{}` is not an atom",
                        arith::describe(value)
                    ),
                )
                .with_label("expected an atom such as `tuning_0`")
                .with_help("a range of numbers is written `[Lo, Hi]`"),
            );
            continue;
        };
        if let Some(first) = seen.get(name.as_str()) {
            diagnostics.push(
                Diagnostic::new(
                    Code::DoubtDomainDuplicate,
                    value.span,
                    format!("value `{name}` is listed twice"),
                )
                .with_label("listed again here")
                .with_secondary(*first, "first listed here")
                .with_help("remove the repeated value"),
            );
        } else {
            seen.insert(name, value.span);
        }
    }
}

fn check_continuous(lo: &ast::Term, hi: &ast::Term, diagnostics: &mut Vec<Diagnostic>) {
    let mut bounds = [None, None];
    for (bound, term) in bounds.iter_mut().zip([lo, hi]) {
        *bound = arith::eval_const(term).filter(|value| !value.is_nan());
        if bound.is_none() {
            diagnostics.push(
                Diagnostic::new(
                    Code::DoubtDomainInvalid,
                    term.span,
                    format!("range bound `{}` is not a number", arith::describe(term)),
                )
                .with_label("expected a constant number")
                .with_help(
                    "a continuous doubt feature is declared as `[Lo, Hi]` with numbers Lo < Hi",
                ),
            );
        }
    }
    if let [Some(lo_value), Some(hi_value)] = bounds {
        if lo_value >= hi_value {
            let help = if lo_value > hi_value {
                format!(
                    "did you mean [{}, {}]?",
                    arith::format_number(hi_value),
                    arith::format_number(lo_value)
                )
            } else {
                "a range needs a lower bound below its upper bound".to_string()
            };
            diagnostics.push(
                Diagnostic::new(
                    Code::DoubtDomainInvalid,
                    lo.span.to(hi.span),
                    format!(
                        "empty range [{}, {}]",
                        arith::format_number(lo_value),
                        arith::format_number(hi_value)
                    ),
                )
                .with_label("the lower bound must be less than the upper bound")
                .with_help(help),
            );
        }
    }
}
