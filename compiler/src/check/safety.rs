//! Variable safety: every clause must be range-restricted, so that grounding can enumerate it, and every
//! goal that needs ground arguments (a negation, `\=`, a comparison, the right side of `is`) must get them.
//!
//! The body is walked left to right, as Prolog runs it, with the set of variables bound so far. A positive
//! goal binds all its variables; `X is E` binds X; `L = R` binds one side once the other is ground (pending
//! unifications are retried after every new binding, so `X = Y, p(Y)` binds X too); a disjunction binds what
//! every branch binds. A variable that a goal needs but that is not bound at that point is reported once,
//! where it is first needed, and then counts as reported, so one mistake gives one diagnostic. After the
//! body, head variables (including a probability variable and distribution parameters) must be bound.
//! Last, a named variable that occurs once in the clause is a likely typo: a singleton warning.
//!
//! Grounding runs top-down from the queries, as in ProbLog, so a head argument that every caller passes
//! ground is bound when the body runs: `rule_1(X) :- \+ over(X, red).` is safe when it is only called as
//! `rule_1(x)` or from a body that has bound X. These *input* arguments come from a greatest fixpoint: start
//! with every argument of every called predicate as input (and both of `constitution/2`, which the
//! evaluator calls with a state and a measurement), walk every clause with its input head variables bound,
//! and drop each argument that some call site passes unbound, until nothing changes. Facts get input
//! arguments like rules (ProbLog grounds `eq(X, X).` per call); a fact variable that some caller leaves
//! unbound is reported.

use super::arith::{self, Leaf};
use super::symbols::{PredicateKey, Symbols};
use coco_grammar::ast::{self, Body, BodyKind, Term};
use coco_grammar::{Code, Diagnostic, Span};
use std::collections::{BTreeMap, BTreeSet};

pub(crate) fn check(file: &ast::SourceFile, symbols: &Symbols, diagnostics: &mut Vec<Diagnostic>) {
    let modes = infer_input_arguments(file, symbols);
    for item in &file.items {
        if let ast::Item::Clause(clause) = item {
            let mut calls = Vec::new();
            check_clause(clause, &modes, diagnostics, &mut calls);
        }
    }
}

/// Per predicate, which head arguments every call site passes ground.
type Modes = BTreeMap<PredicateKey, Vec<bool>>;

/// A call of a predicate and, per argument, whether it is ground at that point.
type Call<'a> = (&'a Term, Vec<bool>);

fn infer_input_arguments(file: &ast::SourceFile, symbols: &Symbols) -> Modes {
    let entry = PredicateKey::new("constitution", 2);
    let mut modes: Modes = symbols
        .predicates
        .iter()
        .map(|(key, symbol)| {
            (
                key.clone(),
                vec![*key == entry || !symbol.uses.is_empty(); key.arity],
            )
        })
        .collect();
    let top_level = file.items.iter().filter_map(|item| match item {
        ast::Item::Query(query) => Some(&query.atom),
        ast::Item::Evidence(evidence) => Some(&evidence.atom),
        _ => None,
    });
    for atom in top_level {
        let ground: Vec<bool> = atom
            .args()
            .iter()
            .map(|arg| Bindings::default().is_ground(arg))
            .collect();
        drop_unbound(&mut modes, atom, &ground);
    }
    loop {
        let mut changed = false;
        for item in &file.items {
            let ast::Item::Clause(clause) = item else {
                continue;
            };
            // The calls in a predicate that nothing calls never run: they constrain nobody.
            let head_key = match &clause.head {
                ast::Head::Atom { atom, .. } | ast::Head::Distribution { atom, .. } => {
                    PredicateKey::of(atom)
                }
                ast::Head::Disjunction(_) => None,
            };
            let uncalled = head_key.is_some_and(|key| {
                key != entry
                    && symbols
                        .predicates
                        .get(&key)
                        .is_some_and(|symbol| symbol.uses.is_empty())
            });
            if uncalled {
                continue;
            }
            let mut calls = Vec::new();
            check_clause(clause, &modes, &mut Vec::new(), &mut calls);
            for (atom, ground) in calls {
                changed |= drop_unbound(&mut modes, atom, &ground);
            }
        }
        if !changed {
            return modes;
        }
    }
}

