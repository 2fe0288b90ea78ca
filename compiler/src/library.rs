//! The clause libraries (`stdlib/lists.pl`: ProbLog's `library(lists)` and `library(apply)`), added to
//! a program for the predicates it calls and does not define itself.
//!
//! How it works: the library is parsed once into clauses (with a [`LIBRARY_FILE`] id of its own, which
//! no source map holds). After the sources are merged, every name the program mentions (as a goal or
//! inside a term, so `maplist(last, Ls, Xs)` counts `last`) selects the library predicates of that name
//! that the program does not define; the clauses added mention further names (`permutation/2` calls
//! `select/3`), so the selection repeats until nothing is added. The checker then sees one program; the
//! driver drops its remarks about the library's own clauses (singletons, safety of `select/3`'s
//! facts), which are the toolchain's business and checked clean by a test. A user's own `last/2` wins:
//! then the library's is not added, as a program written for ProbLog without `use_module` expects.
//!
//! The modules (`stdlib::MODULES`: `library(scope)`, `library(cut)`) are different: ProbLog has them
//! only when a program loads them, and `library(scope)` adds clauses to `':'/2`, which the program
//! defines too. So a `:- use_module(library(Name)).` adds all of that module's clauses, whatever the
//! program defines, and without it nothing of the module is added.

use coco_grammar::ast::{self, Body, BodyKind, Item, Term, TermKind};
use coco_grammar::{Diagnostic, FileId};
use std::collections::{BTreeMap, BTreeSet};
use std::sync::OnceLock;

/// The file id of the library's clauses: outside every source map, so diagnostics there are recognised.
pub const LIBRARY_FILE: FileId = FileId(u32::MAX - 1);

/// The library's clauses by predicate, and the parse problems (none for a healthy toolchain).
struct Library {
    clauses: BTreeMap<(String, usize), Vec<ast::Clause>>,
    /// The libraries a program loads by name (`stdlib::MODULES`), each with its clauses.
    modules: BTreeMap<&'static str, Vec<ast::Clause>>,
    diagnostics: Vec<Diagnostic>,
}

fn library() -> &'static Library {
    static PARSED: OnceLock<Library> = OnceLock::new();
    PARSED.get_or_init(|| {
        let (parsed, diagnostics) =
            crate::stdlib::parse_library(LIBRARY_FILE, crate::stdlib::LISTS);
        let mut clauses: BTreeMap<(String, usize), Vec<ast::Clause>> = BTreeMap::new();
        for item in parsed.items {
            if let Item::Clause(clause) = item {
                if let Some(key) = clause_key(&clause) {
                    clauses.entry(key).or_default().push(clause);
                }
            }
        }
        let mut diagnostics = diagnostics;
        let mut modules = BTreeMap::new();
        for (name, text) in crate::stdlib::MODULES {
            let (parsed, problems) = crate::stdlib::parse_library(LIBRARY_FILE, text);
            diagnostics.extend(problems);
            let module_clauses = parsed
                .items
                .into_iter()
                .filter_map(|item| match item {
                    Item::Clause(clause) => Some(clause),
                    _ => None,
                })
                .collect();
            modules.insert(*name, module_clauses);
        }
        Library {
            clauses,
            modules,
            diagnostics,
        }
    })
}

fn clause_key(clause: &ast::Clause) -> Option<(String, usize)> {
    match &clause.head {
        ast::Head::Atom { atom, .. } => atom
            .functor()
            .map(|(name, arity)| (name.to_string(), arity)),
        _ => None,
    }
}

/// The predicates the library defines, as `name/arity` (for the editor grammars' test and the docs).
pub fn library_predicates() -> Vec<(String, usize)> {
    library()
        .clauses
        .keys()
        .filter(|(name, _)| !name.starts_with('$'))
        .cloned()
        .collect()
}

/// Problems parsing the library itself (a test keeps this empty).
pub fn library_diagnostics() -> &'static [Diagnostic] {
    &library().diagnostics
}

/// Adds the library clauses `program` calls and does not define.
pub(crate) fn add_called(program: &mut ast::SourceFile) {
    let defined: BTreeSet<(String, usize)> = program
        .items
        .iter()
        .flat_map(|item| item.head_keys())
        .collect();
    let mut mentioned = BTreeSet::new();
    for item in &program.items {
        item_names(item, &mut mentioned);
    }
    let library = library();
    // The loaded modules' clauses join the program's, also for a predicate it defines (`':'/2`).
    let loaded: BTreeSet<&str> = program.items.iter().filter_map(loaded_module).collect();
    for module in loaded {
        for clause in library.modules.get(module).into_iter().flatten() {
            clause_names(clause, &mut mentioned);
            program.items.push(Item::Clause(clause.clone()));
        }
    }
    let mut added: BTreeSet<&(String, usize)> = BTreeSet::new();
    loop {
        let next: Vec<&(String, usize)> = library
            .clauses
            .keys()
            .filter(|key| {
                mentioned.contains(&key.0) && !defined.contains(*key) && !added.contains(key)
            })
            .collect();
        if next.is_empty() {
            break;
        }
        for key in next {
            added.insert(key);
            for clause in library.clauses.get(key).into_iter().flatten() {
                clause_names(clause, &mut mentioned);
                program.items.push(Item::Clause(clause.clone()));
            }
        }
    }
}

