//! Query-directed grounding: from the lowered program and its queries to the relevant ground program.
//!
//! How it works: tabled top-down evaluation. Every call of a user predicate, up to variable renaming, gets a
//! table; evaluating a table resolves each clause of the predicate against the call and runs the body over
//! the current answers of the tables it calls (creating tables for new calls), so recursion never recurses in
//! the solver: it shows up as answers that appear in a later pass. Passes repeat until no table gains an
//! answer (the least fixpoint of "possibly true" atoms, treating every probabilistic choice as possible). The
//! last pass records, for every ground atom, its ground rules: a body of literals (positive atoms, negated
//! sets of proofs, comparisons on random variables) plus the probabilistic choice the clause instance makes.
//! Deterministic builtins and arithmetic run during grounding; random variables stay symbolic. Only what the
//! queries and evidence reach is grounded.
//!
//! This file holds the grounder's state and the entry point; its work is split by responsibility:
//! `tables.rs` (the call tables and their fixpoint), `solve.rs` (running a body's goals), `collect.rs`
//! (`findall/3` and the other all-solutions builtins), `subquery.rs` (ProbLog's `subquery/2,3,5`: a
//! nested exact inference), `record.rs` (answers, ground rules, choices, map
//! inputs and random variables).

pub(crate) mod arithmetic;
mod budget;
pub(crate) mod builtins;
mod collect;
mod inspect;
pub(crate) mod lower;
mod program;
mod record;
mod reflect;
mod solve;
mod stratify;
mod subquery;
mod tables;
pub(crate) mod term;
pub(crate) mod worlds;

use builtins::{BuiltinError, EvalError};
use coco_grammar::ast::CompareOp;
use coco_grammar::{Code, Diagnostic, Span};
use lower::{ClauseHead, Goal, LoweredClause};
use std::collections::{BTreeMap, BTreeSet, HashMap};
use term::{variant_key, Interner, Subst, Sym, T};

pub use budget::{bytes_text, Limits, DEFAULT_GROUNDING_BYTES, MAX_TERM_DEPTH};
pub use program::{
    AtomId, BuiltinKind, Choice, CompareOpKey, Comparison, Dist, GroundProgram, InputSpec,
    InputStat, Lit, Param, QueryResult, RandomVar, Rule,
};

/// What grounding starts from: the lowered clauses and the builtins.
pub struct GroundInput<'a> {
    pub clauses: &'a [LoweredClause],
    pub builtins: &'a BTreeMap<(String, usize), BuiltinKind>,
    pub queries: Vec<QueryInput>,
    pub evidence: Vec<(T, bool, Span)>,
    pub limits: Limits,
    /// Nodes the knowledge compilation of one `subquery/2,3,5` may build (`CompileConfig::node_budget`).
    pub node_budget: usize,
    /// Checked where the budget is (`budget.rs`): a set flag stops grounding with E0413.
    pub cancel: crate::Cancel,
}

/// One query to ground: its atom (possibly with variables: every derivable instance is answered).
#[derive(Clone, Debug)]
pub struct QueryInput {
    pub term: T,
    pub span: Span,
    /// `query(\+ a)`: answered with the probability that the atom is false.
    pub negated: bool,
}

/// A recorded rule: body, choice, and the clause's span; a set of them dedupes instances.
type RuleKey = (Vec<Lit>, Option<(u32, u32)>, Span);

struct Table {
    call: T,
    n_vars: u32,
    answers: Vec<AtomId>,
    /// When each answer came (the grounder's answer clock), increasing along `answers`.
    stamps: Vec<u64>,
    answer_set: BTreeSet<AtomId>,
    /// The pass in which the table was last evaluated (0: never).
    evaluated_pass: usize,
    /// True while the table is being evaluated (a call of it then reads its current answers).
    on_stack: bool,
    /// While on the stack: how many tables were being evaluated below it.
    depth: usize,
}