/// Marks the arguments a call passes unbound as not input; true when that changed anything.
fn drop_unbound(modes: &mut Modes, atom: &Term, ground: &[bool]) -> bool {
    let Some(inputs) = PredicateKey::of(atom).and_then(|key| modes.get_mut(&key)) else {
        return false;
    };
    let mut changed = false;
    for (input, ground) in inputs.iter_mut().zip(ground) {
        if *input && !*ground {
            *input = false;
            changed = true;
        }
    }
    changed
}

#[derive(Clone, Default)]
struct Bindings<'a> {
    bound: BTreeSet<&'a str>,
    /// Variables already reported in this clause.
    reported: BTreeSet<&'a str>,
    /// Unifications with neither side ground yet.
    pending: Vec<(&'a Term, &'a Term)>,
}

impl<'a> Bindings<'a> {
    fn is_ground(&self, term: &'a Term) -> bool {
        let mut ground = true;
        term.for_each_var(&mut |name, _| ground &= name != "_" && self.bound.contains(name));
        ground
    }

    fn bind(&mut self, term: &'a Term) {
        term.for_each_var(&mut |name, _| {
            if name != "_" {
                self.bound.insert(name);
            }
        });
        self.retry_pending();
    }

    fn retry_pending(&mut self) {
        loop {
            let Some(idx) = self
                .pending
                .iter()
                .position(|(lhs, rhs)| self.is_ground(lhs) || self.is_ground(rhs))
            else {
                return;
            };
            let (lhs, rhs) = self.pending.swap_remove(idx);
            for side in [lhs, rhs] {
                side.for_each_var(&mut |name, _| {
                    if name != "_" {
                        self.bound.insert(name);
                    }
                });
            }
        }
    }

    /// Reports each variable of `term` that is not bound yet, once per clause.
    fn require(&mut self, term: &'a Term, report: &mut impl FnMut(&'a str, Span)) {
        term.for_each_var(&mut |name, span| {
            if name.starts_with('_') || self.bound.contains(name) || self.reported.contains(name) {
                return;
            }
            self.reported.insert(name);
            report(name, span);
        });
    }
}

fn check_clause<'a>(
    clause: &'a ast::Clause,
    modes: &Modes,
    diagnostics: &mut Vec<Diagnostic>,
    calls: &mut Vec<Call<'a>>,
) {
    let mut bindings = Bindings::default();
    // Head arguments that every caller passes ground count as bound. An annotated disjunction is called
    // through one of its heads; an argument that is an input of the head it is called through is bound
    // there (the grounder reports a call that leaves it unbound, E0407).
    // Facts too: ProbLog grounds `eq(X, X).` and `0.5::b(X).` per call, so a fact's variable that every
    // caller passes ground is bound.
    let head_atoms: Vec<&Term> = match &clause.head {
        ast::Head::Atom { atom, .. } | ast::Head::Distribution { atom, .. } => vec![atom],
        ast::Head::Disjunction(choices) => choices.iter().map(|choice| &choice.atom).collect(),
    };
    for atom in head_atoms {
        let inputs = PredicateKey::of(atom).and_then(|key| modes.get(&key));
        for (arg, input) in atom.args().iter().zip(inputs.into_iter().flatten()) {
            if *input {
                bindings.bind(arg);
            }
        }
    }
    if let Some(body) = &clause.body {
        walk(body, &mut bindings, diagnostics, calls);
    }
    check_head(clause, &mut bindings, diagnostics);
    check_singletons(clause, &bindings.reported, diagnostics);
}

