//! Name resolution: every call must name a predicate that a clause or a builtin defines, with an arity it
//! has, and no clause may redefine a builtin.
//!
//! The symbol table already holds the uses nothing defines. For each, in order: a Prolog construct outside
//! the ProbLog fragment (`bagof/3`, cut, `assert`, ...) is E0103; a name defined with other arities is
//! E0102; anything else is E0101, with a "did you mean" from the edit distance to every known predicate.
//! Variables called as goals and directives other than `use_module` are outside the fragment too.

use super::symbols::{head_atoms, name_span, suggest, PredicateKey, Symbols};
use coco_grammar::{ast, Code, Diagnostic};

/// Prolog builtins and control constructs that CoCo does not support, whatever their arity, with the label.
const UNSUPPORTED: &[(&str, &str)] = &[
    (
        "bagof",
        "all-solutions predicates are outside the supported fragment",
    ),
    (
        "setof",
        "all-solutions predicates are outside the supported fragment",
    ),
    (
        "aggregate",
        "all-solutions predicates are outside the supported fragment",
    ),
    (
        "assert",
        "changing the program while it runs is outside the supported fragment",
    ),
    (
        "asserta",
        "changing the program while it runs is outside the supported fragment",
    ),
    (
        "assertz",
        "changing the program while it runs is outside the supported fragment",
    ),
    (
        "retract",
        "changing the program while it runs is outside the supported fragment",
    ),
    (
        "retractall",
        "changing the program while it runs is outside the supported fragment",
    ),
    (
        "abolish",
        "changing the program while it runs is outside the supported fragment",
    ),
    ("ignore", "meta-calls are outside the supported fragment"),
    ("apply", "meta-calls are outside the supported fragment"),
    ("!", "the cut is outside the supported fragment"),
    ("->", "if-then-else is outside the supported fragment"),
    ("*->", "soft cut is outside the supported fragment"),
    ("catch", "exceptions are outside the supported fragment"),
    ("throw", "exceptions are outside the supported fragment"),
    (
        "nb_setval",
        "global variables are outside the supported fragment",
    ),
    (
        "nb_getval",
        "global variables are outside the supported fragment",
    ),
    (
        "b_setval",
        "global variables are outside the supported fragment",
    ),
    (
        "b_getval",
        "global variables are outside the supported fragment",
    ),
    (
        "write",
        "input and output is outside the supported fragment",
    ),
    (
        "writeln",
        "input and output is outside the supported fragment",
    ),
    (
        "print",
        "input and output is outside the supported fragment",
    ),
    (
        "format",
        "input and output is outside the supported fragment",
    ),
    ("nl", "input and output is outside the supported fragment"),
    ("read", "input and output is outside the supported fragment"),
];

const FRAGMENT_NOTE: &str =
    "CoCo supports the ProbLog fragment: facts, rules, annotated disjunctions, negation as failure, arithmetic";

pub(crate) fn check(file: &ast::SourceFile, symbols: &Symbols, diagnostics: &mut Vec<Diagnostic>) {
    for item in &file.items {
        match item {
            ast::Item::Clause(clause) => {
                check_heads(clause, symbols, diagnostics);
                if let Some(body) = &clause.body {
                    check_variable_goals(body, diagnostics);
                }
            }
            ast::Item::Directive(term) => check_directive(term, diagnostics),
            _ => {}
        }
    }
    // The "did you mean" is an edit distance to every known predicate, so it is computed only for the
    // calls that can be shown: the driver shows the first MAX_DIAGNOSTICS_PER_SOURCE diagnostics of a
    // source by position, and a call with that many unresolved calls before it in its source is never
    // among them (a 1 MB line of 120,000 unknown goals spent most of its 2-6 s here).
    // A clause the parser skipped may define a name: after a syntax error, say nothing rather than guess.
    let mut reported: Vec<&(PredicateKey, super::symbols::Use)> = symbols
        .unresolved
        .iter()
        .filter(|(key, _)| !file.unparsed_names.contains(&key.name))
        .collect();
    reported.sort_by_key(|(_, used)| (used.span.file, used.span.start, used.span.end));
    let mut per_source: Option<(coco_grammar::FileId, usize)> = None;
    for (key, used) in reported {
        let count = match per_source {
            Some((current, count)) if current == used.span.file => count + 1,
            _ => 1,
        };
        per_source = Some((used.span.file, count));
        let shown = count <= crate::driver::MAX_DIAGNOSTICS_PER_SOURCE;
        diagnostics.push(unresolved(key, used.span, symbols, shown));
    }
}