/// One semi-naive run of a clause: its self call at position `new_at` reads only the answers new since
/// the previous round (stamped from `since` on) of whichever table it resolves to, the self calls before
/// it only the older ones, those after it all of them; over the runs `new_at = 0 .. n`, every combination
/// with at least one new answer is joined exactly once (the textbook rule for non-linear recursion).
#[derive(Clone, Copy, Debug)]
struct Delta {
    since: u64,
    clause: usize,
    new_at: usize,
    /// What the call being solved reads (set per call goal).
    window: Window,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Window {
    All,
    Old,
    New,
}

#[derive(Clone)]
struct State {
    subst: Subst,
    lits: Vec<Lit>,
}

struct Grounder<'a> {
    input: &'a GroundInput<'a>,
    interner: Interner,
    by_predicate: BTreeMap<(Sym, usize), Vec<usize>>,
    /// First-argument index: clauses whose head has this ground first argument.
    by_first_arg: HashMap<((Sym, usize), T), Vec<usize>>,
    /// Clauses whose head's first argument is not ground (they match any call).
    first_arg_open: BTreeMap<(Sym, usize), Vec<usize>>,
    distributional: BTreeSet<(Sym, usize)>,
    builtin_kinds: BTreeMap<(Sym, usize), BuiltinKind>,
    atoms: Vec<T>,
    atom_index: HashMap<T, AtomId>,
    tables: Vec<Table>,
    table_index: HashMap<T, usize>,
    rules: BTreeMap<AtomId, BTreeSet<RuleKey>>,
    choice_index: HashMap<(usize, Vec<T>), u32>,
    choices: Vec<Choice>,
    input_facts: BTreeMap<AtomId, u32>,
    inputs: Vec<InputSpec>,
    input_index: BTreeMap<InputSpec, u32>,
    random_vars: BTreeMap<AtomId, (Dist, BTreeSet<Vec<Lit>>, Span)>,
    comparisons: Vec<(Comparison, Span)>,
    comparison_index: HashMap<Comparison, u32>,
    diagnostics: Vec<Diagnostic>,
    reported: BTreeSet<(coco_grammar::FileId, u32, Code)>,
    overflow: bool,
    /// Counts, bytes and term depth against the limits (`budget.rs`).
    budget: budget::Budget,
    /// The current fixpoint pass (from 1).
    pass: usize,
    /// Per clause: the spans of the positive calls of its own predicate its body makes, in body order.
    self_calls: Vec<Vec<Span>>,
    /// Semi-naive re-evaluation: which answers of the re-evaluated table each call of it reads.
    delta: Option<Delta>,
    /// Tables that gained answers in the current pass.
    grew_in_pass: BTreeSet<usize>,
    /// Answers added so far, over all tables: the stamp of the next answer (semi-naive windows).
    answer_clock: u64,
    /// Tables being evaluated now (the depth of the next one).
    stack_depth: usize,
    /// Inside a `subquery`: the stack depth when it began and its span; a call of a table deeper in the
    /// stack than that is a cycle through the subquery (`subquery.rs`).
    subquery_floor: Option<(usize, Span)>,
    /// The results of the subqueries run in this pass, by the variant of their goal and evidence.
    subquery_cache: HashMap<T, std::rc::Rc<Vec<subquery::SubqueryAnswer>>>,
}

