//! The symbol table of a file: which predicates its clauses define, where each is used, and the builtins and
//! doubt features it can see. The checker's phases read it; the language server uses it for hover,
//! go-to-definition, find-references and completion.
//!
//! Collection runs in two passes. The first walks the clause heads, so that the second knows which atoms are
//! random variables (defined by a `~` clause or a builtin of kind `normal`) before it walks the bodies: a
//! random variable used as an operand of a comparison (`distance(X, yellow) > 0.1`) is a use of its
//! predicate, any other term inside arithmetic is data, not a call.

use super::arith::{self, Leaf};
use crate::stdlib::{self, Builtin, Builtins};
use coco_grammar::{ast, Code, Diagnostic, Span};
use serde::Serialize;
use std::collections::BTreeMap;
use std::fmt;

/// A predicate's name and arity: `over/2`.
#[derive(Clone, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize)]
pub struct PredicateKey {
    pub name: String,
    pub arity: usize,
}

impl PredicateKey {
    pub fn new(name: impl Into<String>, arity: usize) -> PredicateKey {
        PredicateKey {
            name: name.into(),
            arity,
        }
    }

    /// The key of an atom or compound term.
    pub fn of(term: &ast::Term) -> Option<PredicateKey> {
        term.functor()
            .map(|(name, arity)| PredicateKey::new(name, arity))
    }
}

impl fmt::Display for PredicateKey {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.name, self.arity)
    }
}

/// What the clauses of a predicate make of it. The strongest kind over its clauses wins.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum PredicateKind {
    /// Only plain facts and rules.
    Logical,
    /// Some clause carries a probability or is part of an annotated disjunction.
    Probabilistic,
    /// Defined by a distributional clause `head ~ dist`: its atoms are random variables (numbers).
    Distributional,
}

/// Where a use of a predicate sits.
#[derive(Clone, Debug, PartialEq, Eq, PartialOrd, Ord, Serialize)]
pub enum UseSite {
    /// In the body of a clause of this predicate.
    Clause(PredicateKey),
    Query,
    Evidence,
}

