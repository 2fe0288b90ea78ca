//! Classification of parsed clause terms into items: which term is a rule, a probabilistic fact, an
//! annotated disjunction, a distributional clause or a directive, and how a body term becomes goals.
//!
//! The grammar parses every clause as one Prolog operator term (`:-(Head, Body)`, `::(P, A)`, `;(A, B)` ...).
//! Here those shapes become the AST's items. This is still syntax: a shape that cannot be a clause (a number as
//! head, a variable as goal, `::` inside a body) is a diagnostic, and the item is dropped.

use crate::ast::{
    Body, BodyKind, BuiltinDecl, Choice, Clause, CompareOp, DoubtDomain, DoubtFeature, Evidence,
    Head, Item, Query, SourceFile, Term, TermKind, AGGREGATE_TERM, QUERY_RULE_HEAD,
};
use crate::codes::Code;
use crate::diagnostic::Diagnostic;
use crate::parser::DocComment;
use crate::span::Span;

/// The items of the parsed clause terms, and the start offsets of the clauses dropped with an error: the
/// parser adds the names in those to `unparsed_names`, as for a clause it skipped, so that the checker
/// does not call what a dropped clause defined unknown, nor what it used unused.
pub(crate) fn classify(
    terms: Vec<Term>,
    doc_comments: &[DocComment],
    diagnostics: &mut Vec<Diagnostic>,
) -> (SourceFile, Vec<usize>) {
    let mut items = Vec::new();
    let mut dropped_starts = Vec::new();
    let mut previous_end = 0u32;
    for term in terms {
        let doc = doc_before(doc_comments, previous_end, term.span.start);
        previous_end = term.span.end;
        let start = term.span.start as usize;
        let (n_items, n_diagnostics) = (items.len(), diagnostics.len());
        if let Some(query_rule) = classify_query_rule(&term, diagnostics) {
            items.extend(query_rule);
        } else if let Some(item) = classify_clause(term, doc, diagnostics) {
            items.push(item);
        }
        let refused = diagnostics[n_diagnostics..]
            .iter()
            .any(Diagnostic::is_error);
        if items.len() == n_items && refused {
            dropped_starts.push(start);
        }
    }
    let file = SourceFile {
        items,
        unparsed_names: Default::default(),
    };
    (file, dropped_starts)
}

/// The doc comment lines between the end of the previous clause and the start of this one.
fn doc_before(doc_comments: &[DocComment], after: u32, before: u32) -> Option<String> {
    let lines: Vec<&str> = doc_comments
        .iter()
        .filter(|doc| doc.span.start >= after && doc.span.end <= before)
        .map(|doc| doc.text.as_str())
        .collect();
    (!lines.is_empty()).then(|| lines.join("\n"))
}

fn compound<'a>(term: &'a Term, name: &str, arity: usize) -> Option<&'a [Term]> {
    match &term.kind {
        TermKind::Compound(functor, args) if functor == name && args.len() == arity => Some(args),
        _ => None,
    }
}

