//! The tables of the grounder: one per call variant of a user predicate. `index` builds the first-argument
//! clause index; `table_for` finds or creates the table of a call; `evaluate` runs a table's clauses to a
//! fixpoint, semi-naively for clauses that call their own predicate (each join takes at least one answer
//! new since the previous round). Every answer is stamped by a clock over all tables, so "new since the
//! round began" is one number that holds for every table a call can reach, not only the evaluated one.

use super::solve::count_vars;
use super::*;
use std::collections::HashSet;

impl Grounder<'_> {
    pub(super) fn index(&mut self) {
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
                let mut spans = Vec::new();
                if let (Some(body), Some(key)) = (&clause.body, key) {
                    positive_call_spans(body, key, &mut spans);
                }
                spans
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

    pub(super) fn table_for(&mut self, call: &T) -> usize {
        let key = variant_key(call);
        if let Some(&idx) = self.table_index.get(&key) {
            return idx;
        }
        if !self
            .budget
            .admit_table(&key, self.tables.len(), &self.interner)
        {
            self.overflow = true;
        }
        let n_vars = count_vars(&key);
        self.tables.push(Table {
            call: key.clone(),
            n_vars,
            answers: Vec::new(),
            stamps: Vec::new(),
            answer_set: BTreeSet::new(),
            evaluated_pass: 0,
            on_stack: false,
            depth: 0,
        });
        self.table_index.insert(key, self.tables.len() - 1);
        self.tables.len() - 1
    }

    /// Adds an answer to a table, stamped with the answer clock; true when it is new there.
    pub(super) fn add_answer(&mut self, table_idx: usize, atom: AtomId) -> bool {
        let Some(table) = self.tables.get_mut(table_idx) else {
            return false;
        };
        if !table.answer_set.insert(atom) {
            return false;
        }
        table.answers.push(atom);
        table.stamps.push(self.answer_clock);
        self.answer_clock += 1;
        true
    }

    /// The answers of a table a call reads under the current semi-naive window (all of them outside a
    /// semi-naive run): the stamps increase along the answers, so a window is a contiguous range.
    pub(super) fn windowed_answers(&self, table_idx: usize) -> Vec<AtomId> {
        let Some(table) = self.tables.get(table_idx) else {
            return Vec::new();
        };
        let boundary = |since: u64| table.stamps.partition_point(|&stamp| stamp < since);
        let range = match self.delta {
            Some(Delta {
                since,
                window: Window::Old,
                ..
            }) => 0..boundary(since),
            Some(Delta {
                since,
                window: Window::New,
                ..
            }) => boundary(since)..table.answers.len(),
            _ => 0..table.answers.len(),
        };
        table.answers.get(range).unwrap_or(&[]).to_vec()
    }

    /// Evaluates one table to a local fixpoint: once in full, then again while it gains answers,
    /// semi-naively: a clause that calls its own predicate runs once per such call, that call reading
    /// only the answers that came since the previous round began, whichever table (call variant) it
    /// resolves to (`Delta`). A recursive predicate thus closes within one pass instead of gaining one
    /// level per pass, and non-linear recursion does not repeat its old joins every round.
    pub(super) fn evaluate(&mut self, table_idx: usize) -> bool {
        let Some(table) = self.tables.get_mut(table_idx) else {
            return false;
        };
        table.evaluated_pass = self.pass;
        table.on_stack = true;
        table.depth = self.stack_depth;
        self.stack_depth += 1;
        let saved_delta = self.delta.take();
        // The working states of this table's clauses are charged to its predicate.
        let saved_current = std::mem::replace(&mut self.budget.current, table.call.functor());
        let mut gained_any = false;
        let mut since = None;
        let mut watch = super::budget::RoundWatch::default();
        loop {
            let before = self.tables.get(table_idx).map_or(0, |t| t.answers.len());
            let round_start = self.answer_clock;
            let gained = self.evaluate_once(table_idx, since);
            gained_any |= gained;
            if !gained || self.overflow {
                break;
            }
            // A recursion that never closes (counting, lists one cell longer per round) is stopped here.
            let new_answers = self
                .tables
                .get(table_idx)
                .and_then(|t| t.answers.get(before..))
                .unwrap_or(&[])
                .iter()
                .filter_map(|atom| self.atoms.get(*atom as usize));
            if !self.budget.admit_round(&mut watch, new_answers) {
                self.overflow = true;
                break;
            }
            since = Some(round_start);
        }
        self.delta = saved_delta;
        self.budget.current = saved_current;
        if let Some(table) = self.tables.get_mut(table_idx) {
            table.on_stack = false;
        }
        self.stack_depth = self.stack_depth.saturating_sub(1);
        if gained_any {
            self.grew_in_pass.insert(table_idx);
        }
        gained_any
    }

    /// One round over the clauses. With `since`, only clauses that call their own predicate run,
    /// semi-naively: every join uses at least one answer stamped from `since` on.
    pub(super) fn evaluate_once(&mut self, table_idx: usize, since: Option<u64>) -> bool {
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
            let self_calls = self.self_calls.get(clause_idx).map_or(0, Vec::len);
            // A full round runs a clause once; a semi-naive round once per self call (`Delta`), and not
            // at all without one (it gained nothing new).
            let runs: Vec<Option<Delta>> = match since {
                None => vec![None],
                Some(since) => (0..self_calls)
                    .map(|new_at| {
                        Some(Delta {
                            since,
                            clause: clause_idx,
                            new_at,
                            window: Window::All,
                        })
                    })
                    .collect(),
            };
            for run in runs {
                self.delta = run;
                gained |= self.evaluate_clause(table_idx, clause_idx, clause, &call, n_call_vars);
            }
        }
        gained
    }

    /// One run of one clause against the call of a table; true when the table gained answers.
    fn evaluate_clause(
        &mut self,
        table_idx: usize,
        clause_idx: usize,
        clause: &LoweredClause,
        call: &T,
        n_call_vars: u32,
    ) -> bool {
        let mut gained = false;
        {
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
                if !start.unify(call, &head) {
                    continue;
                }
                let start = State {
                    subst: start,
                    lits: Vec::new(),
                };
                // A deterministic clause's instances are not choices, so its partial solutions that agree
                // on what the rest of the clause reads are one (`solve_projected`).
                let deterministic = matches!(clause.head, ClauseHead::Atom { prob: None, .. });
                let states = match &clause.body {
                    Some(body) if deterministic => {
                        self.solve_projected(&body.shifted(offset), &head, start)
                    }
                    Some(body) => self.solve(&body.shifted(offset), vec![start]),
                    None => vec![start],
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

    /// Solves the conjunction of a deterministic clause's body goal by goal; after each goal, states
    /// that bind every variable the later goals and the head read to the same terms, and carry the same
    /// literals, are one state (the first is kept). They would give the same answers and the same ground
    /// rules, so this changes nothing but the work: `a :- between(1, 1000, X), between(1, 1000, Y),
    /// between(1, 1000, Z).` keeps one state per goal instead of building 10^9. (A probabilistic clause
    /// is not projected: each instance of all its variables is its own choice.)
    fn solve_projected(&mut self, body: &Goal, head: &T, start: State) -> Vec<State> {
        let Goal::And(parts) = body else {
            return self.solve(body, vec![start]);
        };
        // The last goal each variable occurs in (head variables: past the end).
        let mut last_use: BTreeMap<u32, usize> = BTreeMap::new();
        for (idx, part) in parts.iter().enumerate() {
            part.for_each_var(&mut |var| {
                last_use.insert(var, idx);
            });
        }
        for_each_term_var(head, &mut |var| {
            last_use.insert(var, usize::MAX);
        });
        let mut states = vec![start];
        for (idx, part) in parts.iter().enumerate() {
            states = self.solve(part, states);
            if states.len() < 2 || idx + 1 == parts.len() {
                continue;
            }
            let live: Vec<u32> = last_use
                .iter()
                .filter(|(_, last)| **last > idx)
                .map(|(var, _)| *var)
                .collect();
            let mut seen: HashSet<(Vec<T>, Vec<Lit>)> = HashSet::with_capacity(states.len());
            states.retain(|state| {
                let bound: Vec<T> = live
                    .iter()
                    .map(|var| state.subst.resolve(&T::Var(*var)))
                    .collect();
                seen.insert((bound, state.lits.clone()))
            });
        }
        states
    }

    /// The clauses whose head may match the call, in program order: by the first argument when the call
    /// has a ground one (so a call `edge(3, Y)` does not scan every `edge/2` fact).
    pub(super) fn candidate_clauses(&self, call: &T, key: (Sym, usize)) -> Vec<usize> {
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
}

/// The spans of the positive calls of `key` in a body, in body order (calls under negation are not
/// counted: they cannot be recursive in a stratified program). A disjunction head counts its first
/// predicate only, so such clauses with several head predicates are treated conservatively (re-run in
/// full, reading every answer).
pub(super) fn positive_call_spans(goal: &Goal, key: (Sym, usize), out: &mut Vec<Span>) {
    match goal {
        Goal::Call(term, span) if term.functor() == Some(key) => out.push(*span),
        Goal::And(parts) | Goal::Or(parts) => {
            for part in parts {
                positive_call_spans(part, key, out);
            }
        }
        _ => {}
    }
}

/// Calls `visit` with every variable of a term (an explicit stack: terms may be deep).
fn for_each_term_var(term: &T, visit: &mut impl FnMut(u32)) {
    let mut stack = vec![term];
    while let Some(node) = stack.pop() {
        match node {
            T::Var(var) => visit(*var),
            T::Compound(_, args) => stack.extend(args.iter()),
            _ => {}
        }
    }
}

impl Goal {
    /// Calls `visit` with every variable the goal mentions.
    fn for_each_var(&self, visit: &mut impl FnMut(u32)) {
        match self {
            Goal::Call(term, _) => for_each_term_var(term, visit),
            Goal::Not(inner, _) => inner.for_each_var(visit),
            Goal::And(parts) | Goal::Or(parts) => {
                for part in parts {
                    part.for_each_var(visit);
                }
            }
            Goal::Compare(_, a, b, _)
            | Goal::Is(a, b, _)
            | Goal::Unify(a, b)
            | Goal::NotUnify(a, b) => {
                for_each_term_var(a, visit);
                for_each_term_var(b, visit);
            }
        }
    }
}
