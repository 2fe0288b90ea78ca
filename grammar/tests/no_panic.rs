//! Property tests of the parser: it never panics, its diagnostics point into the text, and the canonical
//! printer round-trips.
//!
//! Three generators feed `coco_grammar::parse`: random bytes (made text with lossy UTF-8 decoding), "token
//! soup" (random sequences of the language's symbols, keywords, names, numbers, quotes and comments, glued
//! with or without spaces, which reaches far deeper into the grammar than random bytes do), and well-formed
//! programs built from the grammar's shapes (every clause form, nested bodies, arithmetic, lists, docs).
//! For the first two the properties are: no panic, and every diagnostic span lies inside the text on
//! character boundaries. For well-formed programs: no diagnostics, and
//! `parse(print::program(parse(x))) == parse(x)` once every span is erased.

use coco_grammar::ast::{
    Body, BodyKind, BuiltinDecl, DoubtDomain, Head, Item, SourceFile, Term, TermKind,
};
use coco_grammar::{parse, print, token, Diagnostic, Span};
use proptest::prelude::*;

fn spans_are_valid(source: &str, diagnostics: &[Diagnostic]) -> Result<(), TestCaseError> {
    for diagnostic in diagnostics {
        let spans = std::iter::once(diagnostic.span)
            .chain(diagnostic.secondary.iter().map(|label| label.span));
        for span in spans {
            let (start, end) = (span.start as usize, span.end as usize);
            prop_assert!(
                start <= end && end <= source.len(),
                "span {span:?} outside 0..{}",
                source.len()
            );
            prop_assert!(
                source.is_char_boundary(start) && source.is_char_boundary(end),
                "span {span:?} splits a character"
            );
        }
    }
    Ok(())
}

fn soup_piece() -> impl Strategy<Value = String> {
    let fixed: Vec<&'static str> = token::SYMBOLS
        .iter()
        .chain(token::KEYWORDS)
        .copied()
        .collect();
    let others = [
        "X",
        "_",
        "_Y",
        "a",
        "over",
        "normal",
        "'q a'",
        "'open",
        "\"s\"",
        "\"open",
        "0",
        "42",
        "3.14",
        "1e5",
        "99999999999999999999",
        "%!",
        "% c\n",
        "/*",
        "*/",
        "\n",
        "true",
        "false",
        "é",
        "#",
    ];
    prop_oneof![
        proptest::sample::select(fixed).prop_map(str::to_string),
        proptest::sample::select(others.to_vec()).prop_map(str::to_string),
    ]
}

fn token_soup() -> impl Strategy<Value = String> {
    let glue = proptest::sample::select(vec![" ", "", "\n"]);
    proptest::collection::vec((soup_piece(), glue), 0..60).prop_map(|pieces| {
        pieces
            .into_iter()
            .map(|(piece, glue)| format!("{piece}{glue}"))
            .collect::<String>()
    })
}

// Well-formed programs.

fn name() -> impl Strategy<Value = String> {
    proptest::sample::select(vec![
        "a",
        "b",
        "over",
        "red",
        "rule_1",
        "x",
        "'New York'",
        "'it''s'",
    ])
    .prop_map(str::to_string)
}

fn variable() -> impl Strategy<Value = String> {
    proptest::sample::select(vec!["X", "Y", "Zed", "_", "_Ignored"]).prop_map(str::to_string)
}

fn number() -> impl Strategy<Value = String> {
    prop_oneof![
        (0u32..1000).prop_map(|int| int.to_string()),
        (0u32..10_000).prop_map(|hundredths| format!(
            "{}.{:02}",
            hundredths / 100,
            hundredths % 100
        )),
    ]
}

fn arithmetic() -> impl Strategy<Value = String> {
    let leaf = prop_oneof![variable(), number()];
    leaf.prop_recursive(3, 12, 2, |inner| {
        let op = proptest::sample::select(vec!["+", "-", "*", "/", "//", "mod", "**"]);
        prop_oneof![
            (inner.clone(), op, inner.clone())
                .prop_map(|(lhs, op, rhs)| format!("({lhs} {op} {rhs})")),
            inner.prop_map(|operand| format!("(-{operand})")),
        ]
    })
}

fn term() -> impl Strategy<Value = String> {
    // `'is'` only as an argument: as a functor, `'is'(A, B)` is the term `A is B`, as in Prolog.
    let leaf = prop_oneof![
        name(),
        variable(),
        number(),
        Just("\"text\"".to_string()),
        Just("'is'".to_string())
    ];
    leaf.prop_recursive(3, 16, 3, |inner| {
        prop_oneof![
            (name(), proptest::collection::vec(inner.clone(), 1..4))
                .prop_map(|(functor, args)| format!("{functor}({})", args.join(", "))),
            (
                proptest::collection::vec(inner.clone(), 0..3),
                proptest::option::of(variable())
            )
                .prop_map(|(items, tail)| match tail {
                    Some(tail) if !items.is_empty() => format!("[{} | {tail}]", items.join(", ")),
                    _ => format!("[{}]", items.join(", ")),
                }),
        ]
    })
}