fn classify_clause(
    mut term: Term,
    doc: Option<String>,
    diagnostics: &mut Vec<Diagnostic>,
) -> Option<Item> {
    let span = term.span;
    if let Some([directive]) = compound(&term, ":-", 1) {
        return classify_directive(directive.clone(), doc, span, diagnostics);
    }
    let (head_term, body) = match &mut term.kind {
        TermKind::Compound(functor, args) if functor == ":-" && args.len() == 2 => {
            // Moved out, not cloned: a body of 10^5 goals is a chain that deep.
            let mut parts = std::mem::take(args).into_iter();
            let (Some(head), Some(body)) = (parts.next(), parts.next()) else {
                return None;
            };
            let (head, body) = match aggregate_rule(head, body) {
                Ok(rewritten) => rewritten,
                Err(refused) => {
                    diagnostics.push(*refused);
                    return None;
                }
            };
            if refuse_aggregates(&head, &body, diagnostics) {
                return None;
            }
            let body = classify_body(&body, diagnostics)?;
            (head, Some(body))
        }
        _ => {
            if refuse_aggregates(&term, &term, diagnostics) {
                return None;
            }
            (term, None)
        }
    };
    if body.is_none() {
        if let Some(item) = classify_fact_directive(&head_term, span, diagnostics) {
            return item;
        }
    }
    let head = classify_head(&head_term, diagnostics)?;
    if let (Head::Atom { prob: None, atom }, None) = (&head, &body) {
        if negated(atom).is_some() {
            // ProbLog refuses it too ("Unexpected fact"): a certain negative fact says nothing.
            diagnostics.push(
                Diagnostic::new(
                    Code::InvalidHead,
                    atom.span,
                    "a negative fact without a probability",
                )
                .with_label("`\\+ a.` alone is not a clause")
                .with_help("give it a probability (`0.3::\\+ a.`) or a body (`\\+ a :- b.`)"),
            );
            return None;
        }
    }
    Some(Item::Clause(Clause {
        head,
        body,
        doc,
        span,
    }))
}

/// ProbLog's aggregate head (`library(aggregate)`): `p(G1, ..., Gn, sum<V>) :- Body.` is the rule
/// `p(G1, ..., Gn, R) :- aggregate(sum, V, [G1, ..., Gn], Body, ([G1, ..., Gn], R)).`, the rewrite
/// ProbLog's own parser makes (`PrologFactory.build_clause`); `aggregate/5` is a builtin of the prelude.
/// `R` is a variable name the clause does not use. The rule as it is when the head's last argument is
/// no aggregate; an error for a function `library(aggregate)` does not define (ProbLog would call a
/// `count/2` of the program's own; CoCo refuses it by name).
fn aggregate_rule(head: Term, body: Term) -> Result<(Term, Term), Box<Diagnostic>> {
    let Some(aggregate) = aggregate_head(&head) else {
        return Ok((head, body));
    };
    aggregate.rewrite(&head, body)
}

/// The parts of a head `P::p(G1, ..., Gn, F<V>)`.
struct AggregateHead<'a> {
    prob: Option<&'a Term>,
    name: &'a str,
    atom_span: Span,
    groups: &'a [Term],
    last: &'a Term,
    function: &'a Term,
    var: &'a Term,
}

fn aggregate_head(head: &Term) -> Option<AggregateHead<'_>> {
    let (prob, atom) = match compound(head, "::", 2) {
        Some([prob, atom]) => (Some(prob), atom),
        _ => (None, head),
    };
    let TermKind::Compound(name, args) = &atom.kind else {
        return None;
    };
    let (last, groups) = args.split_last()?;
    let [function, var] = compound(last, AGGREGATE_TERM, 2)? else {
        return None;
    };
    Some(AggregateHead {
        prob,
        name,
        atom_span: atom.span,
        groups,
        last,
        function,
        var,
    })
}

impl AggregateHead<'_> {
    fn rewrite(&self, head: &Term, body: Term) -> Result<(Term, Term), Box<Diagnostic>> {
        let (last, function, var, groups) = (self.last, self.function, self.var, self.groups);
        if !matches!(&function.kind, TermKind::Atom(name) if AGGREGATE_FUNCTIONS.contains(&name.as_str()))
        {
            return Err(Box::new(
                Diagnostic::new(
                    Code::Unsupported,
                    last.span,
                    format!(
                        "the aggregate `{}` is not one of ProbLog's library(aggregate)",
                        crate::print::term(last)
                    ),
                )
                .with_label("an aggregate function it does not define")
                .with_help("the aggregate functions are `sum`, `avg`, `min` and `max`"),
            ));
        }
        let mut used = Vec::new();
        var_names(head, &mut used);
        var_names(&body, &mut used);
        let result_name = (0..)
            .map(|n| match n {
                0 => "AggregateResult".to_string(),
                n => format!("AggregateResult{n}"),
            })
            .find(|candidate| !used.contains(candidate))
            .unwrap_or_default();
        let at = |kind: TermKind| Term::new(kind, last.span);
        let result = at(TermKind::Var(result_name));
        let group = at(TermKind::List(groups.to_vec(), None));
        let pair = at(TermKind::Compound(
            ",".to_string(),
            vec![group.clone(), result.clone()],
        ));
        let body_span = body.span;
        let call = Term::new(
            TermKind::Compound(
                "aggregate".to_string(),
                vec![function.clone(), var.clone(), group, body, pair],
            ),
            body_span,
        );
        let mut head_args = groups.to_vec();
        head_args.push(result);
        let new_atom = Term::new(
            TermKind::Compound(self.name.to_string(), head_args),
            self.atom_span,
        );
        let new_head = match self.prob {
            Some(prob) => Term::new(
                TermKind::Compound("::".to_string(), vec![prob.clone(), new_atom]),
                head.span,
            ),
            None => new_atom,
        };
        Ok((new_head, call))
    }
}

