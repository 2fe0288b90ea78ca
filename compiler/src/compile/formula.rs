//! From the ground program to propositional formulas: one formula per ground atom over the probabilistic
//! choices, the probabilistic builtins and the interval variables of the continuous random variables.
//!
//! An atom holds when one of its rules fires: the rule's choice takes the rule's value and every body
//! literal holds. Positive recursion has ProbLog's meaning, the least model. The positive dependency graph
//! is split into strongly connected components first (`scc.rs`): an atom outside every cycle gets the
//! disjunction of its rules, memoised per atom, so trees, chains and DAGs cost one formula node per rule.
//! The atoms of a cyclic component get their least fixpoint computed once for the whole component, as
//! reduced ordered BDDs over the component's inputs (`fixpoint.rs`), and every atom of the component is
//! then one shared formula, whatever context calls it. Negation (stratified, checked before) and the
//! definedness conditions of comparisons refer to lower strata, so they are built as ordinary formulas.

use super::bdd::BddBudgetExceeded;
use super::continuous::Continuous;
use super::fixpoint::{self, SolvedComponent};
use super::scc::{self, CyclicComponents};
use crate::ground::{AtomId, GroundProgram, Lit};
use crate::logic::{FormulaArena, FormulaId, RandomVar, VarId};
use std::collections::HashMap;

pub(crate) struct FormulaBuilder<'a> {
    pub program: &'a GroundProgram,
    pub arena: FormulaArena,
    pub continuous: Continuous,
    choice_vars: HashMap<u32, VarId>,
    input_vars: HashMap<AtomId, VarId>,
    memo: HashMap<AtomId, FormulaId>,
    cyclic: CyclicComponents,
    /// The solved fixpoint of each cyclic component, once asked for.
    solved: Vec<Option<SolvedComponent>>,
    /// Nodes a cyclic component's diagrams may use.
    pub bdd_node_budget: usize,
    /// The atoms of the first component whose fixpoint went over the budget.
    pub over_budget: Option<Vec<AtomId>>,
    /// Passed to each cyclic component's diagram manager (stops it like its node budget does).
    pub cancel: crate::Cancel,
    /// The memo and the solved components of the other comparison mode (`set_exact_mode`).
    other_mode: (HashMap<AtomId, FormulaId>, Vec<Option<SolvedComponent>>),
}

