//! The builtins that look at the program rather than at terms: ProbLog's `clause(Head, Body)`, which
//! reads a predicate's clauses as terms (`library(cut)` indexes clauses with it), and `try_call(Goal)`,
//! a call that fails where `call/1` would be an error (`library(scope)` falls back to the global
//! predicates with it).
//!
//! `clause/2` runs during grounding like every deterministic builtin: a clause is there or not, whatever
//! its probability (`0.4::r(1, a, b).` is the clause `r(1, a, b) :- true`), as in ProbLog.
//!
//! Here too: the library predicates that are unfolded into the calling clause rather than tabled
//! (`UNFOLDED`). A table's answers are ground atoms that every call of the predicate shares, which is
//! right when an atom's truth does not depend on how it was called. `library(cut)`'s does: in
//! `cut(r(A, B))` the earlier indices are negated over the arguments the call leaves open, so
//! `cut(r(a, c))` reached from `cut(r(X, c))` and from `cut(r(A, B))` are different conditions, and
//! ProbLog (whose answers belong to their call) keeps them apart. Unfolded, each call's literals land
//! in its caller's rule.

/// The library predicates resolved inline, clause by clause, in the caller's state (`stdlib/cut.pl`).
/// Only their library clauses are unfolded: a program's own `cut/1` (without the library) is tabled.
const UNFOLDED: &[(&str, usize)] = &[("cut", 1), ("cut", 2), ("$cut_first", 3)];

use super::*;

