//! Whole-program checks: the entry clause `constitution/2`, stratification, and unused predicates.
//!
//! Stratification: the dependency graph has a node per defined predicate and an edge from a clause's head
//! predicate to every predicate its body uses, marked negative under `\+`/`not`. Negation as failure has a
//! well-defined meaning only when no predicate depends on its own negation, i.e. when no strongly connected
//! component of the graph contains a negative edge. Each negated goal on such an edge is reported, with the
//! shortest cycle through it as a note: E0402 when the predicates on the cycle have no arguments (the cycle
//! is then one of ground atoms), else the warning W0412, since only the ground program can tell
//! (`ground/stratify.rs` refuses a real ground cycle with E0402). A predicate is unused when nothing but its own clauses uses it and
//! it is not the entry clause; a query or evidence counts as a use, so whatever a query reaches is used.

use super::graph;
use super::symbols::{PredicateKey, Symbols, UseSite};
use super::CheckConfig;
use coco_grammar::{ast, Code, Diagnostic, Severity, Span};

const ENTRY_NAME: &str = "constitution";
const ENTRY_ARITY: usize = 2;

pub(crate) fn check(
    file: &ast::SourceFile,
    symbols: &Symbols,
    config: &CheckConfig,
    diagnostics: &mut Vec<Diagnostic>,
) {
    check_entry(file, symbols, config, diagnostics);
    check_stratification(symbols, diagnostics);
    check_unused(file, symbols, diagnostics);
}

fn check_entry(
    file: &ast::SourceFile,
    symbols: &Symbols,
    config: &CheckConfig,
    diagnostics: &mut Vec<Diagnostic>,
) {
    // A stdlib file declares builtins for other files to use: it is a library, not a constitution.
    let is_library = file
        .items
        .iter()
        .any(|item| matches!(item, ast::Item::Builtin(_)));
    // A plain ProbLog program names its entry points with `query/1`, and a landscape evaluates the
    // program's query (its own or `--query`'s) when it has one: the constitution is asked for only when
    // there is neither (`coco check` would evaluate nothing, `coco eval` has nothing to evaluate).
    let has_queries = file
        .items
        .iter()
        .any(|item| matches!(item, ast::Item::Query(_)));
    let entry = PredicateKey::new(ENTRY_NAME, ENTRY_ARITY);
    // A skipped clause (after a syntax error) may be the entry clause or a query.
    let maybe_skipped =
        file.unparsed_names.contains(ENTRY_NAME) || file.unparsed_names.contains("query");
    if is_library || maybe_skipped || symbols.predicates.contains_key(&entry) || has_queries {
        return;
    }
    let mut diagnostic = Diagnostic::new(Code::MissingConstitution, Span::new(0, 0), "no `constitution/2` entry clause")
        .with_help("define the compliance of a state X under a measurement Z: `constitution(X, Z) :- rule_1(X), rule_2(X, Z).`");
    if let Some(other) = symbols.predicates.keys().find(|key| key.name == ENTRY_NAME) {
        diagnostic = diagnostic.with_note(format!(
            "`{other}` is defined, but the entry clause takes a state and a measurement"
        ));
    }
    if config.require_constitution {
        diagnostic = diagnostic
            .with_severity(Severity::Error)
            .with_note("evaluating a landscape needs the entry clause");
    }
    diagnostics.push(diagnostic);
}

/// One edge of the dependency graph, with the use that makes it.
struct Edge {
    from: usize,
    to: usize,
    negated: bool,
    span: Span,
}

fn check_stratification(symbols: &Symbols, diagnostics: &mut Vec<Diagnostic>) {
    let keys: Vec<&PredicateKey> = symbols.predicates.keys().collect();
    let node_of = |key: &PredicateKey| keys.binary_search(&key).ok();
    let mut edges = Vec::new();
    for (to, symbol) in symbols.predicates.values().enumerate() {
        for used in &symbol.uses {
            let UseSite::Clause(site) = &used.site else {
                continue;
            };
            let Some(from) = node_of(site) else { continue };
            edges.push(Edge {
                from,
                to,
                negated: used.negated,
                span: used.span,
            });
        }
    }
    let successors =
        graph::successor_lists(keys.len(), edges.iter().map(|edge| (edge.from, edge.to)));
    let component = graph::strongly_connected_components(&successors);
    for edge in edges.iter().filter(|edge| edge.negated) {
        let (Some(from_component), Some(to_component)) =
            (component.get(edge.from), component.get(edge.to))
        else {
            continue;
        };
        if from_component != to_component {
            continue;
        }
        let path = graph::shortest_path(&successors, edge.to, edge.from, |node| {
            component.get(node) == Some(from_component)
        });
        let name = |node: usize| {
            keys.get(node)
                .map_or_else(String::new, |key| key.to_string())
        };
        let path_nodes = path.unwrap_or_default();
        let mut cycle = vec![name(edge.from), format!("\\+ {}", name(edge.to))];
        cycle.extend(path_nodes.iter().skip(1).map(|&node| name(node)));
        if edge.from == edge.to {
            cycle.truncate(2);
            cycle.push(name(edge.from));
        }
        let label = if edge.from == edge.to {
            format!("`{}` negates itself", name(edge.from))
        } else {
            format!(
                "`{}` negates `{}`, which depends on `{}`",
                name(edge.from),
                name(edge.to),
                name(edge.from)
            )
        };
        // Without arguments the predicates are their own ground atoms: the cycle is real. With arguments
        // it may not be (`even(N)` negates `even(M)` for `M < N`): the grounder decides (`stratify.rs`).
        let propositional = path_nodes
            .iter()
            .chain([&edge.from, &edge.to])
            .all(|&node| keys.get(node).is_some_and(|key| key.arity == 0));
        let diagnostic = if propositional {
            Diagnostic::new(Code::NegativeCycle, edge.span, "cycle through negation")
                .with_label(label)
                .with_note(format!("cycle: {}", cycle.join(" -> ")))
                .with_help("negation as failure needs a stratified program: no predicate may depend on its own negation")
        } else {
            Diagnostic::new(
                Code::NegationCycleUndecided,
                edge.span,
                "these predicates depend on their own negation",
            )
            .with_label(label)
            .with_note(format!("cycle: {}", cycle.join(" -> ")))
            .with_note("answered only if no ground atom depends on its own negation (the grounder checks, E0402)")
        };
        diagnostics.push(diagnostic);
    }
}

fn check_unused(file: &ast::SourceFile, symbols: &Symbols, diagnostics: &mut Vec<Diagnostic>) {
    let entry = PredicateKey::new(ENTRY_NAME, ENTRY_ARITY);
    for (key, symbol) in &symbols.predicates {
        // A clause redefining a builtin is reported as E0104 already; a clause the parser skipped may use
        // the predicate.
        if *key == entry
            || key.name == coco_grammar::ast::QUERY_RULE_HEAD
            || key.name == coco_grammar::ast::EVIDENCE_RULE_HEAD
            || file.unparsed_names.contains(&key.name)
            || symbols.builtins.contains_key(key)
            || symbol
                .uses
                .iter()
                .any(|used| used.site != UseSite::Clause(key.clone()))
        {
            continue;
        }
        let Some(head) = symbol.heads.first() else {
            continue;
        };
        diagnostics.push(
            Diagnostic::new(
                Code::UnusedPredicate,
                *head,
                format!("predicate `{key}` is never used"),
            )
            .with_label("defined here")
            .with_help("use it in a rule of `constitution/2` or a `query`, or remove it"),
        );
    }
}
