//! Printing the AST back to text: `program` prints canonical source (every arithmetic expression fully
//! parenthesised, so that precedence is visible and `parse(program(parse(x))) == parse(x)` up to spans), and
//! `dump` prints an indented tree, the expected output of the parser tests.

use crate::ast::{
    Body, BodyKind, BuiltinDecl, Clause, DoubtDomain, Head, Item, SourceFile, Term, TermKind,
    AGGREGATE_TERM, EVIDENCE_RULE_HEAD, QUERY_RULE_HEAD,
};
use std::fmt::Write;

/// Canonical source text of a file: one item per line.
pub fn program(file: &SourceFile) -> String {
    let mut out = String::new();
    for item in &file.items {
        out.push_str(&item_text(item));
        out.push('\n');
    }
    out
}

/// Canonical source text of one item, ending with `.` (and preceded by its doc comment lines).
pub fn item_text(item: &Item) -> String {
    let mut out = String::new();
    match item {
        Item::Clause(clause) => {
            write_doc(&mut out, clause.doc.as_deref());
            out.push_str(&head_text(&clause.head));
            if let Some(body) = &clause.body {
                out.push_str(" :- ");
                out.push_str(&body_text(body));
            }
        }
        Item::Query(query) => out.push_str(&format!("query({})", term(&query.written()))),
        Item::Evidence(evidence) => out.push_str(&format!(
            "evidence({}, {})",
            term(&evidence.atom),
            evidence.value
        )),
        Item::DoubtFeature(feature) => out.push_str(&format!(
            "doubt_feature({}, {})",
            atom_text(&feature.name),
            domain_text(&feature.domain)
        )),
        Item::Builtin(builtin) => {
            write_doc(&mut out, builtin.doc.as_deref());
            out.push_str(&builtin_text(builtin));
        }
        Item::Directive(directive) => out.push_str(&format!(":- {}", term(directive))),
    }
    out.push('.');
    out
}

/// An item as its author wrote it, for people (the REPL's `:list`, `coco explain`): a clause with the
/// classifier's rewrites undone ([`clause_as_written`]), after its doc comment lines. `None` for the
/// query or evidence a rule gives (`query(Q) :- Body.`), which its clause shows already.
pub fn item_as_written(item: &Item) -> Option<String> {
    match item {
        Item::Query(query) if query.rule => None,
        Item::Evidence(evidence) if evidence.rule => None,
        Item::Clause(clause) => {
            let mut out = String::new();
            write_doc(&mut out, clause.doc.as_deref());
            out.push_str(&clause_as_written(clause));
            Some(out)
        }
        _ => Some(item_text(item)),
    }
}

/// A clause as written, ending with `.` (without its doc comment): a query rule as `query(Q) :- Body.`
/// rather than the `'$query'(Q) :- Body.` it becomes, an evidence rule as `evidence(E, Value) :- Body.`,
/// and an aggregate head as `p(G, sum<V>) :- Body.` rather than its call of `aggregate/5`. Reading the
/// text back gives the same clause.
pub fn clause_as_written(clause: &Clause) -> String {
    let (head, body) = match aggregate_as_written(clause) {
        Some((head, body)) => (head, Some(body)),
        None => (
            rule_head_as_written(&clause.head),
            clause.body.as_ref().map(body_text),
        ),
    };
    match body {
        Some(body) => format!("{head} :- {body}."),
        None => format!("{head}."),
    }
}

/// `query(Q)` for the head `'$query'(Q)`, `evidence(E)` for `'$evidence'(E, true)` (`evidence(E, V)` for
/// another value), else the head.
fn rule_head_as_written(head: &Head) -> String {
    if let Head::Atom { prob: None, atom } = head {
        if let TermKind::Compound(name, args) = &atom.kind {
            match args.as_slice() {
                [written] if name == QUERY_RULE_HEAD => return format!("query({})", term(written)),
                [atom, value] if name == EVIDENCE_RULE_HEAD => {
                    return match &value.kind {
                        TermKind::Atom(value) if value == "true" => {
                            format!("evidence({})", term(atom))
                        }
                        _ => format!("evidence({}, {})", term(atom), term(value)),
                    };
                }
                _ => {}
            }
        }
    }
    head_text(head)
}