fn walk<'a>(
    body: &'a Body,
    bindings: &mut Bindings<'a>,
    diagnostics: &mut Vec<Diagnostic>,
    calls: &mut Vec<Call<'a>>,
) {
    match &body.kind {
        BodyKind::Goal(term) => {
            record_call(term, bindings, calls);
            bindings.bind(term);
        }
        // `\+ (node(X), node(Y), \+ path(X, Y))`: a negated conjunction or disjunction is its own scope;
        // its positive goals bind variables for the goals after them inside it (as ProbLog grounds it),
        // and nothing it binds escapes.
        BodyKind::Not(inner) if matches!(inner.kind, BodyKind::And(_) | BodyKind::Or(_)) => {
            let mut local = bindings.clone();
            walk(inner, &mut local, diagnostics, calls);
            let reported: Vec<&'a str> = local.reported.iter().copied().collect();
            bindings.reported.extend(reported);
        }
        BodyKind::Not(inner) => {
            super::symbols::for_each_leaf(inner, true, &mut |leaf, _| {
                record_leaf_calls(leaf, bindings, calls)
            });
            for_each_body_term(inner, &mut |term| {
                bindings.require(term, &mut |name, span| {
                    diagnostics.push(
                        Diagnostic::new(
                            Code::UnsafeNegatedVariable,
                            span,
                            format!("variable `{name}` under negation is not bound"),
                        )
                        .with_label(format!("no earlier positive goal binds `{name}`"))
                        .with_help(format!(
                            "bind `{name}` with a positive goal before the negation, or write `_`"
                        )),
                    )
                })
            });
        }
        BodyKind::And(goals) => goals
            .iter()
            .for_each(|goal| walk(goal, bindings, diagnostics, calls)),
        BodyKind::Or(branches) => {
            let before = bindings.clone();
            let mut bound: Option<BTreeSet<&'a str>> = None;
            for branch in branches {
                let mut branch_bindings = before.clone();
                branch_bindings
                    .reported
                    .extend(bindings.reported.iter().copied());
                walk(branch, &mut branch_bindings, diagnostics, calls);
                bindings
                    .reported
                    .extend(branch_bindings.reported.iter().copied());
                bound = Some(match bound {
                    None => branch_bindings.bound,
                    Some(so_far) => so_far
                        .intersection(&branch_bindings.bound)
                        .copied()
                        .collect(),
                });
            }
            bindings.bound = bound.unwrap_or(before.bound);
            bindings.retry_pending();
        }
        BodyKind::Compare(op, lhs, rhs) => {
            record_leaf_calls(body, bindings, calls);
            for side in [lhs, rhs] {
                bindings.require(side, &mut |name, span| {
                    diagnostics.push(not_ground(
                        name,
                        span,
                        &format!("the comparison `{}`", op.as_str()),
                    ))
                });
            }
        }
        BodyKind::Is(lhs, rhs) => {
            bindings.require(rhs, &mut |name, span| {
                diagnostics.push(not_ground(name, span, "the right side of `is`"))
            });
            bindings.bind(lhs);
        }
        BodyKind::Unify(lhs, rhs) => {
            if bindings.is_ground(rhs) {
                bindings.bind(lhs);
            } else if bindings.is_ground(lhs) {
                bindings.bind(rhs);
            } else {
                bindings.pending.push((lhs, rhs));
            }
        }
        BodyKind::NotUnify(lhs, rhs) => {
            for side in [lhs, rhs] {
                bindings.require(side, &mut |name, span| {
                    diagnostics.push(
                        Diagnostic::new(Code::UnsafeNegatedVariable, span, format!("variable `{name}` in `\\=` is not bound"))
                            .with_label(format!("no earlier positive goal binds `{name}`"))
                            .with_help("`\\=` is the negation of `=`: bind both sides with a positive goal before it"),
                    )
                });
            }
        }
    }
}

fn record_call<'a>(term: &'a Term, bindings: &Bindings<'a>, calls: &mut Vec<Call<'a>>) {
    calls.push((
        term,
        term.args()
            .iter()
            .map(|arg| bindings.is_ground(arg))
            .collect(),
    ));
}

/// Records the calls of a goal, or of the random variables of a comparison (any callable operand: only
/// the predicates in the mode table count, and a non-numeric one is reported elsewhere).
fn record_leaf_calls<'a>(leaf: &'a Body, bindings: &Bindings<'a>, calls: &mut Vec<Call<'a>>) {
    match &leaf.kind {
        BodyKind::Goal(term) => record_call(term, bindings, calls),
        BodyKind::Compare(_, lhs, rhs) => {
            let mut leaves = Vec::new();
            arith::non_numeric_leaves(lhs, &mut leaves);
            arith::non_numeric_leaves(rhs, &mut leaves);
            for leaf in leaves {
                if let Leaf::Callable(term) = leaf {
                    record_call(term, bindings, calls);
                }
            }
        }
        _ => {}
    }
}