/// One use of a predicate.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Use {
    /// The name token.
    pub span: Span,
    /// The whole atom or compound.
    pub term_span: Span,
    pub site: UseSite,
    /// Under `\+` or `not`.
    pub negated: bool,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PredicateSymbol {
    pub kind: PredicateKind,
    /// Every clause that defines the predicate, in file order.
    pub clauses: Vec<Span>,
    /// The name token of each defining head, in file order (go-to-definition targets).
    pub heads: Vec<Span>,
    pub uses: Vec<Use>,
    /// The `%!` doc comment of the first clause that has one.
    pub doc: Option<String>,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct BuiltinSymbol {
    pub builtin: Builtin,
    pub uses: Vec<Use>,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct DoubtFeatureSymbol {
    pub name_span: Span,
    pub span: Span,
    /// `{tuning_0, tuning_1}` or `[0, 1]`, as written (for hover text).
    pub domain: String,
}

/// The symbol table of one checked file.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct Symbols {
    /// Predicates defined by the file's clauses.
    pub predicates: BTreeMap<PredicateKey, PredicateSymbol>,
    /// Every builtin visible to the file (the stdlib's and the file's own declarations), with its uses.
    pub builtins: BTreeMap<PredicateKey, BuiltinSymbol>,
    /// Doubt features by name (the first declaration of each).
    pub doubt_features: BTreeMap<String, DoubtFeatureSymbol>,
    /// Uses of predicates that nothing defines, in file order (the resolver reports them).
    pub unresolved: Vec<(PredicateKey, Use)>,
}

/// What sits under a cursor position.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum SymbolAt<'a> {
    Predicate(&'a PredicateKey),
    Builtin(&'a PredicateKey),
    DoubtFeature(&'a str),
}

impl Symbols {
    /// True for atoms that denote numbers: a distributional predicate or a builtin of kind `normal`.
    pub fn is_random_variable(&self, key: &PredicateKey) -> bool {
        self.predicates
            .get(key)
            .is_some_and(|symbol| symbol.kind == PredicateKind::Distributional)
            || self
                .builtins
                .get(key)
                .is_some_and(|symbol| symbol.builtin.kind.is_random_variable())
    }

    /// True when a clause, builtin or declaration defines the key.
    pub fn is_defined(&self, key: &PredicateKey) -> bool {
        self.predicates.contains_key(key) || self.builtins.contains_key(key)
    }

    /// Every defined or builtin key, in order (completion candidates, "did you mean" candidates).
    pub fn known_keys(&self) -> impl Iterator<Item = &PredicateKey> {
        self.predicates.keys().chain(self.builtins.keys())
    }

    /// The symbol whose name token (a definition or a use) contains the byte offset.
    pub fn symbol_at(&self, offset: u32) -> Option<SymbolAt<'_>> {
        let covers = |span: &Span| span.start <= offset && offset < span.end;
        for (key, symbol) in &self.predicates {
            if symbol.heads.iter().any(covers) || symbol.uses.iter().any(|used| covers(&used.span))
            {
                return Some(SymbolAt::Predicate(key));
            }
        }
        for (key, symbol) in &self.builtins {
            if symbol.uses.iter().any(|used| covers(&used.span)) {
                return Some(SymbolAt::Builtin(key));
            }
        }
        self.doubt_features
            .iter()
            .find(|(_, feature)| covers(&feature.name_span))
            .map(|(name, _)| SymbolAt::DoubtFeature(name.as_str()))
    }
}

/// Builds the symbol table. Problems in the file's own builtin declarations are reported here.
pub(crate) fn collect(
    file: &ast::SourceFile,
    builtins: &Builtins,
    diagnostics: &mut Vec<Diagnostic>,
) -> Symbols {
    let mut symbols = Symbols::default();
    for (key, builtin) in &builtins.decls {
        symbols.builtins.insert(
            key.clone(),
            BuiltinSymbol {
                builtin: builtin.clone(),
                uses: Vec::new(),
            },
        );
    }
    for item in &file.items {
        match item {
            ast::Item::Clause(clause) => collect_definition(clause, &mut symbols),
            ast::Item::Builtin(decl) => match stdlib::builtin_from_decl(decl, "") {
                Ok(builtin) => {
                    symbols.builtins.insert(
                        builtin.key.clone(),
                        BuiltinSymbol {
                            builtin,
                            uses: Vec::new(),
                        },
                    );
                }
                Err(problem) => diagnostics.push(Diagnostic::new(
                    Code::MalformedBuiltin,
                    problem.span,
                    problem.message,
                )),
            },
            ast::Item::DoubtFeature(feature) => {
                symbols
                    .doubt_features
                    .entry(feature.name.clone())
                    .or_insert_with(|| DoubtFeatureSymbol {
                        name_span: feature.name_span,
                        span: feature.span,
                        domain: describe_domain(&feature.domain),
                    });
            }
            ast::Item::Query(_) | ast::Item::Evidence(_) | ast::Item::Directive(_) => {}
        }
    }
    for item in &file.items {
        match item {
            ast::Item::Clause(clause) => {
                let Some(site) = head_atoms(clause)
                    .first()
                    .and_then(|atom| PredicateKey::of(atom))
                else {
                    continue;
                };
                if let Some(body) = &clause.body {
                    for_each_leaf(body, false, &mut |leaf, negated| {
                        collect_leaf_uses(
                            leaf,
                            negated,
                            &UseSite::Clause(site.clone()),
                            &mut symbols,
                        )
                    });
                }
            }
            ast::Item::Query(query) => add_use(&query.atom, false, UseSite::Query, &mut symbols),
            ast::Item::Evidence(evidence) => {
                add_use(&evidence.atom, false, UseSite::Evidence, &mut symbols)
            }
            _ => {}
        }
    }
    symbols
}

fn collect_definition(clause: &ast::Clause, symbols: &mut Symbols) {
    let kind = match &clause.head {
        ast::Head::Atom { prob: None, .. } => PredicateKind::Logical,
        ast::Head::Atom { prob: Some(_), .. } | ast::Head::Disjunction(_) => {
            PredicateKind::Probabilistic
        }
        ast::Head::Distribution { .. } => PredicateKind::Distributional,
    };
    for atom in head_atoms(clause) {
        let Some(key) = PredicateKey::of(atom) else {
            continue;
        };
        let symbol = symbols
            .predicates
            .entry(key)
            .or_insert_with(|| PredicateSymbol {
                kind,
                clauses: Vec::new(),
                heads: Vec::new(),
                uses: Vec::new(),
                doc: None,
            });
        symbol.kind = symbol.kind.max(kind);
        symbol.clauses.push(clause.span);
        symbol.heads.push(name_span(atom));
        if symbol.doc.is_none() {
            symbol.doc.clone_from(&clause.doc);
        }
    }
}

fn collect_leaf_uses(leaf: &ast::Body, negated: bool, site: &UseSite, symbols: &mut Symbols) {
    match &leaf.kind {
        ast::BodyKind::Goal(term) => add_use(term, negated, site.clone(), symbols),
        ast::BodyKind::Compare(_, lhs, rhs) => {
            let mut leaves = Vec::new();
            arith::non_numeric_leaves(lhs, &mut leaves);
            arith::non_numeric_leaves(rhs, &mut leaves);
            for leaf in leaves {
                if let Leaf::Callable(term) = leaf {
                    if PredicateKey::of(term).is_some_and(|key| symbols.is_random_variable(&key)) {
                        add_use(term, negated, site.clone(), symbols);
                    }
                }
            }
        }
        _ => {}
    }
}

/// The goal arguments of the meta-predicates: for each `name/arity`, which arguments are goals, and
/// whether the meta-predicate depends on them negatively (the all-solutions builtins need the goal's every
/// proof, so they are not monotone, like a negation).
const GOAL_ARGUMENTS: &[(&str, usize, &[usize], bool)] = &[
    ("findall", 3, &[1], true),
    ("all", 3, &[1], true),
    ("all_or_none", 3, &[1], true),
    ("aggregate_all", 3, &[1], true),
    ("aggregate", 5, &[3], true),
    ("forall", 2, &[0, 1], true),
    // The evidence list of `subquery/3,5` is a list of goals (`GOAL_LIST_ARGUMENTS`).
    ("subquery", 2, &[0], true),
    ("subquery", 3, &[0], true),
    ("subquery", 5, &[0], true),
    ("once", 1, &[0], false),
    ("call", 1, &[0], false),
];

/// The meta-predicates with an argument that is a list of goals: `name/arity` and its position.
const GOAL_LIST_ARGUMENTS: &[(&str, usize, usize)] = &[("subquery", 3, 2), ("subquery", 5, 2)];

/// A term used as a goal: conjunctions, disjunctions and negations are looked through.
fn add_goal_term_uses(term: &ast::Term, negated: bool, site: &UseSite, symbols: &mut Symbols) {
    for_each_goal_term(term, negated, &mut |goal, negated| {
        add_use(goal, negated, site.clone(), symbols)
    });
}

/// Calls `visit` on each goal of a term called as a goal, with whether it sits under a negation:
/// conjunctions, disjunctions and negations are looked through, and comparisons, `is` and unification
/// are syntax, not predicates.
fn for_each_goal_term<'a>(
    term: &'a ast::Term,
    negated: bool,
    visit: &mut impl FnMut(&'a ast::Term, bool),
) {
    match term.functor() {
        Some(("," | ";", 2)) => {
            for part in term.args() {
                for_each_goal_term(part, negated, visit);
            }
        }
        Some(("\\+" | "not", 1)) => {
            for part in term.args() {
                for_each_goal_term(part, true, visit);
            }
        }
        Some((name, 2)) if GOAL_OPERATORS.contains(&name) => {}
        Some(_) => visit(term, negated),
        None => {}
    }
}

/// The goals written as operators that the parser reads into their own body forms.
const GOAL_OPERATORS: &[&str] = &[
    "<", ">", "=<", ">=", "=:=", "=\\=", "is", "=", "\\=", "\\==",
];

fn add_use(term: &ast::Term, negated: bool, site: UseSite, symbols: &mut Symbols) {
    let Some(key) = PredicateKey::of(term) else {
        return;
    };
    if let Some((_, _, goals, negative)) = GOAL_ARGUMENTS
        .iter()
        .find(|(name, arity, _, _)| *name == key.name && *arity == key.arity)
    {
        for (idx, arg) in term.args().iter().enumerate() {
            if goals.contains(&idx) {
                add_goal_term_uses(arg, negated || *negative, &site, symbols);
            }
            let goal_list = GOAL_LIST_ARGUMENTS
                .iter()
                .any(|(name, arity, at)| *name == key.name && *arity == key.arity && *at == idx);
            if let (true, ast::TermKind::List(items, _)) = (goal_list, &arg.kind) {
                for item in items {
                    add_goal_term_uses(item, negated || *negative, &site, symbols);
                }
            }
        }
    }
    if let Some(goal_index) = soft_goal_argument(&key) {
        if let Some(goal) = term.args().get(goal_index) {
            add_soft_goal_uses(goal, negated, &site, symbols);
        }
    }
    if let Some((extra, negative)) = closure_extra_arguments(&key) {
        // `maplist(double, L, M)` calls `double/2`: the closure with the extra arguments appended.
        if let Some(closure) = term.args().first() {
            let operator = |name: &str| {
                GOAL_OPERATORS.contains(&name)
                    || matches!(name, "," | ";" | "\\+" | "not" | "==" | "=..")
                    || name.starts_with('@')
            };
            if let Some((name, arity)) = closure.functor().filter(|(name, _)| !operator(name)) {
                let called = PredicateKey::new(name, arity + extra);
                let used = Use {
                    span: name_span(closure),
                    term_span: closure.span,
                    site: site.clone(),
                    negated: negated || negative,
                };
                push_use(called, used, symbols);
            }
        }
    }
    let used = Use {
        span: name_span(term),
        term_span: term.span,
        site,
        negated,
    };
    push_use(key, used, symbols);
}

/// The goal argument of `try_call/1` and of a scope `Scope:Goal` (`library(scope)` calls the global
/// predicate when no scoped clause answers): a call of what the program defines, and nothing when it
/// defines no such predicate (`s1:a` may mean only the scoped `':'(s1, a)`).
fn soft_goal_argument(key: &PredicateKey) -> Option<usize> {
    match (key.name.as_str(), key.arity) {
        ("try_call", 1) => Some(0),
        (":", 2) => Some(1),
        _ => None,
    }
}

/// The uses of a soft goal argument: each goal a use only when a clause or a builtin defines its
/// predicate.
fn add_soft_goal_uses(term: &ast::Term, negated: bool, site: &UseSite, symbols: &mut Symbols) {
    for_each_goal_term(term, negated, &mut |goal, negated| {
        let known = PredicateKey::of(goal).is_some_and(|key| {
            symbols.predicates.contains_key(&key) || symbols.builtins.contains_key(&key)
        });
        if known {
            add_use(goal, negated, site.clone(), symbols);
        }
    });
}

/// For a meta-predicate whose first argument is a closure (`call/2..8` and the apply library's), how many
/// arguments it appends when it calls the closure, and whether it also calls it under a negation.
fn closure_extra_arguments(key: &PredicateKey) -> Option<(usize, bool)> {
    Some(match (key.name.as_str(), key.arity) {
        ("call" | "maplist", 2..=8) => (key.arity - 1, false),
        ("include" | "exclude", 3) | ("partition", 4) => (1, true),
        ("convlist", 3) => (2, true),
        ("foldl", 4..=6) => (key.arity - 1, false),
        // `library(cut)`'s `cut(r(A, B))` calls `r/3` (the index first), also under a negation.
        ("cut", 1 | 2) => (1, true),
        _ => return None,
    })
}

fn push_use(key: PredicateKey, used: Use, symbols: &mut Symbols) {
    if let Some(symbol) = symbols.predicates.get_mut(&key) {
        symbol.uses.push(used);
    } else if let Some(symbol) = symbols.builtins.get_mut(&key) {
        symbol.uses.push(used);
    } else {
        symbols.unresolved.push((key, used));
    }
}

/// The atoms a clause head defines: one, or one per choice of an annotated disjunction.
pub(crate) fn head_atoms(clause: &ast::Clause) -> Vec<&ast::Term> {
    match &clause.head {
        ast::Head::Atom { atom, .. } | ast::Head::Distribution { atom, .. } => vec![atom],
        ast::Head::Disjunction(choices) => choices.iter().map(|choice| &choice.atom).collect(),
    }
}

/// Calls `visit` on every body node that is not `,`, `;` or a negation, with whether it sits under a negation.
pub(crate) fn for_each_leaf<'a>(
    body: &'a ast::Body,
    negated: bool,
    visit: &mut impl FnMut(&'a ast::Body, bool),
) {
    match &body.kind {
        ast::BodyKind::Not(inner) => for_each_leaf(inner, true, visit),
        ast::BodyKind::And(goals) | ast::BodyKind::Or(goals) => goals
            .iter()
            .for_each(|goal| for_each_leaf(goal, negated, visit)),
        _ => visit(body, negated),
    }
}

/// The span of the name token of an atom or compound. A quoted name is longer in the source than its
/// unquoted text, so for names that need quotes the whole term's span is used.
pub(crate) fn name_span(term: &ast::Term) -> Span {
    let Some((name, _)) = term.functor() else {
        return term.span;
    };
    let plain = name
        .chars()
        .next()
        .is_some_and(|first| first.is_ascii_lowercase())
        && name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_');
    let end = term.span.start as usize + name.len();
    if plain && end <= term.span.end as usize {
        Span::in_file(term.span.file, term.span.start as usize, end)
    } else {
        term.span
    }
}

fn describe_domain(domain: &ast::DoubtDomain) -> String {
    match domain {
        ast::DoubtDomain::Categorical(values) => {
            let names: Vec<String> = values.iter().map(arith::describe).collect();
            format!("{{{}}}", names.join(", "))
        }
        ast::DoubtDomain::Continuous(lo, hi) => {
            format!("[{}, {}]", arith::describe(lo), arith::describe(hi))
        }
    }
}

/// The candidate closest in name: edit distance (adjacent transpositions count one) at most a third of the name (at least 1); among equally
/// close names the same arity wins, then the first in order.
pub(crate) fn suggest<'a>(
    key: &PredicateKey,
    candidates: impl Iterator<Item = &'a PredicateKey>,
) -> Option<&'a PredicateKey> {
    let limit = (key.name.chars().count() / 3).max(1);
    candidates
        .map(|known| {
            (
                strsim::osa_distance(&key.name, &known.name),
                known.arity != key.arity,
                known,
            )
        })
        .filter(|(distance, _, _)| *distance <= limit)
        .min_by(|a, b| (a.0, a.1, a.2).cmp(&(b.0, b.1, b.2)))
        .map(|(_, _, known)| known)
}