fn callable() -> impl Strategy<Value = String> {
    prop_oneof![
        name(),
        (name(), proptest::collection::vec(term(), 1..4))
            .prop_map(|(functor, args)| format!("{functor}({})", args.join(", "))),
    ]
}

fn goal() -> impl Strategy<Value = String> {
    let compare = proptest::sample::select(vec!["<", ">", "=<", ">=", "=:=", "=\\="]);
    prop_oneof![
        4 => callable(),
        1 => (arithmetic(), compare, arithmetic()).prop_map(|(lhs, op, rhs)| format!("{lhs} {op} {rhs}")),
        1 => (variable(), arithmetic()).prop_map(|(lhs, rhs)| format!("{lhs} is {rhs}")),
        1 => (term(), term()).prop_map(|(lhs, rhs)| format!("{lhs} = {rhs}")),
        1 => (term(), term()).prop_map(|(lhs, rhs)| format!("{lhs} \\= {rhs}")),
    ]
}

fn body() -> impl Strategy<Value = String> {
    goal().prop_recursive(3, 12, 3, |inner| {
        prop_oneof![
            proptest::collection::vec(inner.clone(), 2..4)
                .prop_map(|parts| format!("({})", parts.join(", "))),
            proptest::collection::vec(inner.clone(), 2..4)
                .prop_map(|parts| format!("({})", parts.join("; "))),
            inner.clone().prop_map(|goal| format!("\\+ ({goal})")),
            inner.prop_map(|goal| format!("not({goal})")),
        ]
    })
}

fn probability() -> impl Strategy<Value = String> {
    prop_oneof![
        (0u32..=100).prop_map(|percent| format!("0.{percent:02}")),
        Just("P".to_string())
    ]
}

fn distribution() -> impl Strategy<Value = String> {
    prop_oneof![
        (number(), number()).prop_map(|(mu, sigma)| format!("normal({mu}, {sigma})")),
        (number(), number()).prop_map(|(low, high)| format!("uniform({low}, {high})")),
        (number(), number()).prop_map(|(a, b)| format!("beta({a}, {b})")),
        number().prop_map(|rate| format!("exponential({rate})")),
    ]
}

fn doc() -> impl Strategy<Value = String> {
    proptest::sample::select(vec!["", "%! Documented.\n", "%! Two lines\n%! of doc.\n"])
        .prop_map(str::to_string)
}

/// Nothing (a fact) or ` :- Body`.
fn neck() -> impl Strategy<Value = String> {
    proptest::option::of(body()).prop_map(|body| body.map_or(String::new(), |b| format!(" :- {b}")))
}

fn item() -> impl Strategy<Value = String> {
    prop_oneof![
        (doc(), callable(), neck()).prop_map(|(doc, head, neck)| format!("{doc}{head}{neck}.")),
        (doc(), probability(), callable(), neck())
            .prop_map(|(doc, p, head, neck)| format!("{doc}{p}::{head}{neck}.")),
        (
            proptest::collection::vec((probability(), callable()), 2..4),
            neck()
        )
            .prop_map(|(choices, neck)| {
                let heads: Vec<String> = choices
                    .iter()
                    .map(|(p, head)| format!("{p}::{head}"))
                    .collect();
                format!("{}{neck}.", heads.join("; "))
            }),
        (callable(), distribution(), neck())
            .prop_map(|(head, dist, neck)| format!("{head} ~ {dist}{neck}.")),
        callable().prop_map(|atom| format!("query({atom}).")),
        (callable(), proptest::bool::ANY)
            .prop_map(|(atom, value)| format!("evidence({atom}, {value}).")),
        callable().prop_map(|atom| format!("evidence({atom}).")),
        proptest::collection::vec(name(), 1..4)
            .prop_map(|values| format!("doubt_feature(controller, {{{}}}).", values.join(", "))),
        (number(), number())
            .prop_map(|(low, high)| format!("doubt_feature(velocity, [{low}, {high}]).")),
        (
            doc(),
            proptest::collection::vec(
                proptest::sample::select(vec!["location", "tag", "number"]),
                1..3
            )
        )
            .prop_map(|(doc, params)| format!(
                "{doc}:- builtin(over({}), probability).",
                params.join(", ")
            )),
    ]
}