/// Grounds the program for its queries and evidence. Errors are diagnostics; the result is `None` when
/// grounding could not finish.
pub fn ground(
    input: &GroundInput<'_>,
    interner: Interner,
) -> (Option<GroundProgram>, Vec<Diagnostic>) {
    let mut grounder = Grounder {
        input,
        interner,
        by_predicate: BTreeMap::new(),
        by_first_arg: HashMap::new(),
        first_arg_open: BTreeMap::new(),
        distributional: BTreeSet::new(),
        builtin_kinds: BTreeMap::new(),
        atoms: Vec::new(),
        atom_index: HashMap::new(),
        tables: Vec::new(),
        table_index: HashMap::new(),
        rules: BTreeMap::new(),
        choice_index: HashMap::new(),
        choices: Vec::new(),
        input_facts: BTreeMap::new(),
        inputs: Vec::new(),
        input_index: BTreeMap::new(),
        random_vars: BTreeMap::new(),
        comparisons: Vec::new(),
        comparison_index: HashMap::new(),
        diagnostics: Vec::new(),
        reported: BTreeSet::new(),
        overflow: false,
        budget: budget::Budget::new(input.limits, input.cancel.clone()),
        pass: 0,
        self_calls: Vec::new(),
        delta: None,
        grew_in_pass: BTreeSet::new(),
        answer_clock: 0,
        stack_depth: 0,
        subquery_floor: None,
        subquery_cache: HashMap::new(),
    };
    grounder.index();
    let query_tables: Vec<usize> = input
        .queries
        .iter()
        .map(|query| grounder.table_for(&query.term))
        .collect();
    // Evidence atoms are grounded like queries; their truth is read from the rules afterwards.
    for (term, _, _) in &input.evidence {
        grounder.table_for(term);
    }

    let mut passes = 0;
    loop {
        passes += 1;
        grounder.pass = passes;
        grounder.rules.clear();
        grounder.budget.clear_rules();
        grounder.random_vars.clear();
        grounder.subquery_cache.clear();
        let mut changed = false;
        let mut idx = 0;
        while idx < grounder.tables.len() && !grounder.overflow {
            // A table evaluated earlier in this pass (eagerly, by its first call) is not evaluated again:
            // if anything grew since, `changed` is set and the next pass sees it.
            let done = grounder
                .tables
                .get(idx)
                .is_some_and(|t| t.evaluated_pass == passes);
            if !done {
                changed |= grounder.evaluate(idx);
            } else if grounder.grew_in_pass.contains(&idx) {
                changed = true;
            }
            idx += 1;
        }
        grounder.grew_in_pass.clear();
        if grounder.overflow || passes >= input.limits.max_passes {
            if !grounder.overflow {
                grounder.budget.exceed_passes();
            }
            let diagnostic = grounder.over_limit_diagnostic();
            grounder.diagnostics.push(diagnostic);
            return (None, grounder.diagnostics);
        }
        if !changed {
            break;
        }
    }

    let mut queries = Vec::new();
    for (query, &table) in input.queries.iter().zip(&query_tables) {
        let term = &query.term;
        let mut answers = grounder
            .tables
            .get(table)
            .map(|t| t.answers.clone())
            .unwrap_or_default();
        // A ground query without a derivation is still answered, with probability 0 (as ProbLog does).
        if answers.is_empty() && term.is_ground() {
            answers.push(grounder.intern_atom(term.clone()));
        }
        queries.push(QueryResult {
            span: query.span,
            answers,
            negated: query.negated,
            open: !term.is_ground(),
        });
    }
    let mut evidence = Vec::new();
    for (term, value, span) in &input.evidence {
        let atom = grounder.intern_atom(term.clone());
        evidence.push((atom, *value, *span));
    }
    let rules: BTreeMap<AtomId, Vec<Rule>> = std::mem::take(&mut grounder.rules)
        .into_iter()
        .map(|(atom, rules)| {
            let rules = rules
                .into_iter()
                .map(|(body, choice, span)| Rule { body, choice, span })
                .collect();
            (atom, rules)
        })
        .collect();
    let random_vars: BTreeMap<AtomId, RandomVar> = std::mem::take(&mut grounder.random_vars)
        .into_iter()
        .map(|(atom, (dist, condition, span))| {
            (
                atom,
                RandomVar {
                    atom,
                    dist,
                    condition: condition.into_iter().collect(),
                    span,
                },
            )
        })
        .collect();
    // An instance of a non-ground query that an earlier pass found possible but the last pass gave no
    // rule (a negation that only failed once its table was complete) has no derivation: ProbLog does
    // not list it, so neither does CoCo. A ground query is answered either way (with 0).
    let derivable = |atom: &AtomId| {
        rules.contains_key(atom)
            || grounder.input_facts.contains_key(atom)
            || random_vars.contains_key(atom)
    };
    for (result, query) in queries.iter_mut().zip(&input.queries) {
        if !query.term.is_ground() {
            result.answers.retain(derivable);
        }
    }
    let program = GroundProgram {
        interner: grounder.interner,
        atoms: grounder.atoms,
        rules,
        choices: grounder.choices,
        input_facts: grounder.input_facts,
        random_vars,
        comparisons: grounder.comparisons,
        inputs: grounder.inputs,
        queries,
        evidence,
    };
    let mut diagnostics = grounder.diagnostics;
    if let Some(cycle) = stratify::negative_cycle(&program) {
        diagnostics.push(cycle);
        return (None, diagnostics);
    }
    (Some(program), diagnostics)
}

