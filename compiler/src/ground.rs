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

pub(crate) mod builtins;
pub(crate) mod lower;
mod program;
pub(crate) mod term;

use builtins::{BuiltinError, EvalError};
use coco_grammar::ast::CompareOp;
use coco_grammar::{Code, Diagnostic, Span};
use lower::{ClauseHead, Goal, LoweredClause};
use std::collections::{BTreeMap, BTreeSet, HashMap};
use term::{variant_key, Interner, Subst, Sym, T};

pub use builtins::DETERMINISTIC;
pub use program::{
    AtomId, BuiltinKind, Choice, CompareOpKey, Comparison, Dist, GroundProgram, InputSpec,
    InputStat, Lit, Param, QueryResult, RandomVar, Rule,
};

/// What grounding starts from: the lowered clauses and the builtins.
pub struct GroundInput<'a> {
    pub clauses: &'a [LoweredClause],
    pub builtins: &'a BTreeMap<(String, usize), BuiltinKind>,
    pub queries: Vec<(T, u32, Span)>,
    pub evidence: Vec<(T, bool, Span)>,
    pub limits: Limits,
}

#[derive(Clone, Copy, Debug)]
pub struct Limits {
    pub max_atoms: usize,
    pub max_tables: usize,
    pub max_passes: usize,
}

impl Default for Limits {
    fn default() -> Limits {
        Limits {
            max_atoms: 5_000_000,
            max_tables: 2_000_000,
            max_passes: 10_000,
        }
    }
}

/// A recorded rule: body, choice, and the clause's span (start, end); a set of them dedupes instances.
type RuleKey = (Vec<Lit>, Option<(u32, u32)>, Span);

struct Table {
    call: T,
    n_vars: u32,
    answers: Vec<AtomId>,
    answer_set: BTreeSet<AtomId>,
    /// The pass in which the table was last evaluated (0: never).
    evaluated_pass: usize,
    /// True while the table is being evaluated (a call of it then reads its current answers).
    on_stack: bool,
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
    /// The current fixpoint pass (from 1).
    pass: usize,
    /// Per clause: how many positive calls of its own predicate its body makes.
    self_calls: Vec<usize>,
    /// Semi-naive re-evaluation: a call of this table reads only its answers from this index on.
    delta: Option<(usize, usize)>,
    /// Tables that gained answers in the current pass.
    grew_in_pass: BTreeSet<usize>,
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
        pass: 0,
        self_calls: Vec::new(),
        delta: None,
        grew_in_pass: BTreeSet::new(),
    };
    grounder.index();
    let query_tables: Vec<usize> = input
        .queries
        .iter()
        .map(|(term, _, _)| grounder.table_for(term))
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
        grounder.random_vars.clear();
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
            let span = input.queries.first().map_or(Span::default(), |q| q.2);
            grounder.diagnostics.push(
                Diagnostic::new(Code::GroundingLimit, span, "grounding exceeded its limit")
                    .with_label("grounding this query does not terminate or is too large")
                    .with_note(format!(
                        "limits: {} ground atoms, {} tables, {} passes; a recursive clause that builds ever larger terms never ends",
                        input.limits.max_atoms, input.limits.max_tables, input.limits.max_passes
                    )),
            );
            return (None, grounder.diagnostics);
        }
        if !changed {
            break;
        }
    }

    let mut queries = Vec::new();
    for ((term, _, span), &table) in input.queries.iter().zip(&query_tables) {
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
            span: *span,
            answers,
        });
    }
    let mut evidence = Vec::new();
    for (term, value, span) in &input.evidence {
        let atom = grounder.intern_atom(term.clone());
        evidence.push((atom, *value, *span));
    }
    let rules = std::mem::take(&mut grounder.rules)
        .into_iter()
        .map(|(atom, rules)| {
            let rules = rules
                .into_iter()
                .map(|(body, choice, span)| Rule { body, choice, span })
                .collect();
            (atom, rules)
        })
        .collect();
    let random_vars = std::mem::take(&mut grounder.random_vars)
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
    (Some(program), grounder.diagnostics)
}