fn check_heads(clause: &ast::Clause, symbols: &Symbols, diagnostics: &mut Vec<Diagnostic>) {
    for atom in head_atoms(clause) {
        let Some(key) = PredicateKey::of(atom) else {
            continue;
        };
        let Some(builtin) = symbols.builtins.get(&key) else {
            continue;
        };
        // A program may define a spatial relation itself (the paper's example facts `0.2::over(x, red).`):
        // its own clauses then replace the map's values. Only the logical builtins are reserved.
        if builtin.builtin.kind != crate::stdlib::BuiltinKind::Deterministic {
            continue;
        }
        let place = if builtin.builtin.file.is_empty() {
            "this file"
        } else {
            builtin.builtin.file.as_str()
        };
        let mut diagnostic = Diagnostic::new(
            Code::BuiltinRedefined,
            name_span(atom),
            format!("`{key}` is a builtin"),
        )
        .with_label("a clause cannot define a builtin")
        .with_note(format!(
            "`{}` is declared as a {} builtin in {place}",
            builtin.builtin.signature(),
            builtin.builtin.kind.as_str()
        ));
        diagnostic = diagnostic.with_help(format!(
            "rename the predicate, or remove this clause and use `{key}`"
        ));
        diagnostics.push(diagnostic);
    }
}

fn check_variable_goals(body: &ast::Body, diagnostics: &mut Vec<Diagnostic>) {
    super::symbols::for_each_leaf(body, false, &mut |leaf, _| {
        if let ast::BodyKind::Goal(term) = &leaf.kind {
            if let ast::TermKind::Var(name) = &term.kind {
                diagnostics.push(
                    Diagnostic::new(
                        Code::Unsupported,
                        term.span,
                        format!("variable `{name}` called as a goal"),
                    )
                    .with_label("meta-calls are not supported")
                    .with_note(FRAGMENT_NOTE),
                );
            }
        }
    });
}

/// ProbLog's libraries that CoCo provides: `lists` and `apply` as clauses (`stdlib/lists.pl`), the
/// all-solutions builtins of `aggregate` and `collect`.
/// `db` is there for `csv_load/2` (its `sqlite_load/1` is refused by name).
/// `scope` and `cut` are clauses a program gets by loading them (`stdlib/scope.pl`, `stdlib/cut.pl`).
const PROVIDED_LIBRARIES: &[&str] = &[
    "lists",
    "apply",
    "aggregate",
    "collect",
    "db",
    "scope",
    "cut",
];

fn check_directive(term: &ast::Term, diagnostics: &mut Vec<Diagnostic>) {
    if let (Some(("use_module", 1)), [module]) = (term.functor(), term.args()) {
        check_use_module(module, diagnostics);
        return;
    }
    // `:- consult(File).` and `:- csv_load(File, Predicate).`: the driver checks them (`load.rs`).
    if matches!(term.functor(), Some(("consult", 1)) | Some(("csv_load", 2))) {
        return;
    }
    // `:- unknown(fail).`: calls of undefined predicates fail (the driver turns E0101 into W0414).
    if let (Some(("unknown", 1)), [mode]) = (term.functor(), term.args()) {
        if matches!(&mode.kind, ast::TermKind::Atom(m) if m == "fail" || m == "error") {
            return;
        }
    }
    let shown = PredicateKey::of(term).map_or_else(
        || "directive".to_string(),
        |key| format!("directive `{key}`"),
    );
    diagnostics.push(
        Diagnostic::new(
            Code::Unsupported,
            name_span(term),
            format!("unsupported {shown}"),
        )
        .with_label("not a `query`, `evidence` or `doubt_feature` directive")
        .with_note(FRAGMENT_NOTE),
    );
}