impl Grounder<'_> {
    /// The reflection builtin `goal` names, run on `state`; the state back when `goal` is not one.
    pub(super) fn reflect(
        &mut self,
        goal: &T,
        span: Span,
        state: State,
    ) -> Result<Vec<State>, State> {
        let Some((sym, arity)) = goal.functor() else {
            return Err(state);
        };
        match (self.interner.name(sym), arity) {
            ("try_call", 1) => Ok(self.try_call(goal, span, state)),
            ("clause", 2) => Ok(self.clause(goal, span, state)),
            _ => Err(state),
        }
    }

    /// Whether this call of a user predicate is unfolded (`UNFOLDED`). A call whose first argument is a
    /// variable is tabled instead: `'$cut_first'(L, I, C)` with L open would unfold without end.
    pub(super) fn unfolded(&self, goal: &T) -> bool {
        let Some(key) = goal.functor() else {
            return false;
        };
        let name = self.interner.name(key.0);
        UNFOLDED.contains(&(name, key.1))
            && !matches!(goal.args().first(), Some(T::Var(_)))
            && self.by_predicate.get(&key).is_some_and(|clauses| {
                clauses.iter().all(|&idx| {
                    self.input
                        .clauses
                        .get(idx)
                        .is_some_and(|clause| clause.span.file == crate::library::LIBRARY_FILE)
                })
            })
    }

    /// SLD resolution of one call of an unfolded predicate: each deterministic clause whose head unifies,
    /// its body solved in the caller's state (its literals join the caller's).
    pub(super) fn unfold(&mut self, goal: &T, state: State) -> Vec<State> {
        let Some(key) = goal.functor() else {
            return Vec::new();
        };
        let input = self.input;
        let mut out = Vec::new();
        for clause_idx in self.candidate_clauses(goal, key) {
            let Some(clause) = input.clauses.get(clause_idx) else {
                continue;
            };
            let ClauseHead::Atom { prob: None, atom } = &clause.head else {
                continue;
            };
            let mut next = state.clone();
            let offset = next.subst.fresh(clause.n_vars);
            if !next.subst.unify(goal, &atom.shift(offset)) {
                continue;
            }
            match &clause.body {
                Some(body) => out.extend(self.solve(&body.shifted(offset), vec![next])),
                None => out.push(next),
            }
        }
        out
    }

    /// ProbLog's `try_call(G)`: `call(G)`, whose errors (a variable goal, a builtin called wrongly) are
    /// a failure instead; a call of an undefined predicate fails anyway. The budget's limits stay errors:
    /// they are about the whole program, not this goal. An error anywhere in the call fails the whole
    /// call, as ProbLog's exception does, also in a later pass (the error is forgotten, so that it is
    /// found again).
    fn try_call(&mut self, goal: &T, span: Span, state: State) -> Vec<State> {
        let Some(target) = goal.args().first() else {
            return Vec::new();
        };
        if target.functor().is_none() {
            return Vec::new();
        }
        let called = self.goal_of_term(target, span);
        let before = self.diagnostics.len();
        let out = self.solve(&called, vec![state]);
        let raised = self
            .diagnostics
            .split_off(before.min(self.diagnostics.len()));
        let mut failed = false;
        for diagnostic in raised {
            if diagnostic.code == Code::GroundingLimit {
                self.diagnostics.push(diagnostic);
            } else {
                failed = true;
                let key = (diagnostic.span.file, diagnostic.span.start, diagnostic.code);
                self.reported.remove(&key);
            }
        }
        if failed {
            return Vec::new();
        }
        out
    }

    /// ProbLog's `clause(Head, Body)`: for each clause of Head's predicate, in program order, Head and
    /// Body unified with a fresh copy of the clause's head and body (`true` for a fact). Each head of an
    /// annotated disjunction is a clause of its own.
    fn clause(&mut self, goal: &T, span: Span, state: State) -> Vec<State> {
        let [head, body] = goal.args() else {
            return Vec::new();
        };
        let Some(key) = head.functor() else {
            self.error(
                Code::NonGroundQuery,
                span,
                "`clause/2` needs a head with a name".to_string(),
                Some("call `clause(r(X, Y), Body)` with the predicate's name and arguments".into()),
            );
            return Vec::new();
        };
        let clause_ids = self.by_predicate.get(&key).cloned().unwrap_or_default();
        let mut out = Vec::new();
        for clause_idx in clause_ids {
            let Some(clause) = self.input.clauses.get(clause_idx) else {
                continue;
            };
            let mut fresh = state.subst.clone();
            let offset = fresh.fresh(clause.n_vars);
            let clause_body = match &clause.body {
                Some(goal) => self.goal_term(goal).shift(offset),
                None => T::Atom(self.interner.intern("true")),
            };
            let heads: Vec<&T> = match &clause.head {
                ClauseHead::Atom { atom, .. } | ClauseHead::Distribution { atom, .. } => {
                    vec![atom]
                }
                ClauseHead::Disjunction(choices) => choices.iter().map(|(_, atom)| atom).collect(),
            };
            for clause_head in heads.into_iter().filter(|atom| atom.functor() == Some(key)) {
                let mut subst = fresh.clone();
                if subst.unify(head, &clause_head.shift(offset)) && subst.unify(body, &clause_body)
                {
                    out.push(State {
                        subst,
                        lits: state.lits.clone(),
                    });
                }
            }
        }
        out
    }

    /// A clause body as the term it was written as (`(a, \+ b)`); `\==` reads back as `\+ ==`, which is
    /// what the grounder made of it.
    fn goal_term(&mut self, goal: &Goal) -> T {
        match goal {
            Goal::Call(term, _) => term.clone(),
            Goal::Not(inner, _) => {
                let inner = self.goal_term(inner);
                self.compound_term("\\+", vec![inner])
            }
            Goal::And(parts) | Goal::Or(parts) => {
                let name = if matches!(goal, Goal::And(_)) {
                    ","
                } else {
                    ";"
                };
                let mut terms: Vec<T> = parts.iter().map(|part| self.goal_term(part)).collect();
                let Some(mut joined) = terms.pop() else {
                    return T::Atom(self.interner.intern("true"));
                };
                while let Some(previous) = terms.pop() {
                    joined = self.compound_term(name, vec![previous, joined]);
                }
                joined
            }
            Goal::Compare(op, a, b, _) => {
                self.compound_term(op.as_str(), vec![a.clone(), b.clone()])
            }
            Goal::Is(a, b, _) => self.compound_term("is", vec![a.clone(), b.clone()]),
            Goal::Unify(a, b) => self.compound_term("=", vec![a.clone(), b.clone()]),
            Goal::NotUnify(a, b) => self.compound_term("\\=", vec![a.clone(), b.clone()]),
        }
    }

    fn compound_term(&mut self, name: &str, args: Vec<T>) -> T {
        T::Compound(self.interner.intern(name), std::rc::Rc::from(args))
    }
}
