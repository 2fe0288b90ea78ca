//! ProbLog's negative heads, `p::\+ a :- body.`, rewritten into ordinary clauses once every source is
//! merged (the driver calls this before the checker, so everything after sees a plain program).
//!
//! ProbLog's semantics, found by running it (docs/notes/problog.md): an atom with negative heads holds
//! when some positive clause derives it and no negative clause fires. So for each predicate `a/n` with a
//! negative head, the positive clauses are renamed to `a$pos/n`, the negative ones (their `\+` removed)
//! to `a$neg/n`, and one rule joins them: `a(X1..Xn) :- 'a$pos'(X1..Xn), \+ 'a$neg'(X1..Xn).` With
//! `0.8::a. 0.5::c. 0.5::\+ a :- c.` that gives 0.8 * (1 - 0.25) = 0.6, ProbLog's answer. ProbLog
//! refuses a negative head whose atom has no positive clause ("No clauses found for a_p/0"); so does
//! CoCo (E0101 at the negative head). A negative choice of an annotated disjunction or a distributional
//! clause is refused too (E0012): ProbLog gives them no documented meaning.

use coco_grammar::ast::{self, Body, BodyKind, Head, Item, Term, TermKind};
use coco_grammar::{Code, Diagnostic, Span};
use std::collections::BTreeMap;

const POSITIVE_SUFFIX: &str = "$pos";
const NEGATIVE_SUFFIX: &str = "$neg";

/// The atom under a negative head `\+(a)` the classifier kept.
fn negative_atom(atom: &Term) -> Option<&Term> {
    match &atom.kind {
        TermKind::Compound(name, args) if name == "\\+" && args.len() == 1 => args.first(),
        _ => None,
    }
}

fn renamed(atom: &Term, suffix: &str) -> Term {
    let kind = match &atom.kind {
        TermKind::Atom(name) => TermKind::Atom(format!("{name}{suffix}")),
        TermKind::Compound(name, args) => {
            TermKind::Compound(format!("{name}{suffix}"), args.clone())
        }
        other => other.clone(),
    };
    Term {
        kind,
        span: atom.span,
    }
}

fn key_of(atom: &Term) -> Option<(String, usize)> {
    atom.functor()
        .map(|(name, arity)| (name.to_string(), arity))
}

/// Rewrites the negative heads of `program` in place; problems go to `diagnostics`.
pub(crate) fn rewrite(program: &mut ast::SourceFile, diagnostics: &mut Vec<Diagnostic>) {
    // The predicates with a negative head, and the span of the first one.
    let mut negative: BTreeMap<(String, usize), Span> = BTreeMap::new();
    for item in &mut program.items {
        let Item::Clause(clause) = item else {
            continue;
        };
        match &clause.head {
            Head::Atom { atom, .. } => {
                if let Some(key) = negative_atom(atom).and_then(key_of) {
                    negative.entry(key).or_insert(clause.span);
                }
            }
            Head::Disjunction(choices) => {
                if let Some(choice) = choices.iter().find(|c| negative_atom(&c.atom).is_some()) {
                    diagnostics.push(refused(choice.span, "in an annotated disjunction"));
                }
            }
            Head::Distribution { atom, .. } => {
                if negative_atom(atom).is_some() {
                    diagnostics.push(refused(atom.span, "of a distributional clause"));
                }
            }
        }
    }
    if negative.is_empty() {
        return;
    }
    let mut has_positive: BTreeMap<(String, usize), bool> = BTreeMap::new();
    for item in &mut program.items {
        let Item::Clause(clause) = item else {
            continue;
        };
        let atoms: Vec<&mut Term> = match &mut clause.head {
            Head::Atom { atom, .. } => vec![atom],
            Head::Disjunction(choices) => choices.iter_mut().map(|c| &mut c.atom).collect(),
            Head::Distribution { atom, .. } => vec![atom],
        };
        for atom in atoms {
            if let Some(inner) = negative_atom(atom) {
                if key_of(inner).is_some_and(|key| negative.contains_key(&key)) {
                    *atom = renamed(inner, NEGATIVE_SUFFIX);
                }
            } else if let Some(key) = key_of(atom).filter(|key| negative.contains_key(key)) {
                *atom = renamed(atom, POSITIVE_SUFFIX);
                has_positive.insert(key, true);
            }
        }
    }
    for ((name, arity), span) in negative {
        if !has_positive.contains_key(&(name.clone(), arity)) {
            diagnostics.push(
                Diagnostic::new(
                    Code::UnknownPredicate,
                    span,
                    format!("a negative head for `{name}/{arity}`, which has no positive clause"),
                )
                .with_label("nothing can derive the atom this clause negates")
                .with_help(format!(
                    "ProbLog refuses this too; add a clause for `{name}/{arity}`, or remove this one"
                )),
            );
            continue;
        }
        program
            .items
            .push(Item::Clause(joining_rule(&name, arity, span)));
    }
}

/// `a(X1..Xn) :- 'a$pos'(X1..Xn), \+ 'a$neg'(X1..Xn).`
fn joining_rule(name: &str, arity: usize, span: Span) -> ast::Clause {
    let vars: Vec<Term> = (1..=arity)
        .map(|idx| Term::new(TermKind::Var(format!("X{idx}")), span))
        .collect();
    let atom = |name: String| {
        if arity == 0 {
            Term::new(TermKind::Atom(name), span)
        } else {
            Term::new(TermKind::Compound(name, vars.clone()), span)
        }
    };
    let goal = |term: Term| Body {
        kind: BodyKind::Goal(term),
        span,
    };
    let body = Body {
        kind: BodyKind::And(vec![
            goal(atom(format!("{name}{POSITIVE_SUFFIX}"))),
            Body {
                kind: BodyKind::Not(Box::new(goal(atom(format!("{name}{NEGATIVE_SUFFIX}"))))),
                span,
            },
        ]),
        span,
    };
    ast::Clause {
        head: Head::Atom {
            prob: None,
            atom: atom(name.to_string()),
        },
        body: Some(body),
        doc: None,
        span,
    }
}

fn refused(span: Span, place: &str) -> Diagnostic {
    Diagnostic::new(
        Code::InvalidHead,
        span,
        format!("a negative head {place} is not supported"),
    )
    .with_label("`\\+` here")
    .with_help("write the negative head as a clause of its own: `p::\\+ a :- body.`")
}