/// The names of the variables of a term, without recursion (a body may be a chain of 10^5 goals).
fn var_names(term: &Term, out: &mut Vec<String>) {
    let mut stack = vec![term];
    while let Some(term) = stack.pop() {
        match &term.kind {
            TermKind::Var(name) => out.push(name.clone()),
            TermKind::Compound(_, args) | TermKind::Set(args) => stack.extend(args.iter()),
            TermKind::List(items, tail) => {
                stack.extend(items.iter());
                stack.extend(tail.iter().map(|tail| &**tail));
            }
            TermKind::BinOp(_, lhs, rhs) => {
                stack.push(lhs);
                stack.push(rhs);
            }
            TermKind::Neg(inner) => stack.push(inner),
            TermKind::Atom(_) | TermKind::Int(_) | TermKind::Float(_) | TermKind::Str(_) => {}
        }
    }
}

/// The functions of ProbLog's `library(aggregate)`: `sum<V>`, `avg<V>`, `min<V>`, `max<V>`.
pub const AGGREGATE_FUNCTIONS: &[&str] = &["sum", "avg", "min", "max"];

/// An aggregate `sum<V>` anywhere else than as the last argument of a rule's head (which
/// [`aggregate_rule`] has rewritten): refused by name, one diagnostic per clause. `true`: refused.
fn refuse_aggregates(head: &Term, body: &Term, diagnostics: &mut Vec<Diagnostic>) -> bool {
    let Some(found) = find_aggregate(head).or_else(|| find_aggregate(body)) else {
        return false;
    };
    diagnostics.push(
        Diagnostic::new(
            Code::Unsupported,
            found.span,
            format!(
                "the aggregate `{}` is only allowed as the last argument of a rule's head",
                crate::print::term(found)
            ),
        )
        .with_label("an aggregate here")
        .with_help("write `p(Group, sum<V>) :- Body.` (ProbLog's `library(aggregate)`)"),
    );
    true
}

fn find_aggregate(term: &Term) -> Option<&Term> {
    let mut stack = vec![term];
    while let Some(term) = stack.pop() {
        match &term.kind {
            TermKind::Compound(name, _) if name == AGGREGATE_TERM => return Some(term),
            TermKind::Compound(_, args) | TermKind::Set(args) => stack.extend(args.iter().rev()),
            TermKind::List(items, tail) => {
                stack.extend(tail.iter().map(|tail| &**tail));
                stack.extend(items.iter().rev());
            }
            TermKind::BinOp(_, lhs, rhs) => {
                stack.push(rhs);
                stack.push(lhs);
            }
            TermKind::Neg(inner) => stack.push(inner),
            _ => {}
        }
    }
    None
}