impl Grounder<'_> {
    fn error(&mut self, code: Code, span: Span, message: String, help: Option<String>) {
        if self.reported.insert((span.file, span.start, code)) {
            let mut diagnostic = Diagnostic::new(code, span, message);
            if let Some(help) = help {
                diagnostic = diagnostic.with_help(help);
            }
            self.diagnostics.push(diagnostic);
        }
    }

    fn text(&self, term: &T) -> String {
        term::term_text(&self.interner, term)
    }

    fn intern_atom(&mut self, term: T) -> AtomId {
        if let Some(&id) = self.atom_index.get(&term) {
            return id;
        }
        if !self
            .budget
            .admit_atom(&term, self.atoms.len(), &self.interner)
        {
            self.overflow = true;
        }
        let id = self.atoms.len() as AtomId;
        self.atoms.push(term.clone());
        self.atom_index.insert(term, id);
        id
    }

    /// E0406 at the first clause of the predicate that grew (the query is a second label): what went
    /// over, how much that predicate held, and how to get further.
    fn over_limit_diagnostic(&self) -> Diagnostic {
        let query_span = self
            .input
            .queries
            .first()
            .map_or(Span::default(), |q| q.span);
        if self.budget.was_cancelled() {
            return crate::cancel::cancelled(query_span, "grounding");
        }
        let (label, held, help) = self.budget.explain(&self.interner);
        let predicate = self.budget.exceeded.and_then(|(_, predicate)| predicate);
        let clause_span = predicate
            .and_then(|key| self.by_predicate.get(&key))
            .and_then(|clauses| clauses.first())
            .and_then(|&idx| self.input.clauses.get(idx))
            .map(|clause| clause.span);
        let limits = self.budget.limits();
        let mut diagnostic = Diagnostic::new(
            Code::GroundingLimit,
            clause_span.unwrap_or(query_span),
            "grounding exceeded its limit",
        )
        .with_label(label)
        .with_note(format!(
            "it held {held}; limits: {} ground atoms, {} tables, {} passes, {} (`--memory-budget`), terms {} levels deep",
            limits.max_atoms,
            limits.max_tables,
            limits.max_passes,
            budget::bytes_text(limits.max_bytes),
            limits.max_term_depth
        ))
        .with_help(help);
        if clause_span.is_some_and(|span| span != query_span) {
            diagnostic = diagnostic.with_secondary(query_span, "grounding this query");
        }
        diagnostic
    }

    fn is_random(&self, term: &T) -> bool {
        term.functor().is_some_and(|key| {
            self.distributional.contains(&key)
                || self.builtin_kinds.get(&key) == Some(&BuiltinKind::Normal)
        })
    }
}

/// `a op b` on numbers.
/// A comparison of two evaluated numbers as Python makes it (two integers exactly).
pub(crate) fn compare_numbers(op: CompareOp, a: builtins::Num, b: builtins::Num) -> bool {
    use std::cmp::Ordering::{Equal, Greater, Less};
    let order = a.compare(b);
    match op {
        CompareOp::Lt => order == Some(Less),
        CompareOp::Gt => order == Some(Greater),
        CompareOp::Le => matches!(order, Some(Less | Equal)),
        CompareOp::Ge => matches!(order, Some(Greater | Equal)),
        CompareOp::Eq => order == Some(Equal),
        CompareOp::Ne => order != Some(Equal),
    }
}

pub(crate) fn compare(op: CompareOp, a: f64, b: f64) -> bool {
    match op {
        CompareOp::Lt => a < b,
        CompareOp::Gt => a > b,
        CompareOp::Le => a <= b,
        CompareOp::Ge => a >= b,
        CompareOp::Eq => a == b,
        CompareOp::Ne => a != b,
    }
}
