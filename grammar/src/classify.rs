//! Classification of parsed clause terms into items: which term is a rule, a probabilistic fact, an
//! annotated disjunction, a distributional clause or a directive, and how a body term becomes goals.
//!
//! The grammar parses every clause as one Prolog operator term (`:-(Head, Body)`, `::(P, A)`, `;(A, B)` ...).
//! Here those shapes become the AST's items. This is still syntax: a shape that cannot be a clause (a number as
//! head, a variable as goal, `::` inside a body) is a diagnostic, and the item is dropped.

use crate::ast::{
    Body, BodyKind, BuiltinDecl, Choice, Clause, CompareOp, DoubtDomain, DoubtFeature, Evidence,
    Head, Item, Query, SourceFile, Term, TermKind, QUERY_RULE_HEAD,
};
use crate::codes::Code;
use crate::diagnostic::Diagnostic;
use crate::parser::DocComment;
use crate::span::Span;

pub(crate) fn classify(
    terms: Vec<Term>,
    doc_comments: &[DocComment],
    diagnostics: &mut Vec<Diagnostic>,
) -> SourceFile {
    let mut items = Vec::new();
    let mut previous_end = 0u32;
    for term in terms {
        let doc = doc_before(doc_comments, previous_end, term.span.start);
        previous_end = term.span.end;
        if let Some(query_rule) = classify_query_rule(&term, diagnostics) {
            items.extend(query_rule);
        } else if let Some(item) = classify_clause(term, doc, diagnostics) {
            items.push(item);
        }
    }
    SourceFile {
        items,
        unparsed_names: Default::default(),
    }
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
    term: Term,
    doc: Option<String>,
    diagnostics: &mut Vec<Diagnostic>,
) -> Option<Item> {
    let span = term.span;
    if let Some([directive]) = compound(&term, ":-", 1) {
        return classify_directive(directive.clone(), doc, span, diagnostics);
    }
    let (head_term, body) = match term.kind {
        TermKind::Compound(ref functor, ref args) if functor == ":-" && args.len() == 2 => {
            let body = classify_body(&args[1], diagnostics)?;
            (args[0].clone(), Some(body))
        }
        _ => (term, None),
    };
    if body.is_none() {
        if let Some(item) = classify_fact_directive(&head_term, span, diagnostics) {
            return item;
        }
    } else if let Some((name @ "evidence", _)) = head_term.functor() {
        // ProbLog's `evidence(a) :- b.`: not supported yet (`query` rules are, above).
        diagnostics.push(
            Diagnostic::new(
                Code::Unsupported,
                head_term.span,
                format!("`{name}` with a body is not supported"),
            )
            .with_label(format!("a `{name}` directive given by a rule"))
            .with_help(format!(
                "define the atoms with a rule and give `{name}` a non-ground atom: `{name}(p(_)).`"
            )),
        );
        return None;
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

/// ProbLog's `query(Q) :- Body.`: one query per instance of `Q` the body can derive. It becomes the
/// clause `'$query'(Q) :- Body.` (checked like any clause) and a query with `rule` set, which grounding
/// answers for every derivable instance. `None`: not a query rule.
fn classify_query_rule(term: &Term, diagnostics: &mut Vec<Diagnostic>) -> Option<Vec<Item>> {
    let [head, body] = compound(term, ":-", 2)? else {
        return None;
    };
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
            Some(
                callable(atom, "evidence", diagnostics)
                    .map(|atom| Item::Evidence(Evidence { atom, value, span })),
            )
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
            Some(
                callable(atom, "evidence", diagnostics)
                    .map(|atom| Item::Evidence(Evidence { atom, value, span })),
            )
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