/// The head `p(G1, ..., Gn, F<V>)` and the body of a clause `p(G1, ..., Gn, R) :- aggregate(F, V,
/// [G1, ..., Gn], Body, ([G1, ..., Gn], R)).`, the rewrite of an aggregate head (`classify.rs`).
fn aggregate_as_written(clause: &Clause) -> Option<(String, String)> {
    let Head::Atom { prob, atom } = &clause.head else {
        return None;
    };
    let BodyKind::Goal(call) = &clause.body.as_ref()?.kind else {
        return None;
    };
    let TermKind::Compound(name, call_args) = &call.kind else {
        return None;
    };
    let [function, var, group, body, pair] = call_args.as_slice() else {
        return None;
    };
    let TermKind::Compound(head_name, head_args) = &atom.kind else {
        return None;
    };
    let (result, groups) = head_args.split_last()?;
    let same = |a: &Term, b: &Term| term(a) == term(b);
    let rewritten = name == "aggregate"
        && matches!(&result.kind, TermKind::Var(_))
        && matches!(&group.kind, TermKind::List(items, None)
            if items.len() == groups.len() && items.iter().zip(groups).all(|(a, b)| same(a, b)))
        && matches!(&pair.kind, TermKind::Compound(comma, parts)
            if comma == "," && parts.len() == 2 && same(&parts[0], group) && same(&parts[1], result));
    if !rewritten {
        return None;
    }
    let mut args: Vec<String> = groups.iter().map(term).collect();
    args.push(format!("{}<{}>", term(function), term(var)));
    let written = format!("{}({})", atom_text(head_name), args.join(", "));
    let head = match prob {
        Some(prob) => format!("{} :: {written}", term(prob)),
        None => written,
    };
    Some((head, goal_term_text(body)))
}

/// A goal given as a term (the body inside `aggregate/5`, `findall/3`, ...) as a clause body is
/// written: `a, b, X > 1` rather than the term's `(a, b, (X > 1))`.
pub fn goal_term_text(goal: &Term) -> String {
    chain_parts(goal, ",").join(", ")
}

/// The operands of a chain `a, b, c` (or `a; b; c` for `link` `;`), each as [`goal_part_text`], in one
/// loop: a body given as a term may be 10^5 goals long.
fn chain_parts(chain: &Term, link: &str) -> Vec<String> {
    let mut parts = Vec::new();
    let mut rest = chain;
    while let TermKind::Compound(name, args) = &rest.kind {
        match args.as_slice() {
            [left, right] if name == link => {
                parts.push(goal_part_text(left));
                rest = right;
            }
            _ => break,
        }
    }
    parts.push(goal_part_text(rest));
    parts
}

/// One conjunct or disjunct: an operator binding tighter than `,` without the parentheses [`term`] puts
/// around it.
fn goal_part_text(goal: &Term) -> String {
    let text = term(goal);
    match &goal.kind {
        TermKind::Compound(name, args)
            if !matches!(name.as_str(), "," | ";" | "->" | "*->" | ":-" | "::" | "~")
                && operator_arity(name, args.len()) =>
        {
            text[1..text.len() - 1].to_string()
        }
        _ => text,
    }
}

/// The binary operators the parser reads into compounds (`X < 1` is `'<'(X, 1)`): `term` prints them
/// infix. The arithmetic ones with an [`crate::ast::ArithOp`] are `BinOp`s, not compounds.
const INFIX_OPERATORS: &[&str] = &[
    ":-", ";", "->", "*->", ",", "=", "\\=", "==", "\\==", "<", ">", "=<", ">=", "=:=", "=\\=",
    "is", "::", "~", "=..", "@<", "@>", "@=<", "@>=", "xor", "/\\", "\\/", "rem", "div", "<<",
    ">>",
];

/// The prefix operators the parser reads into compounds (`\+ a` is `'\+'(a)`).
const PREFIX_OPERATORS: &[&str] = &[":-", "\\+", "not", "\\", "+"];

/// True when `name/arity` is an operator [`term`] prints as one (in parentheses).
fn operator_arity(name: &str, arity: usize) -> bool {
    match arity {
        2 => INFIX_OPERATORS.contains(&name),
        1 => PREFIX_OPERATORS.contains(&name),
        _ => false,
    }
}

fn write_doc(out: &mut String, doc: Option<&str>) {
    if let Some(doc) = doc {
        for line in doc.lines() {
            let _ = writeln!(out, "%! {line}");
        }
    }
}

fn builtin_text(builtin: &BuiltinDecl) -> String {
    let params: Vec<&str> = builtin
        .params
        .iter()
        .map(|(name, _)| name.as_str())
        .collect();
    let signature = if params.is_empty() {
        atom_text(&builtin.name)
    } else {
        format!("{}({})", atom_text(&builtin.name), params.join(", "))
    };
    format!(":- builtin({signature}, {})", atom_text(&builtin.kind))
}