/// ProbLog's `query(Q) :- Body.`: one query per instance of `Q` the body can derive. It becomes the
/// clause `'$query'(Q) :- Body.` (checked like any clause) and a query with `rule` set, which grounding
/// answers for every derivable instance. `None`: not a query rule.
fn classify_query_rule(term: &Term, diagnostics: &mut Vec<Diagnostic>) -> Option<Vec<Item>> {
    let [head, body] = compound(term, ":-", 2)? else {
        return None;
    };
    if head.functor().is_some_and(|(name, _)| name == "evidence") {
        return Some(classify_evidence_rule(term, head, body, diagnostics));
    }
    let [written] = compound(head, "query", 1)? else {
        return None;
    };
    let (atom, negated) = match negated(written) {
        Some(inner) => (inner, true),
        None => (written, false),
    };
    let atom = callable(atom, "query", diagnostics);
    let body = classify_body(body, diagnostics);
    let (Some(atom), Some(body)) = (atom, body) else {
        return Some(Vec::new());
    };
    let clause_head = Term {
        kind: TermKind::Compound(QUERY_RULE_HEAD.to_string(), vec![written.clone()]),
        span: head.span,
    };
    Some(vec![
        Item::Clause(Clause {
            head: Head::Atom {
                prob: None,
                atom: clause_head,
            },
            body: Some(body),
            doc: None,
            span: term.span,
        }),
        Item::Query(Query {
            atom,
            negated,
            rule: true,
            span: term.span,
        }),
    ])
}

/// ProbLog's `evidence(E) :- Body.` and `evidence(E, Value) :- Body.`: every instance of `E` the body
/// derives is evidence. Like a query rule, it becomes the clause `'$evidence'(E, Value) :- Body.` (the atom
/// without its `\+`) and an evidence item with `rule` set.
fn classify_evidence_rule(
    term: &Term,
    head: &Term,
    body: &Term,
    diagnostics: &mut Vec<Diagnostic>,
) -> Vec<Item> {
    let span = term.span;
    let Some(Some(Item::Evidence(evidence))) = classify_fact_directive(head, span, diagnostics)
    else {
        return Vec::new();
    };
    let Some(body) = classify_body(body, diagnostics) else {
        return Vec::new();
    };
    let mut clause_head = evidence.rule_head();
    clause_head.span = head.span;
    vec![
        Item::Clause(Clause {
            head: Head::Atom {
                prob: None,
                atom: clause_head,
            },
            body: Some(body),
            doc: None,
            span,
        }),
        Item::Evidence(Evidence {
            rule: true,
            ..evidence
        }),
    ]
}

/// `query/1`, `evidence/1,2` and `doubt_feature/2` written as facts. `None`: not a directive.
fn classify_fact_directive(
    term: &Term,
    span: Span,
    diagnostics: &mut Vec<Diagnostic>,
) -> Option<Option<Item>> {
    let (name, arity) = term.functor()?;
    let args = term.args();
    match (name, arity) {
        ("query", 1) => {
            let (atom, negated) = match negated(&args[0]) {
                Some(inner) => (inner, true),
                None => (&args[0], false),
            };
            Some(callable(atom, "query", diagnostics).map(|atom| {
                Item::Query(Query {
                    atom,
                    negated,
                    rule: false,
                    span,
                })
            }))
        }
        // ProbLog's `evidence(\+ a)` is `evidence(a, false)`.
        ("evidence", 1) => {
            let (atom, value) = match negated(&args[0]) {
                Some(inner) => (inner, false),
                None => (&args[0], true),
            };
            Some(callable(atom, "evidence", diagnostics).map(|atom| {
                Item::Evidence(Evidence {
                    atom,
                    value,
                    rule: false,
                    span,
                })
            }))
        }
        ("evidence", 2) => {
            let value = match &args[1].kind {
                TermKind::Atom(value) if value == "true" => true,
                TermKind::Atom(value) if value == "false" => false,
                _ => {
                    diagnostics.push(
                        Diagnostic::new(
                            Code::MalformedDirective,
                            args[1].span,
                            "evidence value must be `true` or `false`",
                        )
                        .with_label("expected `true` or `false`"),
                    );
                    return Some(None);
                }
            };
            let (atom, value) = match negated(&args[0]) {
                Some(inner) => (inner, !value),
                None => (&args[0], value),
            };
            Some(callable(atom, "evidence", diagnostics).map(|atom| {
                Item::Evidence(Evidence {
                    atom,
                    value,
                    rule: false,
                    span,
                })
            }))
        }
        ("query" | "evidence", _) => {
            diagnostics.push(
                Diagnostic::new(
                    Code::MalformedDirective,
                    term.span,
                    format!("`{name}` takes an atom"),
                )
                .with_help(if name == "query" {
                    "write `query(Atom).`"
                } else {
                    "write `evidence(Atom, true).` or `evidence(Atom, false).`"
                }),
            );
            Some(None)
        }
        ("doubt_feature", 2) => Some(classify_doubt_feature(args, span, diagnostics)),
        ("doubt_feature", _) => {
            diagnostics.push(
                Diagnostic::new(
                    Code::MalformedDirective,
                    term.span,
                    "`doubt_feature` takes a name and a domain",
                )
                .with_help(
                    "write `doubt_feature(name, {a, b}).` or `doubt_feature(name, [Lo, Hi]).`",
                ),
            );
            Some(None)
        }
        _ => None,
    }
}

