//! Solving a clause body: goals run left to right over a set of states (a substitution and the literals
//! gathered so far); user predicates are answered from their tables, builtins and arithmetic run now,
//! comparisons on random variables stay symbolic.

use super::*;

impl Grounder<'_> {
    pub(super) fn solve(&mut self, goal: &Goal, states: Vec<State>) -> Vec<State> {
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
                            Ok(number) => number.stored().to_term(),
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
                            if compare_numbers(*op, x, y) {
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
                self.set_window(*span);
                let mut out = Vec::new();
                let mut checked = 0;
                for state in states {
                    out.extend(self.call(term, *span, state));
                    // A body multiplying its states (nested `between/3`) is stopped before they are all
                    // built; checked every few thousand states, so the common case costs nothing.
                    if out.len() >= checked + STATES_PER_CHECK {
                        checked = out.len();
                        let state_bytes = out.first().map_or(0, State::heap_bytes);
                        if !self.budget.admit_states(out.len(), state_bytes) {
                            self.overflow = true;
                            return Vec::new();
                        }
                    }
                }
                out
            }
        }
    }

    /// Under a semi-naive run, what the call goal at `span` reads of the table it resolves to: the new
    /// answers at the run's self call, the old ones before it, all of them after it (and elsewhere).
    fn set_window(&mut self, span: Span) {
        let Some(delta) = self.delta else {
            return;
        };
        let position = self
            .self_calls
            .get(delta.clause)
            .and_then(|spans| spans.iter().position(|s| *s == span));
        let window = match position {
            Some(at) if at < delta.new_at => Window::Old,
            Some(at) if at == delta.new_at => Window::New,
            _ => Window::All,
        };
        if let Some(delta) = self.delta.as_mut() {
            delta.window = window;
        }
    }

    /// `call(G, A1, ..., An)` and `once(G)` as the goal they call: `G` with the extra arguments appended,
    /// read as a body (so `call((a, \+ b))` is a conjunction with a negation). `None`: not a meta-call.
    fn meta_call(&mut self, goal: &T, span: Span) -> Option<Goal> {
        let (sym, arity) = goal.functor()?;
        let name = self.interner.name(sym);
        if !((name == "call" && (1..=8).contains(&arity)) || (name == "once" && arity == 1)) {
            return None;
        }
        let (target, extra) = goal.args().split_first()?;
        let called = match (target, extra) {
            (_, []) => target.clone(),
            (T::Atom(functor), _) => T::Compound(*functor, extra.iter().cloned().collect()),
            (T::Compound(functor, args), _) => {
                T::Compound(*functor, args.iter().chain(extra).cloned().collect())
            }
            _ => target.clone(),
        };
        Some(self.goal_of_term(&called, span))
    }

    /// A term called as a goal, read as a clause body would be.
    pub(super) fn goal_of_term(&mut self, term: &T, span: Span) -> Goal {
        let Some((sym, arity)) = term.functor() else {
            return Goal::Call(term.clone(), span);
        };
        let name = self.interner.name(sym).to_string();
        let args = term.args();
        match (name.as_str(), args) {
            ("," | ";", [a, b]) => {
                let parts = vec![self.goal_of_term(a, span), self.goal_of_term(b, span)];
                if name == "," {
                    Goal::And(parts)
                } else {
                    Goal::Or(parts)
                }
            }
            ("\\+" | "not", [inner]) => Goal::Not(Box::new(self.goal_of_term(inner, span)), span),
            ("is", [a, b]) => Goal::Is(a.clone(), b.clone(), span),
            ("=", [a, b]) => Goal::Unify(a.clone(), b.clone()),
            ("\\=", [a, b]) => Goal::NotUnify(a.clone(), b.clone()),
            ("\\==", [a, b]) => {
                let same = T::Compound(
                    self.interner.intern("=="),
                    std::rc::Rc::from(vec![a.clone(), b.clone()]),
                );
                Goal::Not(Box::new(Goal::Call(same, span)), span)
            }
            (op, [a, b]) if CompareOp::parse(op).is_some() && arity == 2 => {
                match CompareOp::parse(op) {
                    Some(op) => Goal::Compare(op, a.clone(), b.clone(), span),
                    None => Goal::Call(term.clone(), span),
                }
            }
            _ => Goal::Call(term.clone(), span),
        }
    }

    pub(super) fn eval_error(&mut self, error: &EvalError, span: Span) {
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

    pub(super) fn call(&mut self, term: &T, span: Span, state: State) -> Vec<State> {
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
            let state = match self.reflect(&goal, span, state) {
                Ok(out) => return out,
                Err(state) => state,
            };
            if let Some(called) = self.meta_call(&goal, span) {
                return self.solve(&called, vec![state]);
            }
            let collecting = matches!(
                (self.interner.name(sym), arity),
                ("findall" | "all" | "all_or_none" | "aggregate_all", 3)
                    | ("forall", 2)
                    | ("aggregate", 5)
            );
            if collecting {
                return self.all_solutions(&goal, span, state).unwrap_or_default();
            }
            if self.interner.name(sym) == "subquery" && matches!(arity, 2 | 3 | 5) {
                return self.subquery(&goal, span, state);
            }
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
        if self.unfolded(&goal) {
            return self.unfold(&goal, state);
        }
        let table_idx = self.table_for(&goal);
        if self.cycles_through_subquery(table_idx, &goal) {
            return Vec::new();
        }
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
        let answers = self.windowed_answers(table_idx);
        let mut out = Vec::new();
        // The last answer takes the state itself: a body of n goals with one answer each then costs O(n),
        // not O(n^2) for copying its growing literals at every goal.
        let n_answers = answers.len();
        let mut state = Some(state);
        for (idx, answer) in answers.into_iter().enumerate() {
            let Some(atom_term) = self.atoms.get(answer as usize).cloned() else {
                continue;
            };
            let next = if idx + 1 == n_answers {
                state.take()
            } else {
                state.clone()
            };
            let Some(mut next) = next else {
                continue;
            };
            if next.subst.unify(&goal, &atom_term) {
                next.lits.push(Lit::Pos(answer));
                out.push(next);
            }
        }
        out
    }
}

/// Working states between two checks of their bytes against the budget.
const STATES_PER_CHECK: usize = 4096;

impl State {
    /// Bytes one working state holds (its substitution and its literals).
    fn heap_bytes(&self) -> usize {
        std::mem::size_of::<State>()
            + self.subst.heap_bytes()
            + self.lits.len() * std::mem::size_of::<Lit>()
    }
}

pub(super) fn count_vars(term: &T) -> u32 {
    match term {
        T::Var(var) => var + 1,
        T::Compound(_, args) => args.iter().map(count_vars).max().unwrap_or(0),
        _ => 0,
    }
}

impl Goal {
    /// The goal with every variable shifted by `offset`.
    pub(super) fn shifted(&self, offset: u32) -> Goal {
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