impl<'a> FormulaBuilder<'a> {
    pub fn new(
        program: &'a GroundProgram,
        arena: FormulaArena,
        continuous: Continuous,
        bdd_node_budget: usize,
    ) -> FormulaBuilder<'a> {
        let cyclic = scc::cyclic_components(program);
        let solved = (0..cyclic.components.len()).map(|_| None).collect();
        let other_solved = (0..cyclic.components.len()).map(|_| None).collect();
        FormulaBuilder {
            program,
            arena,
            continuous,
            choice_vars: HashMap::new(),
            input_vars: HashMap::new(),
            memo: HashMap::new(),
            cyclic,
            solved,
            bdd_node_budget,
            over_budget: None,
            cancel: crate::Cancel::default(),
            other_mode: (HashMap::new(), other_solved),
        }
    }

    /// Switches between the sampled forms of entangled comparisons (the default) and their exact forms.
    /// Formulas depend on the mode, so each mode keeps its own memo and solved components; variables are
    /// shared.
    pub fn set_exact_mode(&mut self, exact: bool) {
        if self.continuous.exact_mode != exact {
            self.continuous.exact_mode = exact;
            std::mem::swap(&mut self.memo, &mut self.other_mode.0);
            std::mem::swap(&mut self.solved, &mut self.other_mode.1);
        }
    }

    /// The solved cyclic components of both comparison modes whose leaves are Boolean variables, for
    /// the knowledge compiler to write out straight from their diagrams. A formula of two components
    /// (equal functions in both modes) keeps the first.
    pub fn solved_diagrams(&self) -> crate::knowledge::SolvedDiagrams {
        let mut solved = crate::knowledge::SolvedDiagrams::default();
        for component in self.solved.iter().chain(&self.other_mode.1).flatten() {
            let Some((diagram, formulas)) = component.diagram(&self.arena) else {
                continue;
            };
            let index = u32::try_from(solved.diagrams.len()).unwrap_or(u32::MAX);
            for (formula, node) in formulas {
                solved
                    .node_of_formula
                    .entry(formula)
                    .or_insert((index, node));
            }
            solved.diagrams.push(diagram);
        }
        solved
    }

    /// The formula of a ground atom.
    pub fn atom(&mut self, atom: AtomId) -> FormulaId {
        if let Some(&formula) = self.memo.get(&atom) {
            return formula;
        }
        if let Some(&input) = self.program.input_facts.get(&atom) {
            let var = match self.input_vars.get(&atom) {
                Some(&var) => var,
                None => {
                    let name = self.program.atom_text(atom);
                    let var = self
                        .arena
                        .add_var(RandomVar::boolean_input(name, crate::logic::InputId(input)));
                    self.input_vars.insert(atom, var);
                    var
                }
            };
            let formula = self.arena.boolean(var);
            self.memo.insert(atom, formula);
            return formula;
        }
        if let Some(&component) = self.cyclic.component_of.get(&atom) {
            let formula = self.cyclic_atom(component, atom);
            self.memo.insert(atom, formula);
            return formula;
        }
        let mut alternatives = Vec::new();
        let rules = self.program.rules.get(&atom).cloned().unwrap_or_default();
        for rule in &rules {
            let mut parts = Vec::with_capacity(rule.body.len() + 1);
            if let Some((choice, value)) = rule.choice {
                parts.push(self.choice_value(choice, value));
            }
            for lit in &rule.body {
                parts.push(self.lit(lit));
            }
            alternatives.push(self.arena.and(parts));
        }
        let formula = self.arena.or(alternatives);
        self.memo.insert(atom, formula);
        formula
    }

    /// The formula of an atom of a cyclic component: its least-fixpoint diagram as a formula, solving the
    /// component first when this is the first of its atoms asked for.
    fn cyclic_atom(&mut self, component: usize, atom: AtomId) -> FormulaId {
        let needs_solving = matches!(self.solved.get(component), Some(None));
        if needs_solving {
            let atoms = self
                .cyclic
                .components
                .get(component)
                .cloned()
                .unwrap_or_default();
            // A placeholder first: if a checker bug let a negated goal of this component reach back into
            // it, the inner call reads false instead of solving the component again, forever.
            if let Some(slot) = self.solved.get_mut(component) {
                *slot = Some(SolvedComponent::all_false(&atoms));
            }
            let own_order = self
                .cyclic
                .read_by_queries_only
                .get(component)
                .copied()
                .unwrap_or(false);
            let solved = match fixpoint::solve(self, &atoms, self.bdd_node_budget, own_order) {
                Ok(solved) => solved,
                Err(BddBudgetExceeded) => {
                    if self.over_budget.is_none() {
                        self.over_budget = Some(atoms.clone());
                    }
                    SolvedComponent::all_false(&atoms)
                }
            };
            if let Some(slot) = self.solved.get_mut(component) {
                *slot = Some(solved);
            }
        }
        match self.solved.get_mut(component) {
            Some(Some(solved)) => solved.formula(&mut self.arena, atom),
            _ => self.arena.fls(),
        }
    }

    pub fn lit(&mut self, lit: &Lit) -> FormulaId {
        match lit {
            Lit::Pos(atom) => self.atom(*atom),
            Lit::Neg(proofs) => {
                let any = self.proofs(proofs);
                self.arena.not(any)
            }
            Lit::Compare(id) => {
                let Some(formula) = self.continuous.comparison(*id) else {
                    return self.arena.fls();
                };
                let formula = formula.clone();
                let mut parts = Vec::new();
                for (var, values) in &formula.values {
                    let options: Vec<FormulaId> = values
                        .iter()
                        .map(|&value| self.arena.value(*var, value))
                        .collect();
                    parts.push(self.arena.or(options));
                }
                for condition in &formula.conditions {
                    parts.push(self.proofs(condition));
                }
                self.arena.and(parts)
            }
        }
    }

    /// "One of these proofs holds". Negated goals and the definedness of random variables belong to lower
    /// strata, so their atoms are never in the component that is being solved.
    fn proofs(&mut self, proofs: &[Vec<Lit>]) -> FormulaId {
        let mut alternatives = Vec::with_capacity(proofs.len());
        for proof in proofs {
            let mut parts = Vec::with_capacity(proof.len());
            for lit in proof {
                parts.push(self.lit(lit));
            }
            alternatives.push(self.arena.and(parts));
        }
        self.arena.or(alternatives)
    }

    /// "Choice `choice` takes `value`", allocating the choice's variable on first use.
    pub fn choice_value(&mut self, choice: u32, value: u32) -> FormulaId {
        let var = self.choice_var(choice);
        self.arena.value(var, value)
    }

    fn choice_var(&mut self, choice: u32) -> VarId {
        if let Some(&var) = self.choice_vars.get(&choice) {
            return var;
        }
        let (name, probs) = self.program.choices.get(choice as usize).map_or_else(
            || (String::new(), vec![1.0]),
            |c| (c.name.clone(), c.probs.clone()),
        );
        let weights = probs.into_iter().map(crate::logic::Weight::Const).collect();
        let var = self.arena.add_var(RandomVar { weights, name });
        self.choice_vars.insert(choice, var);
        var
    }
}
