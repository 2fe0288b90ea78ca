//! Printing the AST back to text: `program` prints canonical source (every arithmetic expression fully
//! parenthesised, so that precedence is visible and `parse(program(parse(x))) == parse(x)` up to spans), and
//! `dump` prints an indented tree, the expected output of the parser tests.

use crate::ast::{
    Body, BodyKind, BuiltinDecl, DoubtDomain, Head, Item, SourceFile, Term, TermKind,
    AGGREGATE_TERM,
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

/// Canonical text of a term.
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

/// A term as the operand of an arithmetic operator or of a scope's left side: a scope, which binds
/// more loosely than either, in parentheses (`(s1:a) - 1`, `(a:b):c`).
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