/// The goal under `\+ G` or `not G`.
fn negated(term: &Term) -> Option<&Term> {
    match term.functor() {
        Some(("\\+" | "not", 1)) => term.args().first(),
        _ => None,
    }
}

fn callable(term: &Term, directive: &str, diagnostics: &mut Vec<Diagnostic>) -> Option<Term> {
    if term.functor().is_some() {
        return Some(term.clone());
    }
    diagnostics.push(
        Diagnostic::new(
            Code::MalformedDirective,
            term.span,
            format!("`{directive}` needs an atom or compound term"),
        )
        .with_label("not an atom"),
    );
    None
}

fn classify_doubt_feature(
    args: &[Term],
    span: Span,
    diagnostics: &mut Vec<Diagnostic>,
) -> Option<Item> {
    let name = match &args[0].kind {
        TermKind::Atom(name) => name.clone(),
        _ => {
            diagnostics.push(
                Diagnostic::new(
                    Code::MalformedDirective,
                    args[0].span,
                    "a doubt feature name must be an atom",
                )
                .with_label("not an atom"),
            );
            return None;
        }
    };
    let domain = match &args[1].kind {
        TermKind::Set(values) => DoubtDomain::Categorical(values.clone()),
        TermKind::List(bounds, None) if bounds.len() == 2 => {
            DoubtDomain::Continuous(bounds[0].clone(), bounds[1].clone())
        }
        _ => {
            diagnostics.push(
                Diagnostic::new(
                    Code::MalformedDirective,
                    args[1].span,
                    "a doubt domain is `{a, b, ...}` or `[Lo, Hi]`",
                )
                .with_label("neither a set of values nor a range"),
            );
            return None;
        }
    };
    Some(Item::DoubtFeature(DoubtFeature {
        name,
        name_span: args[0].span,
        domain,
        span,
    }))
}