fn domain_text(domain: &DoubtDomain) -> String {
    match domain {
        DoubtDomain::Categorical(values) => format!("{{{}}}", terms(values)),
        DoubtDomain::Continuous(lo, hi) => format!("[{}, {}]", term(lo), term(hi)),
    }
}

pub fn head_text(head: &Head) -> String {
    match head {
        Head::Atom {
            prob: Some(prob),
            atom,
        } => format!("{} :: {}", term(prob), term(atom)),
        Head::Atom { prob: None, atom } => term(atom),
        Head::Disjunction(choices) => choices
            .iter()
            .map(|choice| format!("{} :: {}", term(&choice.prob), term(&choice.atom)))
            .collect::<Vec<_>>()
            .join("; "),
        Head::Distribution { atom, dist } => format!("{} ~ {}", term(atom), term(dist)),
    }
}

pub fn body_text(body: &Body) -> String {
    match &body.kind {
        BodyKind::Goal(goal) => term(goal),
        BodyKind::Not(inner) => format!("\\+ {}", grouped_body(inner)),
        BodyKind::And(parts) => parts
            .iter()
            .map(grouped_body)
            .collect::<Vec<_>>()
            .join(", "),
        BodyKind::Or(parts) => format!(
            "({})",
            parts
                .iter()
                .map(grouped_body)
                .collect::<Vec<_>>()
                .join("; ")
        ),
        BodyKind::Compare(op, lhs, rhs) => format!("{} {} {}", term(lhs), op.as_str(), term(rhs)),
        BodyKind::Is(lhs, rhs) => format!("{} is {}", term(lhs), term(rhs)),
        BodyKind::Unify(lhs, rhs) => format!("{} = {}", term(lhs), term(rhs)),
        BodyKind::NotUnify(lhs, rhs) => format!("{} \\= {}", term(lhs), term(rhs)),
    }
}

/// A body that is safe as one operand of `,`, `;` or `\+`.
fn grouped_body(body: &Body) -> String {
    match &body.kind {
        BodyKind::And(_) => format!("({})", body_text(body)),
        _ => body_text(body),
    }
}

fn terms(items: &[Term]) -> String {
    items.iter().map(term).collect::<Vec<_>>().join(", ")
}

/// Canonical text of a term. A compound of an operator the parser reads (`X < 1`, `(a, b)`, `\+ a`) is
/// written with it, in parentheses, so that it reads back as the same term.
pub fn term(t: &Term) -> String {
    match &t.kind {
        TermKind::Var(name) => name.clone(),
        TermKind::Atom(name) => atom_text(name),
        TermKind::Int(value) => value.to_string(),
        TermKind::Float(value) => float_text(*value),
        TermKind::Str(text) => format!("\"{}\"", escape(text, '"')),
        TermKind::Compound(name, args) => match args.as_slice() {
            [function, var] if name == AGGREGATE_TERM => {
                format!("{}<{}>", term(function), term(var))
            }
            // ProbLog's scope `s1:a` (`:` is xfy 600): a scope on the left is parenthesised.
            [scope, goal] if name == ":" => format!("{}:{}", operand(scope), term(goal)),
            [_, _] if name == "," => format!("({})", chain_parts(t, name).join(", ")),
            [_, _] if name == ";" => format!("({})", chain_parts(t, name).join("; ")),
            [lhs, rhs] if operator_arity(name, 2) => {
                format!("({} {name} {})", operand(lhs), operand(rhs))
            }
            [inner] if operator_arity(name, 1) => format!("({name} {})", operand(inner)),
            _ => format!("{}({})", atom_text(name), terms(args)),
        },
        TermKind::List(items, None) => format!("[{}]", terms(items)),
        TermKind::List(items, Some(tail)) => format!("[{} | {}]", terms(items), term(tail)),
        TermKind::Set(items) => format!("{{{}}}", terms(items)),
        TermKind::BinOp(op, lhs, rhs) => {
            format!("({} {} {})", operand(lhs), op.as_str(), operand(rhs))
        }
        TermKind::Neg(inner) => format!("(- {})", operand(inner)),
    }
}

/// A term as the operand of an operator or of a scope's left side: a scope, which binds more loosely
/// than the arithmetic operators, in parentheses (`(s1:a) - 1`, `(a:b):c`, `((s:a) xor b)`).
fn operand(t: &Term) -> String {
    match &t.kind {
        TermKind::Compound(name, args) if name == ":" && args.len() == 2 => {
            format!("({})", term(t))
        }
        _ => term(t),
    }
}