fn not_ground(name: &str, span: Span, place: &str) -> Diagnostic {
    Diagnostic::new(
        Code::NonGroundQuery,
        span,
        format!("variable `{name}` is not bound in {place}"),
    )
    .with_label(format!("no earlier positive goal binds `{name}`"))
    .with_help("arithmetic needs numbers: bind the variable with a positive goal before this one")
}

/// The head's terms with what they are, for messages.
fn head_terms(clause: &ast::Clause) -> Vec<(&Term, &'static str)> {
    match &clause.head {
        ast::Head::Atom { prob, atom } => {
            let mut terms: Vec<(&Term, &'static str)> =
                prob.iter().map(|prob| (prob, "probability")).collect();
            terms.push((atom, "head"));
            terms
        }
        ast::Head::Disjunction(choices) => choices
            .iter()
            .flat_map(|choice| [(&choice.prob, "probability"), (&choice.atom, "head")])
            .collect(),
        ast::Head::Distribution { atom, dist } => {
            let mut terms = vec![(atom, "head")];
            terms.extend(
                dist.args()
                    .iter()
                    .map(|param| (param, "distribution parameter")),
            );
            terms
        }
    }
}

fn check_head<'a>(
    clause: &'a ast::Clause,
    bindings: &mut Bindings<'a>,
    diagnostics: &mut Vec<Diagnostic>,
) {
    let is_fact = clause.body.is_none();
    for (term, role) in head_terms(clause) {
        bindings.require(term, &mut |name, span| {
            let diagnostic = if is_fact && role == "head" {
                Diagnostic::new(
                    Code::UnsafeHeadVariable,
                    span,
                    format!("variable `{name}` in a fact"),
                )
                .with_label("some call leaves it unbound, so the fact would not be ground")
                .with_help("pass it a value at every call, write `_` if any value is meant, or add a body goal that binds it")
            } else {
                Diagnostic::new(
                    Code::UnsafeHeadVariable,
                    span,
                    format!("{role} variable `{name}` is not bound by the body"),
                )
                .with_label(format!("no positive body goal binds `{name}`"))
                .with_help(format!("add a body goal that binds `{name}`"))
            };
            diagnostics.push(diagnostic);
        });
    }
}

fn check_singletons<'a>(
    clause: &'a ast::Clause,
    reported: &BTreeSet<&str>,
    diagnostics: &mut Vec<Diagnostic>,
) {
    let mut occurrences: BTreeMap<&'a str, (usize, Span)> = BTreeMap::new();
    let mut count = |term: &'a Term| {
        term.for_each_var(&mut |name, span| {
            let entry = occurrences.entry(name).or_insert((0, span));
            entry.0 += 1;
        })
    };
    for (term, _) in head_terms(clause) {
        count(term);
    }
    if let Some(body) = &clause.body {
        for_each_body_term(body, &mut count);
    }
    for (name, (n_occurrences, span)) in occurrences {
        if n_occurrences == 1 && !name.starts_with('_') && !reported.contains(name) {
            diagnostics.push(
                Diagnostic::new(
                    Code::SingletonVariable,
                    span,
                    format!("singleton variable `{name}`"),
                )
                .with_label("occurs only once in the clause")
                .with_help(format!(
                    "write `_` or `_{name}` if it is meant to match anything"
                )),
            );
        }
    }
}

/// Calls `visit` on every term of a body, left to right.
fn for_each_body_term<'a>(body: &'a Body, visit: &mut impl FnMut(&'a Term)) {
    match &body.kind {
        BodyKind::Goal(term) => visit(term),
        BodyKind::Not(inner) => for_each_body_term(inner, visit),
        BodyKind::And(goals) | BodyKind::Or(goals) => goals
            .iter()
            .for_each(|goal| for_each_body_term(goal, visit)),
        BodyKind::Compare(_, lhs, rhs)
        | BodyKind::Is(lhs, rhs)
        | BodyKind::Unify(lhs, rhs)
        | BodyKind::NotUnify(lhs, rhs) => {
            visit(lhs);
            visit(rhs);
        }
    }
}
