//! Recording what grounding found: a clause body's solution becomes an answer of its table and a ground
//! rule with its probabilistic choice; probabilities, distribution parameters, per-cell map inputs and
//! random variables are evaluated and registered here.

use super::*;

impl Grounder<'_> {
    /// Records one solution of a clause body: the ground head as an answer, and its rule.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn record(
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
        let n_lits = state.lits.len();
        let atom_rules = self.rules.entry(atom).or_default();
        let first = atom_rules.is_empty();
        let new_rule = atom_rules.insert((state.lits, choice, span));
        if new_rule && !self.budget.admit_rule(ground_head.functor(), n_lits, first) {
            self.overflow = true;
        }
        self.add_answer(table_idx, atom)
    }

    pub(super) fn choice(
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

    pub(super) fn probability(&mut self, term: &T, span: Span) -> Option<f64> {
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

    pub(super) fn param(&mut self, term: &T, span: Span) -> Option<Param> {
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

    pub(super) fn distribution(&mut self, term: &T, span: Span) -> Option<Dist> {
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

    pub(super) fn input(&mut self, relation: &str, args: &[T], stat: InputStat) -> u32 {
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
    pub(super) fn register_random(&mut self, term: &T) {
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
}
