//! The numeric checks: probability annotations, distributions of distributional clauses, and the operands
//! of comparisons and `is`.
//!
//! A probability must be a numeric expression (a number, a variable, arithmetic); a constant one is
//! evaluated and must lie in [0, 1], and the constant masses of an annotated disjunction must add up to at
//! most 1 (with a tolerance of 1e-9 for rounding). A distribution must be one the runtime knows, with the
//! right number of parameters, and constant parameters inside their domain. Comparison operands must be
//! numeric expressions in which a random variable (an atom of a distributional predicate or a `normal`
//! builtin) counts as a number; `is` computes with numbers only.

use super::arith::{self, Leaf};
use super::symbols::{name_span, suggest, PredicateKey, Symbols};
use coco_grammar::ast::{self, Body, BodyKind, Term};
use coco_grammar::{Code, Diagnostic};

/// Slack for probabilities computed in floating point (`0.1 + 0.2 + 0.7`).
const TOLERANCE: f64 = 1e-9;

/// The distributions of distributional clauses: name, parameter names.
const DISTRIBUTIONS: &[(&str, &[&str])] = &[
    ("normal", &["Mu", "Sigma"]),
    ("uniform", &["Lo", "Hi"]),
    ("beta", &["Alpha", "Beta"]),
    ("exponential", &["Rate"]),
];

pub(crate) fn check(file: &ast::SourceFile, symbols: &Symbols, diagnostics: &mut Vec<Diagnostic>) {
    for item in &file.items {
        let ast::Item::Clause(clause) = item else {
            continue;
        };
        match &clause.head {
            ast::Head::Atom {
                prob: Some(prob), ..
            } => {
                check_probability(prob, diagnostics);
            }
            ast::Head::Atom { prob: None, .. } => {}
            ast::Head::Disjunction(choices) => check_disjunction(choices, diagnostics),
            ast::Head::Distribution { dist, .. } => check_distribution(dist, diagnostics),
        }
        if let Some(body) = &clause.body {
            check_body(body, symbols, diagnostics);
        }
    }
}

/// Checks one annotation; returns its value when it is a constant in range.
fn check_probability(prob: &Term, diagnostics: &mut Vec<Diagnostic>) -> Option<f64> {
    // ProbLog's learning from interpretations (`problog lfi`) marks a parameter to learn as `t(_)::`.
    if prob.functor() == Some(("t", 1)) {
        diagnostics.push(
            Diagnostic::new(
                Code::Unsupported,
                prob.span,
                "learning from interpretations (`t(_)::`) is not supported",
            )
            .with_label("a parameter to learn, as in ProbLog's `lfi` mode")
            .with_help("give the probability as a number; CoCo does not learn parameters (yet)"),
        );
        return None;
    }
    let mut leaves = Vec::new();
    arith::non_numeric_leaves(prob, &mut leaves);
    if let Some(leaf) = leaves.first() {
        let term = match leaf {
            Leaf::Callable(term) | Leaf::Data(term) => *term,
        };
        diagnostics.push(
            Diagnostic::new(
                Code::NonNumericProbability,
                term.span,
                format!("probability `{}` is not a number", arith::describe(term)),
            )
            .with_label("expected a number, a variable or an arithmetic expression")
            .with_help("write the probability as a number such as `0.3` or `1/10`"),
        );
        return None;
    }
    let value = arith::eval_const(prob)?;
    if !(-TOLERANCE..=1.0 + TOLERANCE).contains(&value) {
        let shown = arith::format_number(value);
        diagnostics.push(
            Diagnostic::new(
                Code::ProbabilityOutOfRange,
                prob.span,
                format!("probability {shown} is outside [0, 1]"),
            )
            .with_label(format!("evaluates to {shown}")),
        );
        return None;
    }
    Some(value)
}