/// Shortest text that reads back as the same float.
pub fn float_text(value: f64) -> String {
    let text = format!("{value:?}");
    if text.contains('.') || text.contains('e') || !value.is_finite() {
        text
    } else {
        format!("{text}.0")
    }
}

/// An atom as written: bare when it lexes as a name, quoted otherwise.
pub fn atom_text(name: &str) -> String {
    let mut chars = name.chars();
    let bare = matches!(chars.next(), Some('a'..='z'))
        && chars.all(|c| c.is_ascii_alphanumeric() || c == '_')
        && !matches!(name, "is" | "mod" | "rem" | "div" | "xor" | "not");
    if bare || name == "!" {
        name.to_string()
    } else {
        format!("'{}'", escape(name, '\''))
    }
}

fn escape(text: &str, quote: char) -> String {
    let mut out = String::new();
    for ch in text.chars() {
        match ch {
            '\\' => out.push_str("\\\\"),
            '\n' => out.push_str("\\n"),
            '\t' => out.push_str("\\t"),
            c if c == quote => {
                out.push('\\');
                out.push(c);
            }
            c => out.push(c),
        }
    }
    out
}

/// An indented tree of the file, one node per line: the parser tests' expected output.
pub fn dump(file: &SourceFile) -> String {
    let mut out = String::new();
    for item in &file.items {
        let span = item.span();
        match item {
            Item::Clause(clause) => {
                let kind = match (&clause.head, clause.body.is_some()) {
                    (Head::Atom { prob: None, .. }, false) => "fact",
                    (Head::Atom { prob: None, .. }, true) => "rule",
                    (Head::Atom { prob: Some(_), .. }, _) => "probabilistic",
                    (Head::Disjunction(_), _) => "disjunction",
                    (Head::Distribution { .. }, _) => "distributional",
                };
                let _ = writeln!(out, "{kind} @{}..{}", span.start, span.end);
                if let Some(doc) = &clause.doc {
                    let _ = writeln!(out, "  doc {doc:?}");
                }
                match &clause.head {
                    Head::Atom { prob, atom } => {
                        if let Some(prob) = prob {
                            let _ = writeln!(out, "  prob {}", term(prob));
                        }
                        let _ = writeln!(out, "  head {}", term(atom));
                    }
                    Head::Disjunction(choices) => {
                        for choice in choices {
                            let _ = writeln!(
                                out,
                                "  choice {} :: {}",
                                term(&choice.prob),
                                term(&choice.atom)
                            );
                        }
                    }
                    Head::Distribution { atom, dist } => {
                        let _ = writeln!(out, "  head {}", term(atom));
                        let _ = writeln!(out, "  dist {}", term(dist));
                    }
                }
                if let Some(body) = &clause.body {
                    dump_body(&mut out, body, 1);
                }
            }
            other => {
                let _ = writeln!(out, "{} @{}..{}", item_text(other), span.start, span.end);
            }
        }
    }
    out
}

fn dump_body(out: &mut String, body: &Body, depth: usize) {
    let indent = "  ".repeat(depth);
    match &body.kind {
        BodyKind::And(parts) | BodyKind::Or(parts) => {
            let name = if matches!(body.kind, BodyKind::And(_)) {
                "and"
            } else {
                "or"
            };
            let _ = writeln!(out, "{indent}{name}");
            for part in parts {
                dump_body(out, part, depth + 1);
            }
        }
        BodyKind::Not(inner) => {
            let _ = writeln!(out, "{indent}not");
            dump_body(out, inner, depth + 1);
        }
        BodyKind::Goal(goal) => {
            let _ = writeln!(out, "{indent}goal {}", term(goal));
        }
        BodyKind::Compare(op, lhs, rhs) => {
            let _ = writeln!(
                out,
                "{indent}compare {} {} {}",
                term(lhs),
                op.as_str(),
                term(rhs)
            );
        }
        BodyKind::Is(lhs, rhs) => {
            let _ = writeln!(out, "{indent}is {} {}", term(lhs), term(rhs));
        }
        BodyKind::Unify(lhs, rhs) => {
            let _ = writeln!(out, "{indent}unify {} {}", term(lhs), term(rhs));
        }
        BodyKind::NotUnify(lhs, rhs) => {
            let _ = writeln!(out, "{indent}not_unify {} {}", term(lhs), term(rhs));
        }
    }
}
