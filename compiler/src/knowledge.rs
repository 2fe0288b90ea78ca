//! Top-down knowledge compilation of propositional formulas into a smooth decision-DNNF circuit.
//!
//! `compile` turns every root formula into one node of a shared [`Circuit`], memoising on the hash-consed
//! formula id, so a subformula reached twice (from two roots, or after two different conditionings that end
//! in the same residual formula) is compiled once. For a formula `f`:
//! - constants and `var = k` atoms are leaves; `!(var = k)` is the sum of the other values' indicators;
//!   a negated `and`/`or` is rewritten by De Morgan one level down;
//! - a conjunction whose children fall into variable-disjoint groups (union-find over the variables) is the
//!   product of the groups' compilations: decomposable by construction;
//! - anything else branches on the variable with the most occurrences in `f` (ties: the smallest id):
//!   `sum_k [var = k] * compile(f | var = k)`, deterministic by construction since the children carry
//!   distinct values of one variable, and made smooth by padding each child with "sum over all values"
//!   nodes for the variables the other children mention.
//!
//! Conditioning (`knowledge/condition.rs`) rebuilds only the part of `f` that mentions the variable, through
//! the arena's simplifying constructors, so residual formulas shrink and hit the memo. Nothing enumerates
//! worlds or models: a noisy-or of k facts compiles to O(k) nodes after O(k^2) conditioning work.
//!
//! Recursion depth grows with the number of nested branchings (at most the number of variables); very
//! large programs should call `compile` on a thread with a generous stack.

mod condition;

use std::collections::HashMap;

use crate::circuit::{Circuit, CircuitBuilder, NodeId};
use crate::logic::{Formula, FormulaArena, FormulaId, RandomVar, VarId};
use condition::VarSets;

/// Compiles all roots into one circuit (roots in the given order). The arena is cloned, so the caller's
/// arena is left as it was.
pub fn compile(arena: &FormulaArena, roots: &[FormulaId]) -> Circuit {
    let mut compiler = Compiler {
        arena: arena.clone(),
        builder: CircuitBuilder::new(arena.vars().to_vec()),
        memo: HashMap::new(),
        var_sets: VarSets::default(),
    };
    let root_nodes: Vec<NodeId> = roots.iter().map(|root| compiler.compile(*root)).collect();
    compiler
        .builder
        .finish(root_nodes)
        .unwrap_or_else(|_| empty_circuit(arena.vars()))
}

/// The fallback for a builder bug (children always precede parents, so `finish` cannot fail).
fn empty_circuit(vars: &[RandomVar]) -> Circuit {
    Circuit::new(vars.to_vec(), Vec::new(), Vec::new()).unwrap_or_else(|_| empty_circuit(&[]))
}

struct Compiler {
    arena: FormulaArena,
    builder: CircuitBuilder,
    memo: HashMap<FormulaId, NodeId>,
    var_sets: VarSets,
}

impl Compiler {
    fn compile(&mut self, formula: FormulaId) -> NodeId {
        if let Some(node) = self.memo.get(&formula) {
            return *node;
        }
        let node = match self.arena.formula(formula).clone() {
            Formula::True => self.builder.constant(1.0),
            Formula::False => self.builder.constant(0.0),
            Formula::Value(var, value) => self.builder.indicator(var, value),
            Formula::Not(inner) => self.compile_not(formula, inner),
            Formula::And(children) => match self.components(&children) {
                Some(groups) => {
                    let parts: Vec<FormulaId> = groups
                        .into_iter()
                        .map(|group| self.arena.and(group))
                        .collect();
                    let nodes: Vec<NodeId> =
                        parts.into_iter().map(|part| self.compile(part)).collect();
                    self.builder.product(nodes)
                }
                None => self.branch(formula),
            },
            Formula::Or(_) => self.branch(formula),
        };
        self.memo.insert(formula, node);
        node
    }

    fn compile_not(&mut self, formula: FormulaId, inner: FormulaId) -> NodeId {
        match self.arena.formula(inner).clone() {
            Formula::Value(var, value) => {
                let n_values = self.arena.var(var).map_or(0, RandomVar::n_values);
                let others: Vec<NodeId> = (0..n_values)
                    .filter(|other| *other != value)
                    .map(|other| self.builder.indicator(var, other))
                    .collect();
                self.builder.sum(others)
            }
            Formula::And(children) => {
                let negated: Vec<FormulaId> = children
                    .into_iter()
                    .map(|child| self.arena.not(child))
                    .collect();
                let dual = self.arena.or(negated);
                self.compile(dual)
            }
            Formula::Or(children) => {
                let negated: Vec<FormulaId> = children
                    .into_iter()
                    .map(|child| self.arena.not(child))
                    .collect();
                let dual = self.arena.and(negated);
                self.compile(dual)
            }
            // `not` folds these away; branching is correct for anything that slips through.
            Formula::True | Formula::False | Formula::Not(_) => self.branch(formula),
        }
    }

    /// `sum_k [var = k] * compile(f | var = k)` on the most frequent variable, smoothed.
    fn branch(&mut self, formula: FormulaId) -> NodeId {
        let Some(var) = condition::most_frequent_var(&self.arena, formula) else {
            // No variable left: the formula is constant, but the constructors did not fold it.
            return self.builder.constant(0.0);
        };
        let n_values = self.arena.var(var).map_or(0, RandomVar::n_values);
        let mut children = Vec::with_capacity(n_values as usize);
        for value in 0..n_values {
            let residual =
                condition::condition(&mut self.arena, &mut self.var_sets, formula, var, value);
            let node = self.compile(residual);
            let indicator = self.builder.indicator(var, value);
            children.push(self.builder.product([indicator, node]));
        }
        self.builder.smooth_sum(children)
    }

    /// The children grouped into variable-disjoint components, or `None` when there is only one.
    fn components(&mut self, children: &[FormulaId]) -> Option<Vec<Vec<FormulaId>>> {
        let mut parent: Vec<usize> = (0..children.len()).collect();
        let mut owner: HashMap<VarId, usize> = HashMap::new();
        for (idx, child) in children.iter().enumerate() {
            for var in self.var_sets.of(&self.arena, *child).iter() {
                match owner.get(&VarId(*var)) {
                    Some(other) => {
                        let (a, b) = (find(&mut parent, idx), find(&mut parent, *other));
                        if let Some(slot) = parent.get_mut(a.max(b)) {
                            *slot = a.min(b);
                        }
                    }
                    None => {
                        owner.insert(VarId(*var), idx);
                    }
                }
            }
        }
        // Groups in order of their first child, children in their original (sorted) order.
        let mut groups: Vec<(usize, Vec<FormulaId>)> = Vec::new();
        for (idx, child) in children.iter().enumerate() {
            let rep = find(&mut parent, idx);
            match groups.iter_mut().find(|(group_rep, _)| *group_rep == rep) {
                Some((_, group)) => group.push(*child),
                None => groups.push((rep, vec![*child])),
            }
        }
        (groups.len() > 1).then(|| groups.into_iter().map(|(_, group)| group).collect())
    }
}

/// Union-find root with path halving.
fn find(parent: &mut [usize], mut idx: usize) -> usize {
    while let Some(&up) = parent.get(idx) {
        if up == idx {
            break;
        }
        let grand = parent.get(up).copied().unwrap_or(up);
        if let Some(slot) = parent.get_mut(idx) {
            *slot = grand;
        }
        idx = grand;
    }
    idx
}
