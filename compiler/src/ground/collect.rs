//! All-solutions builtins, with ProbLog's meaning over probabilistic goals: `findall/3`, `all/3`,
//! `all_or_none/3`, `aggregate_all/3` (over the `findall/3` list), `forall/2` (`\+ (C, \+ A)`) and
//! `aggregate/5` (ProbLog's `library(aggregate)`, over the `all/3` answers, for aggregate heads).
//!
//! How it works. The inner goal is solved like a negated goal (its tables are complete when it runs: the
//! program is stratified through these builtins, as through negation). In one possible world the list holds
//! an element per proof of the goal that holds in it, which is what ProbLog computes (`_builtin_findall` in
//! its engine): each inner solution's literals are expanded, through the ground rules recorded so far, into
//! their proofs down to the probabilistic choices (a *branch*: a conjunction of choices, negations and
//! comparisons). A branch without a choice always holds and is always in the list; of the `k` others, every
//! one of the `2^k` selections gives one solution of the builtin: the selected branches hold, the others do
//! not, and the list is the selected values in the order they were found. Selections that cannot happen
//! (two branches sharing a choice) are kept and get probability 0, as in ProbLog. `all/3` does the same
//! over the distinct answers (template and goal variables) instead of the proofs, and fails on the empty
//! list; `all_or_none/3` gives `[]` there.
//!
//! The order of a list is the order CoCo finds the proofs (clause order, then answer order), after the
//! solutions that used no atom at all (ProbLog's formula makes those true, and sorts them first). ProbLog
//! orders the others by the index of each proof's newest node in its formula, which differs when a later
//! answer's proof only reuses nodes an earlier answer created; only `findall/3` and `bag` see the order.

use super::*;
use std::collections::HashMap;

/// Largest number of uncertain proofs one call collects: it has `2^16` possible lists.
const MAX_UNCERTAIN_PROOFS: usize = 16;
/// Largest number of proofs one inner solution expands into.
const MAX_BRANCHES: usize = 4096;

/// One proof of the inner goal: the template's value and the literals that make it hold (empty: always).
struct Branch {
    value: T,
    leaves: Vec<Lit>,
}

/// One solution of the inner goal: the template's value, its literals, the values of the goal's variables.
type Solution = (T, Vec<Lit>, Vec<T>);

/// Why the proofs of a goal could not be listed.
enum Unlistable {
    /// An atom whose proofs go through itself: ProbLog's list of proofs is not defined there.
    Cycle(AtomId),
    TooMany,
}

/// The aggregate functions of ProbLog's `library(aggregate)` (`sum<V>`, ...).
#[derive(Clone, Copy, PartialEq, Eq)]
enum AggregateFn {
    Sum,
    Avg,
    Min,
    Max,
}

/// What a collecting builtin makes of the list of values.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Finish {
    List,
    Count,
    Sum,
    Max,
    Min,
    Set,
}