fn classify_directive(
    term: Term,
    doc: Option<String>,
    span: Span,
    diagnostics: &mut Vec<Diagnostic>,
) -> Option<Item> {
    if let Some([signature, kind]) = compound(&term, "builtin", 2) {
        let Some((name, _)) = signature.functor() else {
            diagnostics.push(
                Diagnostic::new(
                    Code::MalformedBuiltin,
                    signature.span,
                    "a builtin signature must be `name(type, ...)`",
                )
                .with_label("not a signature"),
            );
            return None;
        };
        let name = name.to_string();
        let mut params = Vec::new();
        for param in signature.args() {
            match &param.kind {
                TermKind::Atom(type_name) => params.push((type_name.clone(), param.span)),
                _ => {
                    diagnostics.push(
                        Diagnostic::new(Code::MalformedBuiltin, param.span, "a builtin parameter type must be an atom")
                            .with_help("types are `location`, `tag`, `number`, `integer`, `atom`, `list`, `term`"),
                    );
                    return None;
                }
            }
        }
        let TermKind::Atom(kind_name) = &kind.kind else {
            diagnostics.push(
                Diagnostic::new(
                    Code::MalformedBuiltin,
                    kind.span,
                    "a builtin kind must be an atom",
                )
                .with_help("kinds are `probability`, `normal`, `deterministic`"),
            );
            return None;
        };
        return Some(Item::Builtin(BuiltinDecl {
            name,
            name_span: Span {
                file: signature.span.file,
                start: signature.span.start,
                end: signature.span.start + signature.functor().map_or(0, |(n, _)| n.len() as u32),
            },
            params,
            kind: kind_name.clone(),
            kind_span: kind.span,
            doc,
            span,
        }));
    }
    if term.functor().is_none() {
        diagnostics.push(
            Diagnostic::new(
                Code::MalformedDirective,
                term.span,
                "a directive must be a goal",
            )
            .with_label("not a goal"),
        );
        return None;
    }
    Some(Item::Directive(term))
}

fn classify_head(term: &Term, diagnostics: &mut Vec<Diagnostic>) -> Option<Head> {
    if let Some([_, _]) = compound(term, ";", 2) {
        let mut alternatives = Vec::new();
        flatten(term, ";", &mut alternatives);
        let mut choices = Vec::new();
        for alternative in alternatives {
            match compound(alternative, "::", 2) {
                Some([prob, atom]) => {
                    let atom = head_atom(atom, diagnostics)?;
                    choices.push(Choice {
                        prob: prob.clone(),
                        atom,
                        span: alternative.span,
                    });
                }
                _ => {
                    diagnostics.push(
                        Diagnostic::new(
                            Code::InvalidHead,
                            alternative.span,
                            "annotated disjunction choice without a probability",
                        )
                        .with_label("expected `p :: atom`")
                        .with_help(
                            "every alternative of an annotated disjunction is written `p :: atom`",
                        ),
                    );
                    return None;
                }
            }
        }
        return Some(Head::Disjunction(choices));
    }
    if let Some([prob, atom]) = compound(term, "::", 2) {
        let atom = head_atom(atom, diagnostics)?;
        return Some(Head::Atom {
            prob: Some(prob.clone()),
            atom,
        });
    }
    if let Some([atom, dist]) = compound(term, "~", 2) {
        let atom = head_atom(atom, diagnostics)?;
        if dist.functor().is_none() {
            diagnostics.push(
                Diagnostic::new(
                    Code::InvalidHead,
                    dist.span,
                    "a distribution must be written `name(params...)`",
                )
                .with_help("e.g. `normal(0.0, 1.0)`"),
            );
            return None;
        }
        return Some(Head::Distribution {
            atom,
            dist: dist.clone(),
        });
    }
    Some(Head::Atom {
        prob: None,
        atom: head_atom(term, diagnostics)?,
    })
}

fn head_atom(term: &Term, diagnostics: &mut Vec<Diagnostic>) -> Option<Term> {
    // ProbLog's negative head `p::\\+ a :- body.`: kept as the term `\\+(a)`; the driver rewrites the
    // program once every source is merged (`compiler/src/check/negative_heads.rs`).
    if let Some(inner) = negated(term) {
        let inner = head_atom(inner, diagnostics)?;
        return Some(Term {
            kind: TermKind::Compound("\\+".to_string(), vec![inner]),
            span: term.span,
        });
    }
    let invalid = match term.functor() {
        Some((name, 2)) if is_control(name) => true,
        Some((name, 1)) if name == "\\+" || name == ":-" => true,
        Some(_) => false,
        None => true,
    };
    if invalid {
        diagnostics.push(
            Diagnostic::new(
                Code::InvalidHead,
                term.span,
                "a clause head must be an atom or a compound term",
            )
            .with_label(describe(term)),
        );
        return None;
    }
    Some(term.clone())
}

