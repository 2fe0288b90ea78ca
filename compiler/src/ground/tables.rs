//! The tables of the grounder: one per call variant of a user predicate. `index` builds the first-argument
//! clause index; `table_for` finds or creates the table of a call; `evaluate` runs a table's clauses to a
//! fixpoint, semi-naively for clauses that call their own predicate once (only the new answers are joined).

use super::solve::count_vars;
use super::*;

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
            answer_set: BTreeSet::new(),
            evaluated_pass: 0,
            on_stack: false,
        });
        self.table_index.insert(key, self.tables.len() - 1);
        self.tables.len() - 1
    }

    /// Re-evaluates one table against the current answers; true when it gained answers.
    /// Evaluates one table to a local fixpoint: once in full, then again (semi-naively: a clause that calls
    /// its own predicate once joins only the answers new since the previous round) while it gains answers.
    /// A recursive predicate thus closes within one pass instead of gaining one level per pass.
    pub(super) fn evaluate(&mut self, table_idx: usize) -> bool {
        let Some(table) = self.tables.get_mut(table_idx) else {
            return false;
        };
        table.evaluated_pass = self.pass;
        table.on_stack = true;
        let saved_delta = self.delta.take();
        // The working states of this table's clauses are charged to its predicate.
        let saved_current = std::mem::replace(&mut self.budget.current, table.call.functor());
        let mut gained_any = false;
        let mut delta_start = None;
        let mut watch = super::budget::RoundWatch::default();
        loop {
            let before = self.tables.get(table_idx).map_or(0, |t| t.answers.len());
            let gained = self.evaluate_once(table_idx, delta_start);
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
            delta_start = Some(before);
        }
        self.delta = saved_delta;
        self.budget.current = saved_current;
        if let Some(table) = self.tables.get_mut(table_idx) {
            table.on_stack = false;
        }
        if gained_any {
            self.grew_in_pass.insert(table_idx);
        }
        gained_any
    }

    /// One round over the clauses. With `delta_start`, only clauses that call their own predicate run,
    /// semi-naively: every join uses at least one of this table's answers from `delta_start` on.
    pub(super) fn evaluate_once(&mut self, table_idx: usize, delta_start: Option<usize>) -> bool {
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
            let runs: Vec<Option<Delta>> = match delta_start {
                None => vec![None],
                Some(start) => (0..self_calls)
                    .map(|new_at| {
                        Some(Delta {
                            table: table_idx,
                            start,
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
