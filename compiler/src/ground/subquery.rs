//! ProbLog's `subquery/2,3,5` (`_builtin_subquery` in its engine): `subquery(G, P)` runs an exact
//! inference of `G` over the whole program while grounding and succeeds once per ground instance of `G`
//! it finds, with `P` bound to that instance's probability, a number (the clause holding it is certain);
//! `subquery(G, P, Evidence)` conditions on every goal of the list holding (each instance of a goal with
//! variables is evidence of its own); `subquery(G, P, Evidence, Semiring, Evaluator)` names ProbLog's
//! semiring and knowledge compiler, and only the exact probability ones are accepted.
//!
//! How it works. The goal and the evidence goals are solved like a negated goal (their tables are
//! complete when the subquery runs: a cycle through it is an error, below), which gives each instance's
//! proofs over the ground rules recorded so far. The atoms those proofs reach make a ground program of
//! their own (the grounding already done, nothing grounded again) with one query per instance and the
//! evidence, which goes through the knowledge compiler and the scaled arithmetic of `coco query`
//! (`compile::exact_point_values`), within the node budget and the cancel flag of the run. The
//! probability is stored as ProbLog stores it: `Constant(p)` rounds a float to 15 decimals. A goal whose
//! proofs reach a per-cell input (a map relation) or a random variable (`~`, `distance/2`) has no single
//! probability and is refused. The results of one pass are kept by the variant of the goal and the
//! evidence, so a subquery that many clause instances make is compiled once per pass.
//!
//! ProbLog's own answers, which the tests' reference outputs show: a goal without a proof has `P = 0.0`
//! (a goal with variables stays unbound: ProbLog answers the query it grounded); evidence without a
//! proof (or of probability 0) is an error (its `InconsistentEvidenceError`); a bound `P` or a goal that
//! is not callable is a call mode error; a subquery whose goal calls the clause it is in recurses without
//! end in ProbLog (`RecursionError`) and is E0402 here. ProbLog calls a conjunction goal an unknown
//! clause (`','/2`); CoCo reads it as a body.

use super::*;
use crate::circuit::Scaled;

/// The semirings whose values are the probabilities CoCo computes: ProbLog's default `prob`, and
/// `logprob`, the same probabilities computed in log space.
const PROBABILITY_SEMIRINGS: &[&str] = &["prob", "logprob"];

/// ProbLog's exact knowledge compilers (its `_evaluatables` without the approximate `kbest`): each gives
/// the same probabilities.
const EXACT_EVALUATORS: &[&str] = &["sdd", "sddx", "bdd", "nnf", "ddnnf", "fsdd", "fbdd"];

/// A goal's ground instances, in the order found, each with its proofs.
type Instances = Vec<(T, Vec<Vec<Lit>>)>;

/// One solution of a subquery: the instance of its goal (`None`: the goal stays as it is, the answer of a
/// goal with variables and no proof) and its probability, a float term.
pub(super) type SubqueryAnswer = (Option<T>, T);