impl Grounder<'_> {
    fn index(&mut self) {
        self.self_calls = self
            .input
            .clauses
            .iter()
            .map(|clause| {
                let key = match &clause.head {
                    ClauseHead::Atom { atom, .. } | ClauseHead::Distribution { atom, .. } => {
                        atom.functor()
                    }
                    ClauseHead::Disjunction(choices) => {
                        choices.first().and_then(|(_, atom)| atom.functor())
                    }
                };
                match (&clause.body, key) {
                    (Some(body), Some(key)) => count_positive_calls(body, key),
                    _ => 0,
                }
            })
            .collect();
        for (idx, clause) in self.input.clauses.iter().enumerate() {
            let heads: Vec<&T> = match &clause.head {
                ClauseHead::Atom { atom, .. } => vec![atom],
                ClauseHead::Disjunction(choices) => choices.iter().map(|(_, atom)| atom).collect(),
                ClauseHead::Distribution { atom, .. } => vec![atom],
            };
            for head in heads {
                if let Some(key) = head.functor() {
                    let list = self.by_predicate.entry(key).or_default();
                    if list.last() != Some(&idx) {
                        list.push(idx);
                    }
                    let list = match head.args().first() {
                        Some(first) if first.is_ground() => {
                            self.by_first_arg.entry((key, first.clone())).or_default()
                        }
                        _ => self.first_arg_open.entry(key).or_default(),
                    };
                    if list.last() != Some(&idx) {
                        list.push(idx);
                    }
                    if matches!(clause.head, ClauseHead::Distribution { .. }) {
                        self.distributional.insert(key);
                    }
                }
            }
        }
        for ((name, arity), kind) in self.input.builtins {
            let sym = self.interner.intern(name);
            // A program that defines a spatial relation itself (the paper's example facts) uses its own.
            if !self.by_predicate.contains_key(&(sym, *arity)) {
                self.builtin_kinds.insert((sym, *arity), *kind);
            }
        }
    }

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
        if self.atoms.len() >= self.input.limits.max_atoms {
            self.overflow = true;
        }
        let id = self.atoms.len() as AtomId;
        self.atoms.push(term.clone());
        self.atom_index.insert(term, id);
        id
    }

    fn table_for(&mut self, call: &T) -> usize {
        let key = variant_key(call);
        if let Some(&idx) = self.table_index.get(&key) {
            return idx;
        }
        if self.tables.len() >= self.input.limits.max_tables {
            self.overflow = true;
        }
        let n_vars = count_vars(&key);
        self.tables.push(Table {
            call: key.clone(),
            n_vars,
            answers: Vec::new(),
            answer_set: BTreeSet::new(),
            evaluated_pass: 0,
            on_stack: false,
        });
        self.table_index.insert(key, self.tables.len() - 1);
        self.tables.len() - 1
    }

    fn is_random(&self, term: &T) -> bool {
        term.functor().is_some_and(|key| {
            self.distributional.contains(&key)
                || self.builtin_kinds.get(&key) == Some(&BuiltinKind::Normal)
        })
    }

    /// Re-evaluates one table against the current answers; true when it gained answers.
    /// Evaluates one table to a local fixpoint: once in full, then again (semi-naively: a clause that calls
    /// its own predicate once joins only the answers new since the previous round) while it gains answers.
    /// A recursive predicate thus closes within one pass instead of gaining one level per pass.
    fn evaluate(&mut self, table_idx: usize) -> bool {
        let Some(table) = self.tables.get_mut(table_idx) else {
            return false;
        };
        table.evaluated_pass = self.pass;
        table.on_stack = true;
        let saved_delta = self.delta.take();
        let mut gained_any = false;
        let mut delta_start = None;
        loop {
            let before = self.tables.get(table_idx).map_or(0, |t| t.answers.len());
            let gained = self.evaluate_once(table_idx, delta_start);
            gained_any |= gained;
            if !gained || self.overflow {
                break;
            }
            delta_start = Some(before);
        }
        self.delta = saved_delta;
        if let Some(table) = self.tables.get_mut(table_idx) {
            table.on_stack = false;
        }
        if gained_any {
            self.grew_in_pass.insert(table_idx);
        }
        gained_any
    }

    /// One round over the clauses. With `delta_start`, only clauses that call their own predicate exactly
    /// once run, reading only this table's answers from `delta_start` on (the others gained nothing new).
    fn evaluate_once(&mut self, table_idx: usize, delta_start: Option<usize>) -> bool {
        let Some(table) = self.tables.get(table_idx) else {
            return false;
        };
        let call = table.call.clone();
        let n_call_vars = table.n_vars;
        let Some(key) = call.functor() else {
            return false;
        };
        let clause_ids = self.candidate_clauses(&call, key);
        let mut gained = false;
        for clause_idx in clause_ids {
            let Some(clause) = self.input.clauses.get(clause_idx) else {
                continue;
            };
            let self_calls = self.self_calls.get(clause_idx).copied().unwrap_or(0);
            match delta_start {
                Some(start) if self_calls == 1 => self.delta = Some((table_idx, start)),
                Some(_) if self_calls == 0 => continue,
                _ => self.delta = None,
            }
            let mut subst = Subst::default();
            subst.fresh(n_call_vars);
            let offset = subst.fresh(clause.n_vars);
            let heads: Vec<(usize, T)> = match &clause.head {
                ClauseHead::Atom { atom, .. } | ClauseHead::Distribution { atom, .. } => {
                    vec![(0, atom.shift(offset))]
                }
                ClauseHead::Disjunction(choices) => choices
                    .iter()
                    .enumerate()
                    .map(|(i, (_, atom))| (i, atom.shift(offset)))
                    .collect(),
            };
            for (head_idx, head) in heads {
                let mut start = subst.clone();
                if !start.unify(&call, &head) {
                    continue;
                }
                let states = match &clause.body {
                    Some(body) => self.solve(
                        &body.shifted(offset),
                        vec![State {
                            subst: start,
                            lits: Vec::new(),
                        }],
                    ),
                    None => vec![State {
                        subst: start,
                        lits: Vec::new(),
                    }],
                };
                for state in states {
                    gained |= self.record(
                        table_idx, clause_idx, clause, offset, head_idx, &head, state,
                    );
                }
            }
        }
        gained
    }

    /// The clauses whose head may match the call, in program order: by the first argument when the call
    /// has a ground one (so a call `edge(3, Y)` does not scan every `edge/2` fact).
    fn candidate_clauses(&self, call: &T, key: (Sym, usize)) -> Vec<usize> {
        match call.args().first() {
            Some(first) if first.is_ground() => {
                let indexed = self
                    .by_first_arg
                    .get(&(key, first.clone()))
                    .map_or(&[][..], Vec::as_slice);
                let open = self.first_arg_open.get(&key).map_or(&[][..], Vec::as_slice);
                let mut ids: Vec<usize> = indexed.iter().chain(open).copied().collect();
                ids.sort_unstable();
                ids.dedup();
                ids
            }
            _ => self.by_predicate.get(&key).cloned().unwrap_or_default(),
        }
    }

    /// Records one solution of a clause body: the ground head as an answer, and its rule.
    #[allow(clippy::too_many_arguments)]
    fn record(
        &mut self,
        table_idx: usize,
        clause_idx: usize,
        clause: &LoweredClause,
        offset: u32,
        head_idx: usize,
        head: &T,
        state: State,
    ) -> bool {
        let ground_head = state.subst.resolve(head);
        if !ground_head.is_ground() {
            let text = self.text(&ground_head);
            self.error(
                Code::NonGroundQuery,
                clause.span,
                format!("clause derives the non-ground atom `{text}`"),
                Some("every head variable must be bound by the body".to_string()),
            );
            return false;
        }
        let instance: Vec<T> = (0..clause.n_vars)
            .map(|v| state.subst.resolve(&T::Var(offset + v)))
            .collect();
        let atom = self.intern_atom(ground_head.clone());
        let span = clause.span;
        let choice = match &clause.head {
            ClauseHead::Atom { prob: None, .. } => None,
            ClauseHead::Atom {
                prob: Some(prob), ..
            } => {
                let Some(p) = self.probability(&state.subst.resolve(&prob.shift(offset)), span)
                else {
                    return false;
                };
                if p >= 1.0 {
                    None
                } else {
                    let name = self.text(&ground_head);
                    Some((
                        self.choice(clause_idx, instance, vec![1.0 - p, p], name, span),
                        1,
                    ))
                }
            }
            ClauseHead::Disjunction(alternatives) => {
                let mut probs = Vec::with_capacity(alternatives.len() + 1);
                for (prob, _) in alternatives {
                    let Some(p) = self.probability(&state.subst.resolve(&prob.shift(offset)), span)
                    else {
                        return false;
                    };
                    probs.push(p);
                }
                let rest = 1.0 - probs.iter().sum::<f64>();
                if rest < -1e-9 {
                    self.error(
                        Code::DisjunctionMassAboveOne,
                        span,
                        "annotated disjunction has probability mass above 1".to_string(),
                        None,
                    );
                    return false;
                }
                probs.push(rest.max(0.0));
                let names: Vec<String> = alternatives
                    .iter()
                    .map(|(_, atom)| self.text(&state.subst.resolve(&atom.shift(offset))))
                    .collect();
                Some((
                    self.choice(clause_idx, instance, probs, names.join("; "), span),
                    head_idx as u32,
                ))
            }
            ClauseHead::Distribution { dist, .. } => {
                let dist_term = state.subst.resolve(&dist.shift(offset));
                let Some(dist) = self.distribution(&dist_term, span) else {
                    return false;
                };
                let entry = self
                    .random_vars
                    .entry(atom)
                    .or_insert_with(|| (dist.clone(), BTreeSet::new(), span));
                if entry.0 != dist {
                    let text = term::term_text(&self.interner, &ground_head);
                    self.error(
                        Code::Unsupported,
                        span,
                        format!("`{text}` has two different distributions"),
                        Some("a random variable must be defined by one distributional clause instance".to_string()),
                    );
                }
                if let Some(entry) = self.random_vars.get_mut(&atom) {
                    entry.1.insert(state.lits.clone());
                }
                None
            }
        };
        self.rules
            .entry(atom)
            .or_default()
            .insert((state.lits, choice, span));
        let Some(table) = self.tables.get_mut(table_idx) else {
            return false;
        };
        if table.answer_set.insert(atom) {
            table.answers.push(atom);
            true
        } else {
            false
        }
    }

    fn choice(
        &mut self,
        clause_idx: usize,
        instance: Vec<T>,
        probs: Vec<f64>,
        name: String,
        span: Span,
    ) -> u32 {
        let key = (clause_idx, instance);
        if let Some(&id) = self.choice_index.get(&key) {
            return id;
        }
        let id = self.choices.len() as u32;
        self.choices.push(Choice { probs, name, span });
        self.choice_index.insert(key, id);
        id
    }

    fn probability(&mut self, term: &T, span: Span) -> Option<f64> {
        match builtins::eval(&self.interner, term, &|_| false) {
            Ok(value) => {
                let p = value.as_f64();
                if (0.0..=1.0).contains(&p) {
                    Some(p)
                } else {
                    self.error(
                        Code::ProbabilityOutOfRange,
                        span,
                        format!("probability {p} is outside [0, 1]"),
                        None,
                    );
                    None
                }
            }
            Err(_) => {
                let text = self.text(term);
                self.error(
                    Code::NonNumericProbability,
                    span,
                    format!("probability `{text}` is not a number"),
                    None,
                );
                None
            }
        }
    }

    fn param(&mut self, term: &T, span: Span) -> Option<Param> {
        match builtins::eval(&self.interner, term, &|_| false) {
            Ok(value) => Some(Param::Const(value.as_f64())),
            Err(_) => {
                let text = self.text(term);
                self.error(
                    Code::MonteCarloEstimate,
                    span,
                    format!("distribution parameter `{text}` is not a number"),
                    Some("parameters that are random variables are not supported yet".to_string()),
                );
                None
            }
        }
    }

    fn distribution(&mut self, term: &T, span: Span) -> Option<Dist> {
        let (name, args) = match term {
            T::Compound(functor, args) => (self.interner.name(*functor).to_string(), args.clone()),
            _ => return None,
        };
        let mut params = Vec::new();
        for arg in args.iter() {
            params.push(self.param(arg, span)?);
        }
        let invalid = |p: &Param, ok: fn(f64) -> bool| matches!(p, Param::Const(v) if !ok(*v));
        let dist = match (name.as_str(), params.as_slice()) {
            ("normal", [mu, sigma]) if !invalid(sigma, |s| s > 0.0) => Dist::Normal(*mu, *sigma),
            ("uniform", [Param::Const(a), Param::Const(b)]) if a < b => {
                Dist::Uniform(Param::Const(*a), Param::Const(*b))
            }
            ("beta", [a, b]) if !invalid(a, |v| v > 0.0) && !invalid(b, |v| v > 0.0) => {
                Dist::Beta(*a, *b)
            }
            ("exponential", [rate]) if !invalid(rate, |v| v > 0.0) => Dist::Exponential(*rate),
            _ => {
                let text = self.text(term);
                self.error(
                    Code::InvalidDistributionParameter,
                    span,
                    format!("invalid distribution `{text}`"),
                    None,
                );
                return None;
            }
        };
        Some(dist)
    }

    fn input(&mut self, relation: &str, args: &[T], stat: InputStat) -> u32 {
        let relation = match crate::stdlib::MapRelation::from_name(relation) {
            Some(relation) => relation,
            None => {
                // A stdlib builtin of kind probability or normal that no StaR Map computes: a stdlib bug
                // (the stdlib test catches it), reported rather than read as some other relation.
                self.error(
                    Code::Internal,
                    Span::default(),
                    format!("internal error: the map relation `{relation}` has no implementation, please report"),
                    None,
                );
                crate::stdlib::MapRelation::Over
            }
        };
        let spec = InputSpec {
            relation,
            args: args
                .iter()
                .map(|arg| term::term_text(&self.interner, arg))
                .collect(),
            stat,
        };
        if let Some(&id) = self.input_index.get(&spec) {
            return id;
        }
        let id = self.inputs.len() as u32;
        self.inputs.push(spec.clone());
        self.input_index.insert(spec, id);
        id
    }

    /// Makes sure the random variables in a ground arithmetic term are defined (grounding their clauses).
    fn register_random(&mut self, term: &T) {
        if let Some(key) = term.functor() {
            if self.builtin_kinds.get(&key) == Some(&BuiltinKind::Normal) && term.is_ground() {
                let name = self.interner.name(key.0).to_string();
                let args = term.args().to_vec();
                let atom = self.intern_atom(term.clone());
                let mu = self.input(&name, &args, InputStat::Mean);
                let sigma = self.input(&name, &args, InputStat::Sigma);
                self.random_vars.entry(atom).or_insert_with(|| {
                    (
                        Dist::Normal(Param::Input(mu), Param::Input(sigma)),
                        BTreeSet::from([Vec::new()]),
                        Span::default(),
                    )
                });
                return;
            }
            if self.distributional.contains(&key) {
                self.table_for(term);
                return;
            }
        }
        for arg in term.args() {
            self.register_random(arg);
        }
    }

    fn solve(&mut self, goal: &Goal, states: Vec<State>) -> Vec<State> {
        if states.is_empty() || self.overflow {
            return Vec::new();
        }
        match goal {
            Goal::And(parts) => parts
                .iter()
                .fold(states, |states, part| self.solve(part, states)),
            Goal::Or(parts) => {
                let mut out = Vec::new();
                for part in parts {
                    out.extend(self.solve(part, states.clone()));
                }
                out
            }
            Goal::Not(inner, _) => {
                let mut out = Vec::new();
                for state in states {
                    let inner_states = self.solve(
                        inner,
                        vec![State {
                            subst: state.subst.clone(),
                            lits: Vec::new(),
                        }],
                    );
                    let proofs: BTreeSet<Vec<Lit>> =
                        inner_states.into_iter().map(|s| s.lits).collect();
                    if proofs.iter().any(Vec::is_empty) {
                        continue; // The negated goal certainly holds.
                    }
                    let mut next = state;
                    if !proofs.is_empty() {
                        next.lits.push(Lit::Neg(proofs.into_iter().collect()));
                    }
                    out.push(next);
                }
                out
            }
            Goal::Unify(a, b) => states
                .into_iter()
                .filter_map(|mut state| state.subst.unify(a, b).then_some(state))
                .collect(),
            Goal::NotUnify(a, b) => states
                .into_iter()
                .filter(|state| {
                    let mut probe = state.subst.clone();
                    !probe.unify(a, b)
                })
                .collect(),
            Goal::Is(lhs, rhs, span) => {
                let mut out = Vec::new();
                for mut state in states {
                    let value = state.subst.resolve(rhs);
                    let result =
                        match builtins::eval(&self.interner, &value, &|t| self.is_random(t)) {
                            Ok(number) => number.to_term(),
                            Err(EvalError::Random) => {
                                self.register_random(&value);
                                value
                            }
                            Err(error) => {
                                self.eval_error(&error, *span);
                                continue;
                            }
                        };
                    if state.subst.unify(lhs, &result) {
                        out.push(state);
                    }
                }
                out
            }
            Goal::Compare(op, lhs, rhs, span) => {
                let mut out = Vec::new();
                for mut state in states {
                    let a = state.subst.resolve(lhs);
                    let b = state.subst.resolve(rhs);
                    let ea = builtins::eval(&self.interner, &a, &|t| self.is_random(t));
                    let eb = builtins::eval(&self.interner, &b, &|t| self.is_random(t));
                    match (ea, eb) {
                        (Ok(x), Ok(y)) => {
                            if compare(*op, x.as_f64(), y.as_f64()) {
                                out.push(state);
                            }
                        }
                        (Err(e), _) | (_, Err(e)) if e != EvalError::Random => {
                            self.eval_error(&e, *span)
                        }
                        _ => {
                            self.register_random(&a);
                            self.register_random(&b);
                            let comparison = Comparison {
                                op: CompareOpKey::new(*op),
                                lhs: a,
                                rhs: b,
                            };
                            let id = match self.comparison_index.get(&comparison) {
                                Some(&id) => id,
                                None => {
                                    let id = self.comparisons.len() as u32;
                                    self.comparisons.push((comparison.clone(), *span));
                                    self.comparison_index.insert(comparison, id);
                                    id
                                }
                            };
                            state.lits.push(Lit::Compare(id));
                            out.push(state);
                        }
                    }
                }
                out
            }
            Goal::Call(term, span) => {
                let mut out = Vec::new();
                for state in states {
                    out.extend(self.call(term, *span, state));
                }
                out
            }
        }
    }

    fn eval_error(&mut self, error: &EvalError, span: Span) {
        let (code, message) = match error {
            EvalError::Unbound => (
                Code::NonGroundQuery,
                "arithmetic on a variable without a value".to_string(),
            ),
            EvalError::NotNumeric(term) => (
                Code::NonNumericComparison,
                format!("`{}` is not a number", self.text(term)),
            ),
            EvalError::Undefined(what) => (
                Code::NonNumericComparison,
                format!("arithmetic is undefined here: {what}"),
            ),
            EvalError::Random => return,
        };
        self.error(code, span, message, None);
    }

    fn call(&mut self, term: &T, span: Span, state: State) -> Vec<State> {
        let goal = state.subst.resolve(term);
        let Some((sym, arity)) = goal.functor() else {
            self.error(
                Code::NonGroundQuery,
                span,
                "a goal is a variable without a value".to_string(),
                None,
            );
            return Vec::new();
        };
        // A distributional predicate or a `normal` builtin names a random variable, not a truth value.
        if self.is_random(&goal) {
            let text = self.text(&goal);
            self.error(
                Code::InvalidGoal,
                span,
                format!("`{text}` is a random variable, not a goal"),
                Some(format!("compare it with a number, e.g. `{text} > 1.0`")),
            );
            return Vec::new();
        }
        if !self.by_predicate.contains_key(&(sym, arity)) {
            if self.builtin_kinds.get(&(sym, arity)) == Some(&BuiltinKind::Probability) {
                if !goal.is_ground() {
                    let text = self.text(&goal);
                    self.error(
                        Code::NonGroundQuery,
                        span,
                        format!("`{text}` must be ground when it runs"),
                        None,
                    );
                    return Vec::new();
                }
                let name = self.interner.name(sym).to_string();
                let args = goal.args().to_vec();
                let input = self.input(&name, &args, InputStat::Probability);
                let atom = self.intern_atom(goal);
                self.input_facts.insert(atom, input);
                let mut next = state;
                next.lits.push(Lit::Pos(atom));
                return vec![next];
            }
            let name = self.interner.name(sym).to_string();
            let args = goal.args().to_vec();
            return match builtins::call(&mut self.interner, &name, &args, &state.subst) {
                Some(Ok(substs)) => substs
                    .into_iter()
                    .map(|subst| State {
                        subst,
                        lits: state.lits.clone(),
                    })
                    .collect(),
                Some(Err(BuiltinError::Instantiation(what))) => {
                    self.error(Code::NonGroundQuery, span, what.to_string(), None);
                    Vec::new()
                }
                Some(Err(BuiltinError::TooMany)) => {
                    self.error(
                        Code::GroundingLimit,
                        span,
                        "a builtin call has too many solutions".to_string(),
                        None,
                    );
                    Vec::new()
                }
                // Unknown predicate: the checker reports it; here it simply has no solutions.
                None => Vec::new(),
            };
        }
        let table_idx = self.table_for(&goal);
        let needs_evaluation = self
            .tables
            .get(table_idx)
            .is_some_and(|t| t.evaluated_pass != self.pass && !t.on_stack);
        if needs_evaluation {
            // Evaluate a called table now, so that its answers are there for this call.
            let saved_delta = self.delta.take();
            self.evaluate(table_idx);
            self.delta = saved_delta;
        }
        let from = match self.delta {
            Some((delta_table, start)) if delta_table == table_idx => start,
            _ => 0,
        };
        let answers = self
            .tables
            .get(table_idx)
            .map(|t| t.answers.get(from..).unwrap_or(&[]).to_vec())
            .unwrap_or_default();
        let mut out = Vec::new();
        for answer in answers {
            let Some(atom_term) = self.atoms.get(answer as usize).cloned() else {
                continue;
            };
            let mut next = state.clone();
            if next.subst.unify(&goal, &atom_term) {
                next.lits.push(Lit::Pos(answer));
                out.push(next);
            }
        }
        out
    }
}