fn is_control(name: &str) -> bool {
    matches!(
        name,
        "," | ";" | "->" | "*->" | ":-" | "::" | "~" | "=" | "\\=" | "==" | "\\==" | "is"
    ) || CompareOp::parse(name).is_some()
}

fn describe(term: &Term) -> String {
    match &term.kind {
        TermKind::Var(_) => "a variable".to_string(),
        TermKind::Int(_) | TermKind::Float(_) | TermKind::BinOp(..) | TermKind::Neg(_) => {
            "a number".to_string()
        }
        TermKind::Str(_) => "a string".to_string(),
        TermKind::List(..) => "a list".to_string(),
        TermKind::Set(_) => "a set".to_string(),
        TermKind::Compound(name, _) => format!("an `{name}` expression"),
        TermKind::Atom(name) => format!("the atom `{name}`"),
    }
}

/// The operands of a chain of `op` in order, without recursion (a body may have 10^5 goals).
fn flatten<'a>(term: &'a Term, op: &str, out: &mut Vec<&'a Term>) {
    let mut stack = vec![term];
    while let Some(term) = stack.pop() {
        match compound(term, op, 2) {
            Some([lhs, rhs]) => {
                stack.push(rhs);
                stack.push(lhs);
            }
            _ => out.push(term),
        }
    }
}

pub(crate) fn classify_body(term: &Term, diagnostics: &mut Vec<Diagnostic>) -> Option<Body> {
    let span = term.span;
    let kind = match &term.kind {
        TermKind::Compound(name, args) => match (name.as_str(), args.as_slice()) {
            ("," | ";", [_, _]) => {
                let mut parts = Vec::new();
                flatten(term, name, &mut parts);
                let mut bodies = Vec::new();
                let mut ok = true;
                for part in parts {
                    match classify_body(part, diagnostics) {
                        Some(body) => bodies.push(body),
                        None => ok = false,
                    }
                }
                if !ok {
                    return None;
                }
                if name == "," {
                    BodyKind::And(bodies)
                } else {
                    BodyKind::Or(bodies)
                }
            }
            ("\\+" | "not", [inner]) => BodyKind::Not(Box::new(classify_body(inner, diagnostics)?)),
            ("is", [lhs, rhs]) => BodyKind::Is(lhs.clone(), rhs.clone()),
            ("=", [lhs, rhs]) => BodyKind::Unify(lhs.clone(), rhs.clone()),
            ("\\=", [lhs, rhs]) => BodyKind::NotUnify(lhs.clone(), rhs.clone()),
            // `A \== B` is `\+ A == B` (`==/2` is a prelude builtin).
            ("\\==", [lhs, rhs]) => BodyKind::Not(Box::new(Body {
                kind: BodyKind::Goal(Term::new(
                    TermKind::Compound("==".to_string(), vec![lhs.clone(), rhs.clone()]),
                    span,
                )),
                span,
            })),
            ("::" | "~" | ":-", [_, _]) => {
                diagnostics.push(
                    Diagnostic::new(
                        Code::InvalidGoal,
                        span,
                        format!("`{name}` cannot appear in a clause body"),
                    )
                    .with_label("not a goal")
                    .with_help("probabilities and distributions annotate clause heads"),
                );
                return None;
            }
            (op, [lhs, rhs]) if CompareOp::parse(op).is_some() => {
                let compare_op = CompareOp::parse(op)?;
                BodyKind::Compare(compare_op, lhs.clone(), rhs.clone())
            }
            _ => BodyKind::Goal(term.clone()),
        },
        TermKind::Atom(_) => BodyKind::Goal(term.clone()),
        _ => {
            diagnostics.push(
                Diagnostic::new(
                    Code::InvalidGoal,
                    span,
                    "a goal must be an atom or a compound term",
                )
                .with_label(format!("{} is not a goal", describe(term))),
            );
            return None;
        }
    };
    Some(Body { kind, span })
}