fn check_disjunction(choices: &[ast::Choice], diagnostics: &mut Vec<Diagnostic>) {
    let mut total = 0.0;
    let mut all_valid = true;
    for choice in choices {
        match check_probability(&choice.prob, diagnostics) {
            Some(value) => total += value,
            // A variable mass is only known per grounding; a bad one has been reported already.
            None => {
                all_valid &= arith::eval_const(&choice.prob).is_none() && !is_reported(&choice.prob)
            }
        }
    }
    let (Some(first), Some(last)) = (choices.first(), choices.last()) else {
        return;
    };
    if all_valid && total > 1.0 + TOLERANCE {
        let shown = arith::format_number(total);
        diagnostics.push(
            Diagnostic::new(
                Code::DisjunctionMassAboveOne,
                first.prob.span.to(last.prob.span),
                format!("annotated disjunction has total probability {shown}"),
            )
            .with_label(format!("these probabilities add up to {shown}"))
            .with_help("the choices of an annotated disjunction are exclusive: their probabilities must add up to at most 1"),
        );
    }
}

/// True when the annotation is not numeric at all (reported as E0209).
fn is_reported(prob: &Term) -> bool {
    let mut leaves = Vec::new();
    arith::non_numeric_leaves(prob, &mut leaves);
    !leaves.is_empty()
}

fn check_distribution(dist: &Term, diagnostics: &mut Vec<Diagnostic>) {
    let known: Vec<&str> = DISTRIBUTIONS.iter().map(|(name, _)| *name).collect();
    let Some((name, arity)) = dist.functor() else {
        diagnostics.push(
            Diagnostic::new(
                Code::UnknownDistribution,
                dist.span,
                format!("`{}` is not a distribution", arith::describe(dist)),
            )
            .with_label("expected a distribution")
            .with_help(format!("use one of {}", quoted(&known))),
        );
        return;
    };
    let Some((_, params)) = DISTRIBUTIONS
        .iter()
        .find(|(known_name, _)| *known_name == name)
    else {
        let mut diagnostic = Diagnostic::new(
            Code::UnknownDistribution,
            name_span(dist),
            format!("unknown distribution `{name}`"),
        )
        .with_label("not a distribution the runtime knows");
        let closest = known
            .iter()
            .min_by_key(|candidate| strsim::osa_distance(name, candidate));
        diagnostic = match closest {
            Some(candidate) if strsim::osa_distance(name, candidate) <= (name.len() / 3).max(1) => {
                diagnostic.with_help(format!("did you mean `{candidate}`?"))
            }
            _ => diagnostic.with_help(format!("use one of {}", quoted(&known))),
        };
        diagnostics.push(diagnostic);
        return;
    };
    if arity != params.len() {
        let plural = if params.len() == 1 {
            "parameter"
        } else {
            "parameters"
        };
        diagnostics.push(
            Diagnostic::new(
                Code::DistributionArity,
                name_span(dist),
                format!("`{name}` takes {} {plural}, not {arity}", params.len()),
            )
            .with_label(format!("expected `{name}({})`", params.join(", "))),
        );
        return;
    }
    let args = dist.args();
    let mut values = Vec::with_capacity(args.len());
    for arg in args {
        let mut leaves = Vec::new();
        arith::non_numeric_leaves(arg, &mut leaves);
        if let Some(Leaf::Callable(term) | Leaf::Data(term)) = leaves.first() {
            diagnostics.push(
                Diagnostic::new(
                    Code::InvalidDistributionParameter,
                    term.span,
                    format!(
                        "parameter `{}` of `{name}` is not a number",
                        arith::describe(term)
                    ),
                )
                .with_label("expected a number, a variable or an arithmetic expression"),
            );
            values.push(None);
        } else {
            values.push(arith::eval_const(arg));
        }
    }
    for (idx, problem) in parameter_problems(name, &values) {
        let Some(arg) = args.get(idx) else { continue };
        diagnostics.push(
            Diagnostic::new(
                Code::InvalidDistributionParameter,
                arg.span,
                format!("invalid parameter of `{name}`: {problem}"),
            )
            .with_label(format!(
                "evaluates to {}",
                values
                    .get(idx)
                    .copied()
                    .flatten()
                    .map_or_else(String::new, arith::format_number)
            )),
        );
    }
}