impl Grounder<'_> {
    /// Runs a collecting builtin; `None` when `goal` is not one.
    pub(super) fn all_solutions(
        &mut self,
        goal: &T,
        span: Span,
        state: State,
    ) -> Option<Vec<State>> {
        let (sym, _) = goal.functor()?;
        let name = self.interner.name(sym).to_string();
        let args = goal.args().to_vec();
        Some(match (name.as_str(), args.as_slice()) {
            ("forall", [condition, action]) => {
                let condition = self.goal_of_term(condition, span);
                let action = self.goal_of_term(action, span);
                let counterexample = Goal::And(vec![condition, Goal::Not(Box::new(action), span)]);
                self.solve(&Goal::Not(Box::new(counterexample), span), vec![state])
            }
            ("findall", [template, inner, result]) => {
                self.findall(template, inner, result, Finish::List, span, state)
            }
            ("all" | "all_or_none", [template, inner, result]) => {
                self.all(template, inner, result, name == "all_or_none", span, state)
            }
            ("aggregate_all", [spec, inner, result]) => {
                let spec_name = spec.functor().map(|(s, n)| (self.interner.name(s), n));
                let (finish, template) = match (spec_name, spec.args()) {
                    (Some(("count", 0)), _) => (Finish::Count, T::Atom(sym)),
                    (Some(("count", 1)), [t]) => (Finish::Count, t.clone()),
                    (Some(("sum", 1)), [t]) => (Finish::Sum, t.clone()),
                    (Some(("max", 1)), [t]) => (Finish::Max, t.clone()),
                    (Some(("min", 1)), [t]) => (Finish::Min, t.clone()),
                    (Some(("bag", 1)), [t]) => (Finish::List, t.clone()),
                    (Some(("set", 1)), [t]) => (Finish::Set, t.clone()),
                    _ => {
                        let text = self.text(spec);
                        self.error(
                            Code::Unsupported,
                            span,
                            format!("`aggregate_all({text}, ...)` is not supported"),
                            Some("the aggregates are `count`, `sum(E)`, `max(E)`, `min(E)`, `bag(E)` and `set(E)`".to_string()),
                        );
                        return Some(Vec::new());
                    }
                };
                self.findall(&template, inner, result, finish, span, state)
            }
            ("aggregate", [function, var, group, body, result]) => {
                self.aggregate(function, var, group, body, result, span, state)
            }
            _ => return None,
        })
    }

    /// ProbLog's `aggregate/5` (`library(aggregate)`), which an aggregate head `p(G, sum<V>) :- Body.`
    /// calls (classify.rs): the distinct answers of `Body`, as `all/3` finds them, grouped by the
    /// group's value in the order found; in each possible world, every group with an answer that holds
    /// gives `(Group, F(Values))`, the values of its answers that hold. ProbLog selects among all the
    /// answers at once and then enumerates the groups; a group's result depends on its own answers
    /// only, so the selections are made per group, which gives the same probabilities with `2^k`
    /// selections for a group of `k` uncertain answers instead of `2^n` for all of them.
    #[allow(clippy::too_many_arguments)]
    fn aggregate(
        &mut self,
        function: &T,
        var: &T,
        group: &T,
        body: &T,
        result: &T,
        span: Span,
        state: State,
    ) -> Vec<State> {
        let Some(function) = self.aggregate_function(function, span) else {
            return Vec::new();
        };
        let comma = self.interner.intern(",");
        let template = T::Compound(comma, std::rc::Rc::from(vec![group.clone(), var.clone()]));
        let Some(solutions) = self.inner_solutions(&template, body, span, &state) else {
            return Vec::new();
        };
        // Each group's distinct answers (value, goal variables, proofs), groups and answers in the
        // order found.
        type Answer = (T, Vec<T>, Vec<Vec<Lit>>);
        let mut groups: Vec<(T, Vec<Answer>)> = Vec::new();
        for (pair, lits, key) in solutions {
            let [group_value, value] = pair.args() else {
                continue;
            };
            let index = match groups.iter().position(|(g, _)| g == group_value) {
                Some(index) => index,
                None => {
                    groups.push((group_value.clone(), Vec::new()));
                    groups.len() - 1
                }
            };
            let Some((_, answers)) = groups.get_mut(index) else {
                continue;
            };
            match answers
                .iter_mut()
                .find(|answer| answer.0 == *value && answer.1 == key)
            {
                Some(answer) => answer.2.push(lits),
                None => answers.push((value.clone(), key, vec![lits])),
            }
        }
        let mut out = Vec::new();
        let mut certain = HashMap::new();
        for (group_value, answers) in groups {
            let mut start = state.clone();
            if !start.subst.unify(group, &group_value) {
                continue;
            }
            let branches = answers
                .into_iter()
                .map(|(value, _, proofs)| self.answer_branch(value, proofs, &mut certain))
                .collect();
            let finish = |grounder: &mut Self, values: Vec<T>| {
                let value = grounder.aggregate_value(function, values, span)?;
                Some(T::Compound(
                    comma,
                    std::rc::Rc::from(vec![group_value.clone(), value]),
                ))
            };
            out.extend(self.selections(branches, result, &finish, false, span, start));
        }
        out
    }

    /// The aggregate function of `F<V>`: the ones ProbLog's `library(aggregate)` defines.
    fn aggregate_function(&mut self, function: &T, span: Span) -> Option<AggregateFn> {
        let name = match function {
            T::Atom(sym) => self.interner.name(*sym),
            _ => "",
        };
        let found = match name {
            "sum" => AggregateFn::Sum,
            "avg" => AggregateFn::Avg,
            "min" => AggregateFn::Min,
            "max" => AggregateFn::Max,
            _ => {
                let text = self.text(function);
                self.error(
                    Code::Unsupported,
                    span,
                    format!("the aggregate `{text}<_>` is not one of ProbLog's"),
                    Some(
                        "ProbLog's library(aggregate) defines `sum`, `avg`, `min` and `max`"
                            .to_string(),
                    ),
                );
                return None;
            }
        };
        Some(found)
    }

    /// `F(Values)` as ProbLog's `library(aggregate)` clauses compute it: `sum` adds with `is` from the
    /// integer 0, `avg` is that sum `/` the count (a float), `min` keeps the first of equal values and
    /// `max` the last (its clauses compare with `<` and `>=`), both the element as it is.
    fn aggregate_value(&mut self, function: AggregateFn, values: Vec<T>, span: Span) -> Option<T> {
        let mut numbers = Vec::with_capacity(values.len());
        for value in &values {
            match builtins::eval(&self.interner, value, &|_| false) {
                Ok(number) => numbers.push(number),
                Err(error) => {
                    self.eval_error(&error, span);
                    return None;
                }
            }
        }
        let step = |grounder: &mut Self, op: &str, a: builtins::Num, b: builtins::Num| {
            match arithmetic::apply(op, &[a, b]) {
                Some(Ok(value)) => Some(value.stored()),
                Some(Err(error)) => {
                    grounder.eval_error(&error, span);
                    None
                }
                None => None,
            }
        };
        match function {
            AggregateFn::Sum | AggregateFn::Avg => {
                let mut total = builtins::Num::Int(0);
                for &number in &numbers {
                    total = step(self, "+", total, number)?;
                }
                if function == AggregateFn::Avg {
                    total = step(self, "/", total, builtins::Num::Int(numbers.len() as i64))?;
                }
                Some(total.to_term())
            }
            AggregateFn::Min | AggregateFn::Max => {
                let mut best = 0;
                for (index, number) in numbers.iter().enumerate().skip(1) {
                    let order = number.compare(*numbers.get(best)?)?;
                    let replace = match function {
                        AggregateFn::Min => order == std::cmp::Ordering::Less,
                        _ => order != std::cmp::Ordering::Less,
                    };
                    if replace {
                        best = index;
                    }
                }
                values.into_iter().nth(best)
            }
        }
    }

    /// `findall/3` and the aggregates over its list.
    fn findall(
        &mut self,
        template: &T,
        inner: &T,
        result: &T,
        finish: Finish,
        span: Span,
        state: State,
    ) -> Vec<State> {
        let Some(solutions) = self.inner_solutions(template, inner, span, &state) else {
            return Vec::new();
        };
        let mut branches = Vec::new();
        let mut certain = HashMap::new();
        // A solution that used no atom at all (builtins only, a negation of a goal without answers) is
        // true in ProbLog's formula, which sorts it before every proof that has a node.
        let (mut solutions, rest): (Vec<_>, Vec<_>) = solutions
            .into_iter()
            .partition(|(_, lits, _)| lits.is_empty());
        solutions.extend(rest);
        for (value, lits, _) in solutions {
            match self.branches_of(&lits, &mut Vec::new(), &mut certain) {
                Ok(found) => branches.extend(found.into_iter().map(|leaves| Branch {
                    value: value.clone(),
                    leaves,
                })),
                Err(why) => {
                    self.unlistable(why, inner, span);
                    return Vec::new();
                }
            }
        }
        let finish = |grounder: &mut Self, values| grounder.finish(finish, values, span);
        self.selections(branches, result, &finish, true, span, state)
    }

    /// `all/3` (`or_none`: `all_or_none/3`): one element per distinct answer of the goal.
    fn all(
        &mut self,
        template: &T,
        inner: &T,
        result: &T,
        or_none: bool,
        span: Span,
        state: State,
    ) -> Vec<State> {
        let Some(solutions) = self.inner_solutions(template, inner, span, &state) else {
            return Vec::new();
        };
        // ProbLog's answers are distinct instances of the template with the goal's variables.
        let mut groups: Vec<(T, Vec<T>, Vec<Vec<Lit>>)> = Vec::new();
        for (value, lits, key) in solutions {
            match groups.iter_mut().find(|g| g.0 == value && g.1 == key) {
                Some(group) => group.2.push(lits),
                None => groups.push((value, key, vec![lits])),
            }
        }
        let mut certain = HashMap::new();
        let branches = groups
            .into_iter()
            .map(|(value, _, proofs)| self.answer_branch(value, proofs, &mut certain))
            .collect();
        let finish = |grounder: &mut Self, values| grounder.finish(Finish::List, values, span);
        self.selections(branches, result, &finish, or_none, span, state)
    }

    /// The branch of one distinct answer with its proofs: always there when a proof is certain, else
    /// the proof, or the disjunction of the proofs (a negated negation).
    fn answer_branch(
        &mut self,
        value: T,
        proofs: Vec<Vec<Lit>>,
        certain: &mut HashMap<AtomId, bool>,
    ) -> Branch {
        let always = proofs
            .iter()
            .any(|proof| proof.iter().all(|lit| self.lit_certain(lit, certain)));
        let leaves = match (always, proofs.as_slice()) {
            (true, _) => Vec::new(),
            (false, [only]) => only.clone(),
            (false, _) => vec![Lit::Neg(vec![vec![Lit::Neg(proofs)]])],
        };
        Branch { value, leaves }
    }

    /// The inner goal's solutions: the template's value, the literals and the goal's variables of each, in
    /// the order found.
    fn inner_solutions(
        &mut self,
        template: &T,
        inner: &T,
        span: Span,
        state: &State,
    ) -> Option<Vec<Solution>> {
        let goal = self.goal_of_term(inner, span);
        let mut goal_vars = Vec::new();
        collect_vars(inner, &mut goal_vars);
        let start = State {
            subst: state.subst.clone(),
            lits: Vec::new(),
        };
        let mut solutions = Vec::new();
        for solution in self.solve(&goal, vec![start]) {
            let value = solution.subst.resolve(template);
            if !value.is_ground() {
                let text = self.text(&value);
                self.error(
                    Code::NonGroundQuery,
                    span,
                    format!("the collected term `{text}` is not ground after the goal"),
                    Some("every variable of the template must be bound by the goal".to_string()),
                );
                return None;
            }
            let key = goal_vars
                .iter()
                .map(|var| solution.subst.resolve(var))
                .collect();
            solutions.push((value, solution.lits, key));
        }
        Some(solutions)
    }

    /// One solution per selection of the uncertain branches (the certain ones are always selected).
    fn selections(
        &mut self,
        branches: Vec<Branch>,
        result: &T,
        finish: &dyn Fn(&mut Self, Vec<T>) -> Option<T>,
        allow_empty: bool,
        span: Span,
        state: State,
    ) -> Vec<State> {
        let uncertain: Vec<usize> = (0..branches.len())
            .filter(|&i| branches.get(i).is_some_and(|b| !b.leaves.is_empty()))
            .collect();
        if uncertain.len() > MAX_UNCERTAIN_PROOFS {
            self.error(
                Code::GroundingLimit,
                span,
                format!(
                    "collecting over {} uncertain proofs: 2^{} possible lists",
                    uncertain.len(),
                    uncertain.len()
                ),
                Some(format!(
                    "at most {MAX_UNCERTAIN_PROOFS} uncertain proofs can be collected in one call"
                )),
            );
            return Vec::new();
        }
        // Branches with the same literals are one node of ProbLog's formula: selecting one and not the
        // other is a contradiction it drops (other impossible selections it keeps, with probability 0).
        let canonical: Vec<Vec<Lit>> = uncertain
            .iter()
            .map(|&i| {
                let mut leaves = branches.get(i).map_or_else(Vec::new, |b| b.leaves.clone());
                leaves.sort();
                leaves.dedup();
                leaves
            })
            .collect();
        let mut out = Vec::new();
        for mask in 0u32..(1u32 << uncertain.len()) {
            let selected = |i: usize| match uncertain.iter().position(|&u| u == i) {
                Some(bit) => mask & (1 << bit) != 0,
                None => true,
            };
            let contradictory = (0..canonical.len()).any(|a| {
                (0..canonical.len()).any(|b| {
                    (mask & (1 << a) != 0) && (mask & (1 << b) == 0) && canonical[a] == canonical[b]
                })
            });
            if contradictory {
                continue;
            }
            let values: Vec<T> = branches
                .iter()
                .enumerate()
                .filter(|(i, _)| selected(*i))
                .map(|(_, b)| b.value.clone())
                .collect();
            if values.is_empty() && !allow_empty {
                continue;
            }
            let Some(value) = finish(self, values) else {
                continue;
            };
            let mut next = state.clone();
            if !next.subst.unify(result, &value) {
                continue;
            }
            for (i, branch) in branches.iter().enumerate() {
                if branch.leaves.is_empty() {
                    continue;
                }
                if selected(i) {
                    next.lits.extend(branch.leaves.iter().cloned());
                } else {
                    next.lits.push(Lit::Neg(vec![branch.leaves.clone()]));
                }
            }
            out.push(next);
        }
        out
    }

    /// The list (or its aggregate) of the selected values; `None`: no result (`max` of nothing).
    fn finish(&mut self, finish: Finish, values: Vec<T>, span: Span) -> Option<T> {
        let number =
            |grounder: &mut Self, term: &T| match builtins::eval(&grounder.interner, term, &|_| {
                false
            }) {
                Ok(value) => Some(value),
                Err(error) => {
                    grounder.eval_error(&error, span);
                    None
                }
            };
        match finish {
            Finish::List => Some(self.list(values)),
            Finish::Count => Some(T::Int(values.len() as i64)),
            Finish::Set => {
                let interner = &self.interner;
                let mut sorted = values;
                sorted.sort_by(|a, b| inspect::standard_order(interner, a, b));
                sorted.dedup();
                Some(self.list(sorted))
            }
            Finish::Sum => {
                let mut total = builtins::Num::Int(0);
                for value in &values {
                    let value = number(self, value)?;
                    total = match arithmetic::apply("+", &[total, value]) {
                        Some(Ok(sum)) => sum,
                        _ => {
                            self.eval_error(&EvalError::Undefined("the sum overflows"), span);
                            return None;
                        }
                    };
                }
                Some(total.stored().to_term())
            }
            Finish::Max | Finish::Min => {
                let mut best: Option<builtins::Num> = None;
                for value in &values {
                    let value = number(self, value)?;
                    let better = best.is_none_or(|current| {
                        let order = value.compare(current);
                        if finish == Finish::Max {
                            order == Some(std::cmp::Ordering::Greater)
                        } else {
                            order == Some(std::cmp::Ordering::Less)
                        }
                    });
                    if better {
                        best = Some(value);
                    }
                }
                best.map(|value| value.to_term())
            }
        }
    }

    fn list(&mut self, items: Vec<T>) -> T {
        let cons = self.interner.intern(".");
        let nil = T::Atom(self.interner.intern("[]"));
        items.into_iter().rev().fold(nil, |tail, item| {
            T::Compound(cons, std::rc::Rc::from(vec![item, tail]))
        })
    }

    fn unlistable(&mut self, why: Unlistable, inner: &T, span: Span) {
        let goal = self.text(inner);
        match why {
            Unlistable::Cycle(atom) => {
                let atom = self.atom_text(atom);
                self.error(
                    Code::Unsupported,
                    span,
                    format!("collecting the proofs of `{goal}`, whose atom `{atom}` depends on itself"),
                    Some("ProbLog lists one element per proof, and a cyclic atom has no finite list of proofs".to_string()),
                );
            }
            Unlistable::TooMany => self.error(
                Code::GroundingLimit,
                span,
                format!(
                    "collecting the proofs of `{goal}`: more than {MAX_BRANCHES} of one solution"
                ),
                None,
            ),
        }
    }

    pub(super) fn atom_text(&self, atom: AtomId) -> String {
        self.atoms
            .get(atom as usize)
            .map_or_else(|| "?".to_string(), |term| self.text(term))
    }

    /// The proofs of a conjunction of literals: the product of each literal's proofs.
    fn branches_of(
        &mut self,
        lits: &[Lit],
        stack: &mut Vec<AtomId>,
        certain: &mut HashMap<AtomId, bool>,
    ) -> Result<Vec<Vec<Lit>>, Unlistable> {
        let mut partial: Vec<Vec<Lit>> = vec![Vec::new()];
        for lit in lits {
            let alternatives = self.branches_of_lit(lit, stack, certain)?;
            if partial.len().saturating_mul(alternatives.len()) > MAX_BRANCHES {
                return Err(Unlistable::TooMany);
            }
            partial = partial
                .iter()
                .flat_map(|prefix| {
                    alternatives.iter().map(move |alternative| {
                        let mut joined = prefix.clone();
                        joined.extend(alternative.iter().cloned());
                        joined
                    })
                })
                .collect();
        }
        Ok(partial)
    }

    fn branches_of_lit(
        &mut self,
        lit: &Lit,
        stack: &mut Vec<AtomId>,
        certain: &mut HashMap<AtomId, bool>,
    ) -> Result<Vec<Vec<Lit>>, Unlistable> {
        let atom = match lit {
            Lit::Pos(atom) => *atom,
            // A negation that certainly fails removes the proof (ProbLog's formula has no such node).
            Lit::Neg(proofs) => {
                let fails = proofs
                    .iter()
                    .any(|proof| proof.iter().all(|lit| self.lit_certain(lit, certain)));
                return Ok(if fails {
                    Vec::new()
                } else {
                    vec![vec![lit.clone()]]
                });
            }
            Lit::Compare(_) => return Ok(vec![vec![lit.clone()]]),
        };
        if self.lit_certain(lit, certain) {
            return Ok(vec![Vec::new()]);
        }
        if self.input_facts.contains_key(&atom) {
            return Ok(vec![vec![lit.clone()]]);
        }
        if stack.contains(&atom) {
            return Err(Unlistable::Cycle(atom));
        }
        let mut rules: Vec<RuleKey> = self
            .rules
            .get(&atom)
            .map(|rules| rules.iter().cloned().collect())
            .unwrap_or_default();
        // Clause order, as ProbLog resolves them.
        rules.sort_by_key(|rule| (rule.2.file, rule.2.start));
        let only_rule = rules.len() == 1;
        stack.push(atom);
        let mut out = Vec::new();
        for (body, choice, span) in rules {
            let mut alternatives = self.branches_of(&body, stack, certain)?;
            if let Some(choice) = choice {
                let leaf = if only_rule && body.is_empty() {
                    Lit::Pos(atom)
                } else {
                    self.choice_leaf(choice, span)
                };
                for alternative in &mut alternatives {
                    alternative.push(leaf.clone());
                }
            }
            out.extend(alternatives);
            if out.len() > MAX_BRANCHES {
                stack.pop();
                return Err(Unlistable::TooMany);
            }
        }
        stack.pop();
        Ok(out)
    }

    /// The atom standing for "choice `c` takes value `v`", with that one rule.
    fn choice_leaf(&mut self, (choice, value): (u32, u32), span: Span) -> Lit {
        let functor = self.interner.intern("$choice");
        let term = T::Compound(
            functor,
            std::rc::Rc::from(vec![T::Int(i64::from(choice)), T::Int(i64::from(value))]),
        );
        let atom = self.intern_atom(term);
        self.rules
            .entry(atom)
            .or_default()
            .insert((Vec::new(), Some((choice, value)), span));
        Lit::Pos(atom)
    }

    /// Whether a literal holds in every world: an atom with a rule without a choice whose body holds
    /// in every world (ProbLog's formula simplifies such atoms to true).
    fn lit_certain(&self, lit: &Lit, certain: &mut HashMap<AtomId, bool>) -> bool {
        let Lit::Pos(atom) = lit else {
            return false;
        };
        if let Some(&known) = certain.get(atom) {
            return known;
        }
        // In progress: a cycle is not a proof.
        certain.insert(*atom, false);
        let holds = self.rules.get(atom).is_some_and(|rules| {
            rules.iter().any(|(body, choice, _)| {
                choice.is_none() && body.iter().all(|lit| self.lit_certain(lit, certain))
            })
        });
        certain.insert(*atom, holds);
        holds
    }
}

/// The variables of a term, in order of first occurrence.
fn collect_vars(term: &T, out: &mut Vec<T>) {
    match term {
        T::Var(_) if !out.contains(term) => out.push(term.clone()),
        T::Compound(_, args) => args.iter().for_each(|arg| collect_vars(arg, out)),
        _ => {}
    }
}