/// `a op b` on numbers.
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

/// Positive calls of `key` in a body (calls under negation are not counted: they cannot be recursive in a
/// stratified program). A disjunction head counts its first predicate only, so such clauses with several
/// head predicates are treated conservatively by the caller (re-run in full).
fn count_positive_calls(goal: &Goal, key: (Sym, usize)) -> usize {
    match goal {
        Goal::Call(term, _) => usize::from(term.functor() == Some(key)),
        Goal::And(parts) | Goal::Or(parts) => parts
            .iter()
            .map(|part| count_positive_calls(part, key))
            .sum(),
        _ => 0,
    }
}

fn count_vars(term: &T) -> u32 {
    match term {
        T::Var(var) => var + 1,
        T::Compound(_, args) => args.iter().map(count_vars).max().unwrap_or(0),
        _ => 0,
    }
}

impl Goal {
    /// The goal with every variable shifted by `offset`.
    fn shifted(&self, offset: u32) -> Goal {
        match self {
            Goal::Call(term, span) => Goal::Call(term.shift(offset), *span),
            Goal::Not(inner, span) => Goal::Not(Box::new(inner.shifted(offset)), *span),
            Goal::And(parts) => Goal::And(parts.iter().map(|p| p.shifted(offset)).collect()),
            Goal::Or(parts) => Goal::Or(parts.iter().map(|p| p.shifted(offset)).collect()),
            Goal::Compare(op, a, b, span) => {
                Goal::Compare(*op, a.shift(offset), b.shift(offset), *span)
            }
            Goal::Is(a, b, span) => Goal::Is(a.shift(offset), b.shift(offset), *span),
            Goal::Unify(a, b) => Goal::Unify(a.shift(offset), b.shift(offset)),
            Goal::NotUnify(a, b) => Goal::NotUnify(a.shift(offset), b.shift(offset)),
        }
    }
}
