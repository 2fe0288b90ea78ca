//! Arithmetic as the checker sees it: which terms are numeric expressions, and the value of the constant
//! ones (`1/10`, `0.5*0.4`, `-pi`), so that probabilities and distribution parameters can be checked before
//! grounding.
//!
//! A numeric expression is a number, a variable, an arithmetic operator or function (`abs/1`, `min/2`, ...)
//! applied to numeric expressions, or a named constant (`pi`, `e`, `inf`). Every other atom, compound,
//! string or list inside one is a *leaf* that is not a number by itself: a callable leaf may still be a
//! random variable, which only the symbol table knows, so the caller decides about those.

use crate::ground::arithmetic::Num;
use coco_grammar::ast::{Term, TermKind};

/// A part of an arithmetic expression that is not arithmetic.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Leaf<'a> {
    /// An atom or compound: a number only if it is a random variable.
    Callable(&'a Term),
    /// A string, list or set: never a number.
    Data(&'a Term),
}

/// Named constants of arithmetic.
const CONSTANTS: &[&str] = &["pi", "e", "inf", "infinite", "nan", "epsilon"];

pub(crate) fn is_function(name: &str, arity: usize) -> bool {
    crate::ground::arithmetic::FUNCTIONS
        .iter()
        .any(|(function, function_arity)| *function == name && *function_arity == arity)
}

pub(crate) fn is_constant(name: &str) -> bool {
    CONSTANTS.contains(&name)
}

/// Collects the leaves of an expression that are not arithmetic, left to right.
pub(crate) fn non_numeric_leaves<'a>(term: &'a Term, leaves: &mut Vec<Leaf<'a>>) {
    match &term.kind {
        TermKind::Var(_) | TermKind::Int(_) | TermKind::Float(_) => {}
        TermKind::Atom(name) if is_constant(name) => {}
        TermKind::Atom(_) => leaves.push(Leaf::Callable(term)),
        TermKind::Compound(name, args) if is_function(name, args.len()) => {
            args.iter().for_each(|arg| non_numeric_leaves(arg, leaves))
        }
        TermKind::Compound(_, _) => leaves.push(Leaf::Callable(term)),
        TermKind::Str(_) | TermKind::List(_, _) | TermKind::Set(_) => leaves.push(Leaf::Data(term)),
        TermKind::BinOp(_, lhs, rhs) => {
            non_numeric_leaves(lhs, leaves);
            non_numeric_leaves(rhs, leaves);
        }
        TermKind::Neg(inner) => non_numeric_leaves(inner, leaves),
    }
}

/// The value of a constant expression; `None` when it contains a variable or anything not arithmetic,
/// or when its arithmetic is undefined. The arithmetic is the grounder's (ProbLog's), so `1/10` in a
/// probability is 0.1.
pub(crate) fn eval_const(term: &Term) -> Option<f64> {
    eval_num(term).map(Num::as_f64)
}

fn eval_num(term: &Term) -> Option<Num> {
    let apply = |name: &str, args: &[Num]| crate::ground::arithmetic::apply(name, args)?.ok();
    match &term.kind {
        TermKind::Int(value) => Some(Num::Int(*value)),
        TermKind::Float(value) => Some(Num::Float(*value)),
        TermKind::Atom(name) => crate::ground::arithmetic::constant(name),
        TermKind::Neg(inner) => apply("-", &[eval_num(inner)?]),
        TermKind::BinOp(op, lhs, rhs) => apply(op.as_str(), &[eval_num(lhs)?, eval_num(rhs)?]),
        TermKind::Compound(name, args) => {
            let values: Option<Vec<Num>> = args.iter().map(eval_num).collect();
            apply(name, &values?)
        }
        TermKind::Var(_) | TermKind::Str(_) | TermKind::List(_, _) | TermKind::Set(_) => None,
    }
}

/// A short rendering of a term for messages: `over(X, red)`, `[0, 1]`, `"text"`.
pub(crate) fn describe(term: &Term) -> String {
    let list = |items: &[Term]| items.iter().map(describe).collect::<Vec<_>>().join(", ");
    match &term.kind {
        TermKind::Var(name) | TermKind::Atom(name) => name.clone(),
        TermKind::Int(value) => value.to_string(),
        TermKind::Float(value) => format!("{value:?}"),
        TermKind::Str(text) => format!("{text:?}"),
        TermKind::Compound(name, args) => format!("{name}({})", list(args)),
        TermKind::List(items, None) => format!("[{}]", list(items)),
        TermKind::List(items, Some(tail)) => format!("[{} | {}]", list(items), describe(tail)),
        TermKind::Set(items) => format!("{{{}}}", list(items)),
        TermKind::BinOp(op, lhs, rhs) => {
            format!("{} {} {}", describe(lhs), op.as_str(), describe(rhs))
        }
        TermKind::Neg(inner) => format!("-{}", describe(inner)),
    }
}

/// A number for messages: `1.5`, `0.1`, `inf`.
pub(crate) fn format_number(value: f64) -> String {
    if value.is_finite() && value == value.trunc() && value.abs() < 1e15 {
        format!("{value:.0}")
    } else {
        let text = format!("{value:.6}");
        let text = text.trim_end_matches('0');
        if value.is_finite() {
            text.trim_end_matches('.').to_string()
        } else {
            format!("{value}")
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use coco_grammar::ast::ArithOp;
    use coco_grammar::Span;

    fn num(value: f64) -> Term {
        Term::new(TermKind::Float(value), Span::default())
    }

    fn bin(op: ArithOp, lhs: Term, rhs: Term) -> Term {
        Term::new(
            TermKind::BinOp(op, Box::new(lhs), Box::new(rhs)),
            Span::default(),
        )
    }

    #[test]
    fn evaluates_constant_expressions() {
        let tenth = bin(
            ArithOp::Div,
            Term::new(TermKind::Int(1), Span::default()),
            num(10.0),
        );
        assert_eq!(eval_const(&tenth), Some(0.1));
        assert_eq!(
            eval_const(&bin(ArithOp::Mul, num(0.5), num(0.4))),
            Some(0.2)
        );
        let sqrt = Term::new(
            TermKind::Compound("sqrt".into(), vec![num(4.0)]),
            Span::default(),
        );
        assert_eq!(eval_const(&sqrt), Some(2.0));
        let var = Term::new(TermKind::Var("P".into()), Span::default());
        assert_eq!(eval_const(&bin(ArithOp::Mul, var, num(0.5))), None);
    }

    #[test]
    fn finds_non_numeric_leaves() {
        let red = Term::new(TermKind::Atom("red".into()), Span::new(4, 7));
        let expr = bin(ArithOp::Add, num(1.0), red.clone());
        let mut leaves = Vec::new();
        non_numeric_leaves(&expr, &mut leaves);
        assert_eq!(leaves, vec![Leaf::Callable(&red)]);
    }

    #[test]
    fn formats_numbers_briefly() {
        assert_eq!(format_number(1.5), "1.5");
        assert_eq!(format_number(2.0), "2");
        assert_eq!(format_number(0.1 + 0.2), "0.3");
        assert_eq!(format_number(f64::INFINITY), "inf");
    }
}