impl Grounder<'_> {
    /// `subquery/2,3,5` called as `call` (resolved): one state per instance of the goal, the goal bound to
    /// it and the probability argument to its probability.
    pub(super) fn subquery(&mut self, call: &T, span: Span, state: State) -> Vec<State> {
        let args = call.args();
        let (goal, prob, evidence) = match args {
            [goal, prob] => (goal, prob, None),
            [goal, prob, evidence] | [goal, prob, evidence, _, _] => (goal, prob, Some(evidence)),
            _ => return Vec::new(),
        };
        if let [_, _, _, semiring, evaluator] = args {
            if !self.probability_semiring(semiring, evaluator, span) {
                return Vec::new();
            }
        }
        if !matches!(goal, T::Atom(_) | T::Compound(..)) {
            let text = self.text(goal);
            self.mode_error(
                span,
                format!("the goal of `subquery` is `{text}`, not a callable term"),
            );
            return Vec::new();
        }
        if !matches!(prob, T::Var(_)) {
            let text = self.text(prob);
            self.mode_error(
                span,
                format!(
                    "the probability argument of `subquery` is `{text}`, not an unbound variable"
                ),
            );
            return Vec::new();
        }
        let nil = T::Atom(self.interner.intern("[]"));
        let evidence = evidence.unwrap_or(&nil);
        let Some(evidence_goals) = self.list_items(evidence) else {
            let text = self.text(evidence);
            self.mode_error(
                span,
                format!("the evidence of `subquery` is `{text}`, not a list of goals"),
            );
            return Vec::new();
        };
        let functor = self.interner.intern("subquery");
        let key = variant_key(&T::Compound(
            functor,
            std::rc::Rc::from(vec![goal.clone(), evidence.clone()]),
        ));
        let results = match self.subquery_cache.get(&key) {
            Some(results) => results.clone(),
            None => {
                let found = self
                    .run_subquery(goal, &evidence_goals, span, &state)
                    .unwrap_or_default();
                let found = std::rc::Rc::new(found);
                self.subquery_cache.insert(key, found.clone());
                found
            }
        };
        let mut out = Vec::with_capacity(results.len());
        for (instance, probability) in results.iter() {
            let mut next = state.clone();
            let bound = instance
                .as_ref()
                .is_none_or(|instance| next.subst.unify(goal, instance));
            if bound && next.subst.unify(prob, probability) {
                out.push(next);
            }
        }
        out
    }

    /// The instances of `goal` and their probabilities given the evidence goals; `None` after an error.
    fn run_subquery(
        &mut self,
        goal: &T,
        evidence_goals: &[T],
        span: Span,
        state: &State,
    ) -> Option<Vec<SubqueryAnswer>> {
        let errors_before = self.error_count();
        let saved_floor = self.subquery_floor.replace((self.stack_depth, span));
        let saved_delta = self.delta.take();
        let mut instances = self.instances(goal, span, state);
        let mut evidence = Vec::new();
        for evidence_goal in evidence_goals {
            let found = self.instances(evidence_goal, span, state);
            if found.is_empty() {
                let text = self.text(evidence_goal);
                self.impossible_evidence(
                    span,
                    format!("the evidence `{text}` of `subquery` has no proof"),
                );
            }
            evidence.extend(found);
        }
        self.delta = saved_delta;
        self.subquery_floor = saved_floor;
        if self.overflow || self.error_count() > errors_before {
            return None;
        }
        // A goal without a proof is still answered, with probability 0, as ProbLog does (its grounding
        // answers the query itself); a goal with variables keeps them unbound.
        if instances.is_empty() && !goal.is_ground() {
            return Some(vec![(None, probability_term(0.0))]);
        }
        if instances.is_empty() {
            instances.push((goal.clone(), Vec::new()));
        }
        let relevant = match self.relevant_atoms(instances.iter().chain(&evidence)) {
            Ok(relevant) => relevant,
            Err(reason) => {
                let text = self.text(goal);
                self.error(
                    Code::Unsupported,
                    span,
                    format!("`subquery` of `{text}`, which reads {reason}: its probability is not one number"),
                    Some("a subquery is one exact inference over the program; map relations and random variables give a value per cell or per draw".to_string()),
                );
                return None;
            }
        };
        let (joints, evidence_value) =
            self.compile_subquery(&instances, &evidence, &relevant, goal.is_ground(), span)?;
        if evidence_value.is_zero() || evidence_value.to_f64() < 0.0 {
            self.impossible_evidence(
                span,
                "the evidence of `subquery` has probability 0".to_string(),
            );
            return None;
        }
        let mut results = Vec::with_capacity(joints.len());
        for (text, joint) in joints {
            let Some((instance, _)) = text
                .parse::<usize>()
                .ok()
                .and_then(|index| instances.get(index))
            else {
                continue;
            };
            let probability = joint.ratio(evidence_value).clamp(0.0, 1.0);
            results.push((Some(instance.clone()), probability_term(probability)));
        }
        Some(results)
    }

    /// The distinct instances of a goal, in the order found, with their distinct proofs.
    fn instances(&mut self, goal: &T, span: Span, state: &State) -> Instances {
        let body = self.goal_of_term(goal, span);
        let start = State {
            subst: state.subst.clone(),
            lits: Vec::new(),
        };
        let mut instances: Instances = Vec::new();
        let mut index: HashMap<T, usize> = HashMap::new();
        for solution in self.solve(&body, vec![start]) {
            let instance = solution.subst.resolve(goal);
            if !instance.is_ground() {
                let text = self.text(&instance);
                self.error(
                    Code::NonGroundQuery,
                    span,
                    format!("`subquery` found the instance `{text}`, which is not ground"),
                    Some("every variable of the goal must be bound by its proof".to_string()),
                );
                return Vec::new();
            }
            let at = *index.entry(instance.clone()).or_insert_with(|| {
                instances.push((instance, Vec::new()));
                instances.len() - 1
            });
            if let Some((_, proofs)) = instances.get_mut(at) {
                if !proofs.contains(&solution.lits) {
                    proofs.push(solution.lits);
                }
            }
        }
        instances
    }

    /// The atoms the proofs reach through the recorded rules; `Err` names the first per-cell input or
    /// random variable among them.
    fn relevant_atoms<'p>(
        &self,
        instances: impl Iterator<Item = &'p (T, Vec<Vec<Lit>>)>,
    ) -> Result<BTreeSet<AtomId>, String> {
        let mut stack: Vec<&Lit> = instances
            .flat_map(|(_, proofs)| proofs.iter().flatten())
            .collect();
        let mut seen = BTreeSet::new();
        while let Some(lit) = stack.pop() {
            match lit {
                Lit::Pos(atom) => {
                    if !seen.insert(*atom) {
                        continue;
                    }
                    if self.input_facts.contains_key(atom) {
                        return Err(format!("the map input `{}`", self.atom_text(*atom)));
                    }
                    if self.random_vars.contains_key(atom) {
                        return Err(format!("the random variable `{}`", self.atom_text(*atom)));
                    }
                    if let Some(rules) = self.rules.get(atom) {
                        stack.extend(rules.iter().flat_map(|(body, _, _)| body));
                    }
                }
                Lit::Neg(proofs) => stack.extend(proofs.iter().flatten()),
                Lit::Compare(id) => {
                    let text = self.comparisons.get(*id as usize).map_or_else(
                        || "?".to_string(),
                        |(comparison, _)| self.text(&comparison.lhs),
                    );
                    return Err(format!("a comparison of the random variable `{text}`"));
                }
            }
        }
        Ok(seen)
    }

    /// Compiles the relevant part of the program with one query per instance (an atom whose rules are its
    /// proofs, named by the instance's index) and the evidence, and evaluates it: per instance that has a
    /// derivation (every one for a ground goal), its index as text and its joint value, and the
    /// evidence's value. The grounder's atoms, names and choices are lent to the program and taken back.
    fn compile_subquery(
        &mut self,
        instances: &Instances,
        evidence: &Instances,
        relevant: &BTreeSet<AtomId>,
        ground_goal: bool,
        span: Span,
    ) -> Option<(Vec<(String, Scaled)>, Scaled)> {
        let mut rules: BTreeMap<AtomId, Vec<Rule>> = BTreeMap::new();
        for atom in relevant {
            if let Some(recorded) = self.rules.get(atom) {
                let recorded = recorded
                    .iter()
                    .map(|(body, choice, span)| Rule {
                        body: body.clone(),
                        choice: *choice,
                        span: *span,
                    })
                    .collect();
                rules.insert(*atom, recorded);
            }
        }
        let base = self.atoms.len();
        let mut atoms = std::mem::take(&mut self.atoms);
        let mut proofs_atom = |index: i64, proofs: &[Vec<Lit>], rules: &mut BTreeMap<_, _>| {
            let atom = atoms.len() as AtomId;
            atoms.push(T::Int(index));
            let bodies = proofs
                .iter()
                .map(|body| Rule {
                    body: body.clone(),
                    choice: None,
                    span,
                })
                .collect();
            rules.insert(atom, bodies);
            atom
        };
        let mut queries = Vec::with_capacity(instances.len());
        for (index, (_, proofs)) in instances.iter().enumerate() {
            let atom = proofs_atom(index as i64, proofs, &mut rules);
            queries.push(QueryResult {
                span,
                answers: vec![atom],
                negated: false,
                // An instance of a goal with variables whose formula is false is not answered.
                open: !ground_goal,
            });
        }
        let evidence = evidence
            .iter()
            .enumerate()
            .map(|(index, (_, proofs))| {
                let atom = proofs_atom(-1 - index as i64, proofs, &mut rules);
                (atom, true, span)
            })
            .collect();
        let program = GroundProgram {
            interner: std::mem::take(&mut self.interner),
            atoms,
            rules,
            choices: std::mem::take(&mut self.choices),
            input_facts: BTreeMap::new(),
            random_vars: BTreeMap::new(),
            comparisons: Vec::new(),
            inputs: Vec::new(),
            queries,
            evidence,
        };
        let mut diagnostics = Vec::new();
        let values = crate::compile::exact_point_values(
            &program,
            self.input.node_budget,
            &self.input.cancel,
            &mut diagnostics,
        );
        let GroundProgram {
            interner,
            mut atoms,
            choices,
            ..
        } = program;
        atoms.truncate(base);
        self.atoms = atoms;
        self.interner = interner;
        self.choices = choices;
        for diagnostic in diagnostics {
            if diagnostic.severity != coco_grammar::Severity::Error {
                continue;
            }
            if diagnostic.code == Code::Cancelled {
                // Reported once, as grounding stops (`over_limit_diagnostic`).
                self.budget.note_cancelled();
                self.overflow = true;
            } else if self
                .reported
                .insert((span.file, span.start, diagnostic.code))
            {
                self.diagnostics.push(diagnostic);
            }
        }
        values
    }

    /// `subquery/5`: whether the semiring and the evaluator are ProbLog's exact probability ones; E0103
    /// naming them when not.
    fn probability_semiring(&mut self, semiring: &T, evaluator: &T, span: Span) -> bool {
        let name = |grounder: &Self, term: &T| match term {
            T::Str(sym) => Some(grounder.interner.name(*sym).to_string()),
            _ => None,
        };
        match (name(self, semiring), name(self, evaluator)) {
            (Some(semiring), Some(evaluator))
                if PROBABILITY_SEMIRINGS.contains(&semiring.as_str())
                    && EXACT_EVALUATORS.contains(&evaluator.as_str()) =>
            {
                true
            }
            (Some(semiring), Some(evaluator)) => {
                self.error(
                    Code::Unsupported,
                    span,
                    format!("`subquery` with the semiring \"{semiring}\" and the evaluator \"{evaluator}\" is not supported"),
                    Some(format!(
                        "CoCo computes exact probabilities: the semiring is one of {} and the evaluator one of {} (not the approximate \"kbest\")",
                        quoted(PROBABILITY_SEMIRINGS),
                        quoted(EXACT_EVALUATORS)
                    )),
                );
                false
            }
            _ => {
                let text = format!("{}, {}", self.text(semiring), self.text(evaluator));
                self.mode_error(
                    span,
                    format!("the semiring and the evaluator of `subquery/5` are `{text}`, not two strings"),
                );
                false
            }
        }
    }

    /// E0403 at the subquery: its evidence holds in no possible world.
    fn impossible_evidence(&mut self, span: Span, message: String) {
        self.error(
            Code::ImpossibleEvidence,
            span,
            message,
            Some("no possible world agrees with the evidence; ProbLog stops with `InconsistentEvidenceError` here".to_string()),
        );
    }

    fn mode_error(&mut self, span: Span, message: String) {
        self.error(
            Code::CallMode,
            span,
            message,
            Some("ProbLog's modes: `subquery(+Goal, -P)`, `subquery(+Goal, -P, +Evidence)`, `subquery(+Goal, -P, +Evidence, +\"Semiring\", +\"Evaluator\")`".to_string()),
        );
    }

    /// The elements of a proper list; `None` for anything else.
    fn list_items(&self, list: &T) -> Option<Vec<T>> {
        let mut items = Vec::new();
        let mut rest = list;
        loop {
            match rest {
                T::Atom(sym) if self.interner.name(*sym) == "[]" => return Some(items),
                T::Compound(sym, args) if self.interner.name(*sym) == "." => {
                    let [head, tail] = &args[..] else {
                        return None;
                    };
                    items.push(head.clone());
                    rest = tail;
                }
                _ => return None,
            }
        }
    }

    /// True (and E0402 reported) when a call made inside a subquery reads a table that is being
    /// evaluated below it: the subquery's goal depends on the clause that runs it.
    pub(super) fn cycles_through_subquery(&mut self, table_idx: usize, goal: &T) -> bool {
        let Some((floor, span)) = self.subquery_floor else {
            return false;
        };
        let below = self
            .tables
            .get(table_idx)
            .is_some_and(|table| table.on_stack && table.depth < floor);
        if below {
            let text = self.text(goal);
            self.error(
                Code::NegativeCycle,
                span,
                format!("`subquery` depends on its own result: its goal calls `{text}`, which is being grounded for it"),
                Some("a subquery's goal may not depend on the clause that runs it (ProbLog recurses without end there)".to_string()),
            );
        }
        below
    }

    fn error_count(&self) -> usize {
        self.diagnostics
            .iter()
            .filter(|d| d.severity == coco_grammar::Severity::Error)
            .count()
    }
}

/// A probability as ProbLog stores it in a term (`Constant(p)` rounds a float to 15 decimals), the
/// rounding of `is/2`.
fn probability_term(probability: f64) -> T {
    builtins::Num::Float(probability).stored().to_term()
}

fn quoted(names: &[&str]) -> String {
    names
        .iter()
        .map(|name| format!("\"{name}\""))
        .collect::<Vec<_>>()
        .join(", ")
}