/// `:- use_module(library(lists)).` is harmless; a Python module (ProbLog's `extern` predicates) or a
/// library that needs Python (`db` for `sqlite_load`, `string`, ...) is refused here, naming it.
fn check_use_module(module: &ast::Term, diagnostics: &mut Vec<Diagnostic>) {
    let (name, in_library) = match (&module.kind, module.functor()) {
        (_, Some(("library", 1))) => match &module.args()[0].kind {
            ast::TermKind::Atom(name) => (name.clone(), true),
            _ => return,
        },
        (ast::TermKind::Atom(name), _) => (name.clone(), false),
        _ => return,
    };
    if in_library && PROVIDED_LIBRARIES.contains(&name.as_str()) {
        return;
    }
    let (message, label) = if name.ends_with(".py") {
        (
            format!("Python module `{name}`: ProbLog's `extern` predicates are not supported"),
            "predicates written in Python",
        )
    } else if in_library {
        (
            format!("`library({name})` is not provided"),
            "CoCo provides library(lists), library(apply), library(aggregate), library(collect), library(scope), library(cut) and library(db) for csv_load/2",
        )
    } else {
        (
            format!("loading module `{name}` is not supported"),
            "a module file",
        )
    };
    diagnostics.push(
        Diagnostic::new(Code::Unsupported, module.span, message)
            .with_label(label)
            .with_note(FRAGMENT_NOTE),
    );
}

/// The help for a call of what a ProbLog library defines, which a program gets only by loading it.
fn library_help(key: &PredicateKey) -> Option<&'static str> {
    match (key.name.as_str(), key.arity) {
        ("cut", 1 | 2) => Some("`cut/1` and `cut/2` are ProbLog's library(cut): load it with `:- use_module(library(cut)).`"),
        (":", 2) => Some("a scope `S:G` calls `':'/2`: write clauses for the scope (`s1:a.`), or load library(scope) to see the global predicates in every scope (`:- use_module(library(scope)).`)"),
        _ => None,
    }
}

/// The diagnostic of an unresolved call; `suggest_name` computes its "did you mean".
fn unresolved(
    key: &PredicateKey,
    span: coco_grammar::Span,
    symbols: &Symbols,
    suggest_name: bool,
) -> Diagnostic {
    if let Some((_, what)) = UNSUPPORTED.iter().find(|(name, _)| *name == key.name) {
        return Diagnostic::new(Code::Unsupported, span, format!("`{key}` is not supported"))
            .with_label(*what)
            .with_note(FRAGMENT_NOTE);
    }
    let arities: Vec<usize> = symbols
        .known_keys()
        .filter(|known| known.name == key.name)
        .map(|known| known.arity)
        .collect();
    if !arities.is_empty() {
        let listed: Vec<String> = arities
            .iter()
            .map(|arity| format!("`{}/{arity}`", key.name))
            .collect();
        let arguments = if key.arity == 1 {
            "argument"
        } else {
            "arguments"
        };
        return Diagnostic::new(
            Code::ArityMismatch,
            span,
            format!("`{}` called with {} {arguments}", key.name, key.arity),
        )
        .with_label(format!("`{key}` is not defined"))
        .with_help(format!("defined as {}", listed.join(" and ")));
    }
    let diagnostic = Diagnostic::new(
        Code::UnknownPredicate,
        span,
        format!("unknown predicate `{key}`"),
    )
    .with_label("no clause or builtin defines it");
    if let Some(help) = library_help(key) {
        return diagnostic.with_help(help);
    }
    match suggest_name
        .then(|| suggest(key, symbols.known_keys()))
        .flatten()
    {
        Some(candidate) => diagnostic.with_help(format!("did you mean `{candidate}`?")),
        None => diagnostic,
    }
}