/// (index of the offending parameter, what is wrong) for the constant parameters.
fn parameter_problems(name: &str, values: &[Option<f64>]) -> Vec<(usize, &'static str)> {
    let positive = |idx: usize, problem: &'static str| match values.get(idx).copied().flatten() {
        // NaN is not positive either.
        Some(value) if value.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) => {
            vec![(idx, problem)]
        }
        _ => vec![],
    };
    match name {
        "normal" => positive(1, "the standard deviation must be positive"),
        "exponential" => positive(0, "the rate must be positive"),
        "beta" => {
            let mut problems = positive(0, "alpha must be positive");
            problems.extend(positive(1, "beta must be positive"));
            problems
        }
        "uniform" => match (
            values.first().copied().flatten(),
            values.get(1).copied().flatten(),
        ) {
            (Some(lo), Some(hi)) if lo.partial_cmp(&hi) != Some(std::cmp::Ordering::Less) => {
                vec![(1, "the upper bound must be greater than the lower bound")]
            }
            _ => vec![],
        },
        _ => vec![],
    }
}

fn check_body(body: &Body, symbols: &Symbols, diagnostics: &mut Vec<Diagnostic>) {
    super::symbols::for_each_leaf(body, false, &mut |leaf, _| match &leaf.kind {
        BodyKind::Compare(op, lhs, rhs) => {
            let place = format!("the comparison `{}`", op.as_str());
            check_operand(lhs, true, &place, symbols, diagnostics);
            check_operand(rhs, true, &place, symbols, diagnostics);
        }
        BodyKind::Is(lhs, rhs) => {
            if !matches!(
                lhs.kind,
                ast::TermKind::Var(_) | ast::TermKind::Int(_) | ast::TermKind::Float(_)
            ) {
                diagnostics.push(
                    Diagnostic::new(
                        Code::NonNumericComparison,
                        lhs.span,
                        format!("`{}` cannot receive a number", arith::describe(lhs)),
                    )
                    .with_label("the left side of `is` must be a variable or a number"),
                );
            }
            check_operand(rhs, false, "`is`", symbols, diagnostics);
        }
        _ => {}
    });
}

fn check_operand(
    term: &Term,
    random_allowed: bool,
    place: &str,
    symbols: &Symbols,
    diagnostics: &mut Vec<Diagnostic>,
) {
    let mut leaves = Vec::new();
    arith::non_numeric_leaves(term, &mut leaves);
    for leaf in leaves {
        let diagnostic = match leaf {
            Leaf::Data(data) => Diagnostic::new(
                Code::NonNumericComparison,
                data.span,
                format!("`{}` is not a number", arith::describe(data)),
            )
            .with_label(format!("{place} needs numbers")),
            Leaf::Callable(callable) => {
                let Some(key) = PredicateKey::of(callable) else {
                    continue;
                };
                let random = symbols.is_random_variable(&key);
                if random && random_allowed {
                    continue;
                }
                let diagnostic = Diagnostic::new(
                    Code::NonNumericComparison,
                    callable.span,
                    format!("`{}` is not a number", arith::describe(callable)),
                )
                .with_label(format!("{place} needs numbers"));
                if random {
                    diagnostic.with_help(format!(
                        "`{key}` is a random variable: compare it with `<`, `>`, `=<` or `>=` instead of computing with it"
                    ))
                } else if symbols.is_defined(&key) {
                    diagnostic.with_help(format!(
                        "`{key}` is true or false, not a number: call it as a goal, or define it with `~` to make it a random variable"
                    ))
                } else {
                    let random_keys = symbols
                        .known_keys()
                        .filter(|known| symbols.is_random_variable(known));
                    match suggest(&key, random_keys) {
                        Some(candidate) => {
                            diagnostic.with_help(format!("did you mean `{candidate}`?"))
                        }
                        None => diagnostic,
                    }
                }
            }
        };
        diagnostics.push(diagnostic);
    }
}

fn quoted(names: &[&str]) -> String {
    names
        .iter()
        .map(|name| format!("`{name}`"))
        .collect::<Vec<_>>()
        .join(", ")
}