/// The module a `:- use_module(library(Name)).` directive loads, when it is one of `stdlib::MODULES`.
fn loaded_module(item: &Item) -> Option<&'static str> {
    let Item::Directive(term) = item else {
        return None;
    };
    let (Some(("use_module", 1)), [module]) = (term.functor(), term.args()) else {
        return None;
    };
    let (Some(("library", 1)), [name]) = (module.functor(), module.args()) else {
        return None;
    };
    let TermKind::Atom(name) = &name.kind else {
        return None;
    };
    crate::stdlib::MODULES
        .iter()
        .map(|(module, _)| *module)
        .find(|module| module == name)
}

/// Drops the library's own clauses and calls from the symbol table, whose spans are in no source: an
/// editor then offers only what the user wrote (a library predicate has no definition to go to).
pub(crate) fn forget_library_places(symbols: &mut crate::check::Symbols) {
    for symbol in symbols.predicates.values_mut() {
        symbol.clauses.retain(|span| span.file != LIBRARY_FILE);
        symbol.heads.retain(|span| span.file != LIBRARY_FILE);
        symbol.uses.retain(|used| used.span.file != LIBRARY_FILE);
    }
    for symbol in symbols.builtins.values_mut() {
        symbol.uses.retain(|used| used.span.file != LIBRARY_FILE);
    }
    symbols
        .unresolved
        .retain(|(_, used)| used.span.file != LIBRARY_FILE);
}

/// Whether a diagnostic is about the library's own clauses.
pub(crate) fn is_about_library(diagnostic: &Diagnostic) -> bool {
    diagnostic.span.file == LIBRARY_FILE
}

fn item_names(item: &Item, out: &mut BTreeSet<String>) {
    match item {
        Item::Clause(clause) => clause_names(clause, out),
        Item::Query(query) => term_names(&query.atom, out),
        Item::Evidence(evidence) => term_names(&evidence.atom, out),
        Item::Directive(term) => term_names(term, out),
        Item::DoubtFeature(_) | Item::Builtin(_) => {}
    }
}

fn clause_names(clause: &ast::Clause, out: &mut BTreeSet<String>) {
    // Head arguments may hold goals too (`'$query'(p(X))`, a list of goals a rule passes on).
    match &clause.head {
        ast::Head::Atom { atom, .. } => term_names(atom, out),
        ast::Head::Disjunction(choices) => choices
            .iter()
            .for_each(|choice| term_names(&choice.atom, out)),
        ast::Head::Distribution { atom, .. } => term_names(atom, out),
    }
    if let Some(body) = &clause.body {
        body_names(body, out);
    }
}

fn body_names(body: &Body, out: &mut BTreeSet<String>) {
    match &body.kind {
        BodyKind::Goal(term) => term_names(term, out),
        BodyKind::Not(inner) => body_names(inner, out),
        BodyKind::And(parts) | BodyKind::Or(parts) => {
            parts.iter().for_each(|part| body_names(part, out))
        }
        BodyKind::Compare(_, lhs, rhs)
        | BodyKind::Is(lhs, rhs)
        | BodyKind::Unify(lhs, rhs)
        | BodyKind::NotUnify(lhs, rhs) => {
            term_names(lhs, out);
            term_names(rhs, out);
        }
    }
}

/// Every atom and functor name in a term, without recursion (lists may be long).
fn term_names(term: &Term, out: &mut BTreeSet<String>) {
    let mut stack = vec![term];
    while let Some(term) = stack.pop() {
        match &term.kind {
            TermKind::Atom(name) => {
                out.insert(name.clone());
            }
            TermKind::Compound(name, args) => {
                out.insert(name.clone());
                stack.extend(args);
            }
            TermKind::List(items, tail) => {
                stack.extend(items);
                stack.extend(tail.as_deref());
            }
            TermKind::Set(items) => stack.extend(items),
            TermKind::BinOp(_, lhs, rhs) => {
                stack.push(lhs);
                stack.push(rhs);
            }
            TermKind::Neg(inner) => stack.push(inner),
            TermKind::Var(_) | TermKind::Int(_) | TermKind::Float(_) | TermKind::Str(_) => {}
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The library parses, and the checker finds nothing wrong with it beyond its own remarks.
    #[test]
    fn the_library_parses_and_defines_no_builtin() {
        assert!(
            library_diagnostics().is_empty(),
            "{:?}",
            library_diagnostics()
        );
        let builtins = crate::stdlib::builtin_kinds();
        for key in library().clauses.keys() {
            assert!(!builtins.contains_key(key), "{key:?} is a builtin");
        }
        assert!(library_predicates().contains(&("maplist".to_string(), 3)));
        for (module, clauses) in &library().modules {
            assert!(!clauses.is_empty(), "library({module}) has no clauses");
            for key in clauses.iter().filter_map(clause_key) {
                assert!(!builtins.contains_key(&key), "{key:?} is a builtin");
            }
        }
    }
}
