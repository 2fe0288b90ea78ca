//! From the ground program to propositional formulas: one formula per ground atom over the probabilistic
//! choices, the probabilistic builtins and the interval variables of the continuous random variables.
//!
//! An atom holds when one of its rules fires: the rule's choice takes the rule's value and every body
//! literal holds. Positive recursion is handled as ProbLog does, by the least model: an atom is true when it
//! has a derivation that does not use itself, so while building the formula of `a`, a call of `a` inside its
//! own derivation is false (the cycle is cut). A formula that was built with a cut of an atom further up
//! the stack depends on that context and is not memoised; every other formula is memoised per atom. Negation
//! (stratified, checked before) builds the negated atom's formula in an empty context.

use super::continuous::Continuous;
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
    stack: Vec<AtomId>,
}

impl<'a> FormulaBuilder<'a> {
    pub fn new(
        program: &'a GroundProgram,
        arena: FormulaArena,
        continuous: Continuous,
    ) -> FormulaBuilder<'a> {
        FormulaBuilder {
            program,
            arena,
            continuous,
            choice_vars: HashMap::new(),
            input_vars: HashMap::new(),
            memo: HashMap::new(),
            stack: Vec::new(),
        }
    }

    /// The formula of a ground atom, in an empty context.
    pub fn atom(&mut self, atom: AtomId) -> FormulaId {
        let saved = std::mem::take(&mut self.stack);
        let (formula, _) = self.atom_in_context(atom);
        self.stack = saved;
        formula
    }

    /// Returns the formula and the lowest stack depth of a cut it depends on (`usize::MAX`: none).
    fn atom_in_context(&mut self, atom: AtomId) -> (FormulaId, usize) {
        if let Some(&formula) = self.memo.get(&atom) {
            return (formula, usize::MAX);
        }
        if let Some(depth) = self.stack.iter().position(|&a| a == atom) {
            return (self.arena.fls(), depth);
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
            return (formula, usize::MAX);
        }
        let depth = self.stack.len();
        self.stack.push(atom);
        let mut lowest_cut = usize::MAX;
        let mut alternatives = Vec::new();
        let rules = self.program.rules.get(&atom).cloned().unwrap_or_default();
        for rule in &rules {
            let mut parts = Vec::with_capacity(rule.body.len() + 1);
            if let Some((choice, value)) = rule.choice {
                let var = self.choice_var(choice);
                parts.push(self.arena.value(var, value));
            }
            for lit in &rule.body {
                let (formula, cut) = self.lit(lit);
                lowest_cut = lowest_cut.min(cut);
                parts.push(formula);
            }
            alternatives.push(self.arena.and(parts));
        }
        self.stack.pop();
        let formula = self.arena.or(alternatives);
        // A cut of this atom itself is resolved here; cuts further up make the formula context-dependent.
        if lowest_cut >= depth {
            self.memo.insert(atom, formula);
            (formula, usize::MAX)
        } else {
            (formula, lowest_cut)
        }
    }

    fn lit(&mut self, lit: &Lit) -> (FormulaId, usize) {
        match lit {
            Lit::Pos(atom) => self.atom_in_context(*atom),
            Lit::Neg(proofs) => {
                let any = self.proofs(proofs);
                (self.arena.not(any), usize::MAX)
            }
            Lit::Compare(id) => {
                let Some(formula) = self.continuous.comparison(*id) else {
                    return (self.arena.fls(), usize::MAX);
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
                (self.arena.and(parts), usize::MAX)
            }
        }
    }

    /// "One of these proofs holds", built in an empty context: negated goals and the definedness of random
    /// variables belong to lower strata, so no cut of the current derivation applies to them.
    fn proofs(&mut self, proofs: &[Vec<Lit>]) -> FormulaId {
        let saved = std::mem::take(&mut self.stack);
        let mut alternatives = Vec::with_capacity(proofs.len());
        for proof in proofs {
            let mut parts = Vec::with_capacity(proof.len());
            for lit in proof {
                let (formula, _) = self.lit(lit);
                parts.push(formula);
            }
            alternatives.push(self.arena.and(parts));
        }
        self.stack = saved;
        self.arena.or(alternatives)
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