fn program() -> impl Strategy<Value = String> {
    proptest::collection::vec(item(), 0..8).prop_map(|items| items.join("\n") + "\n")
}

// Erasing spans, so that two parses of different texts compare equal when their trees are.

fn erase_file(file: &mut SourceFile) {
    for item in &mut file.items {
        match item {
            Item::Clause(clause) => {
                clause.span = Span::default();
                erase_head(&mut clause.head);
                if let Some(body) = &mut clause.body {
                    erase_body(body);
                }
            }
            Item::Query(query) => {
                query.span = Span::default();
                erase_term(&mut query.atom);
            }
            Item::Evidence(evidence) => {
                evidence.span = Span::default();
                erase_term(&mut evidence.atom);
            }
            Item::DoubtFeature(feature) => {
                feature.span = Span::default();
                feature.name_span = Span::default();
                match &mut feature.domain {
                    DoubtDomain::Categorical(values) => values.iter_mut().for_each(erase_term),
                    DoubtDomain::Continuous(low, high) => {
                        erase_term(low);
                        erase_term(high);
                    }
                }
            }
            Item::Builtin(builtin) => erase_builtin(builtin),
            Item::Directive(term) => erase_term(term),
        }
    }
}

fn erase_builtin(builtin: &mut BuiltinDecl) {
    builtin.span = Span::default();
    builtin.name_span = Span::default();
    builtin.kind_span = Span::default();
    builtin
        .params
        .iter_mut()
        .for_each(|(_, span)| *span = Span::default());
}

fn erase_head(head: &mut Head) {
    match head {
        Head::Atom { prob, atom } => {
            if let Some(prob) = prob {
                erase_term(prob);
            }
            erase_term(atom);
        }
        Head::Disjunction(choices) => {
            for choice in choices {
                choice.span = Span::default();
                erase_term(&mut choice.prob);
                erase_term(&mut choice.atom);
            }
        }
        Head::Distribution { atom, dist } => {
            erase_term(atom);
            erase_term(dist);
        }
    }
}

fn erase_body(body: &mut Body) {
    body.span = Span::default();
    match &mut body.kind {
        BodyKind::Goal(term) => erase_term(term),
        BodyKind::Not(inner) => erase_body(inner),
        BodyKind::And(parts) | BodyKind::Or(parts) => parts.iter_mut().for_each(erase_body),
        BodyKind::Compare(_, lhs, rhs)
        | BodyKind::Is(lhs, rhs)
        | BodyKind::Unify(lhs, rhs)
        | BodyKind::NotUnify(lhs, rhs) => {
            erase_term(lhs);
            erase_term(rhs);
        }
    }
}

fn erase_term(term: &mut Term) {
    term.span = Span::default();
    match &mut term.kind {
        TermKind::Var(_)
        | TermKind::Atom(_)
        | TermKind::Int(_)
        | TermKind::Float(_)
        | TermKind::Str(_) => {}
        TermKind::Compound(_, args) | TermKind::Set(args) => args.iter_mut().for_each(erase_term),
        TermKind::List(items, tail) => {
            items.iter_mut().for_each(erase_term);
            if let Some(tail) = tail {
                erase_term(tail);
            }
        }
        TermKind::BinOp(_, lhs, rhs) => {
            erase_term(lhs);
            erase_term(rhs);
        }
        TermKind::Neg(inner) => erase_term(inner),
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 512, ..ProptestConfig::default() })]

    #[test]
    fn random_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..400)) {
        let source = String::from_utf8_lossy(&bytes);
        let (_, diagnostics) = parse(coco_grammar::FileId::default(), &source);
        spans_are_valid(&source, &diagnostics)?;
    }

    #[test]
    fn token_soup_never_panics(source in token_soup()) {
        let (_, diagnostics) = parse(coco_grammar::FileId::default(), &source);
        spans_are_valid(&source, &diagnostics)?;
    }

    #[test]
    fn well_formed_programs_parse_and_round_trip(source in program()) {
        let (mut file, diagnostics) = parse(coco_grammar::FileId::default(), &source);
        prop_assert!(diagnostics.is_empty(), "diagnostics for a well-formed program:\n{source}\n{diagnostics:#?}");
        let printed = print::program(&file);
        let (mut reparsed, diagnostics) = parse(coco_grammar::FileId::default(), &printed);
        prop_assert!(diagnostics.is_empty(), "the printed program does not parse:\n{printed}\n{diagnostics:#?}");
        erase_file(&mut file);
        erase_file(&mut reparsed);
        prop_assert_eq!(file, reparsed, "source:\n{}\nprinted:\n{}", source, printed);
    }
}
