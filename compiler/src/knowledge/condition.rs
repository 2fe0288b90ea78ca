//! Conditioning a formula on `var = value`, the variable sets of formulas, and the branching heuristic.
//!
//! `condition` replaces every `var = k` atom by `True` (k = value) or `False` and rebuilds the formula with
//! the arena's simplifying constructors; subformulas whose variable set does not contain `var` are reused
//! as they are, so the work is proportional to the part of the formula that mentions `var`. Variable sets
//! are computed on demand and cached per formula id (the arena grows during compilation, so the cache
//! grows with it). `most_frequent_var` prefers a variable with an atom directly under the top node (settling
//! that child at once), then the smallest variable id (the global order the cyclic components' BDDs use).

use std::collections::HashMap;
use std::rc::Rc;

use crate::logic::{Formula, FormulaArena, FormulaId, VarId};

/// Cached sorted variable ids of each formula, indexed by `FormulaId.0`.
#[derive(Default)]
pub(super) struct VarSets {
    sets: Vec<Option<Rc<[u32]>>>,
}

impl VarSets {
    pub(super) fn of(&mut self, arena: &FormulaArena, formula: FormulaId) -> Rc<[u32]> {
        if let Some(Some(set)) = self.sets.get(formula.0 as usize) {
            return set.clone();
        }
        let set: Rc<[u32]> = match arena.formula(formula) {
            Formula::True | Formula::False => Rc::from([]),
            Formula::Value(var, _) => Rc::from([var.0]),
            Formula::Not(child) => self.of(arena, *child),
            Formula::And(children) | Formula::Or(children) => {
                let mut all: Vec<u32> = Vec::new();
                for child in children {
                    all.extend_from_slice(&self.of(arena, *child));
                }
                // Stable sort: the children's sorted runs usually come in order, which it merges in linear time.
                all.sort();
                all.dedup();
                Rc::from(all)
            }
        };
        let idx = formula.0 as usize;
        if self.sets.len() <= idx {
            self.sets.resize(idx + 1, None);
        }
        if let Some(slot) = self.sets.get_mut(idx) {
            *slot = Some(set.clone());
        }
        set
    }
}

/// `formula | var = value`.
pub(super) fn condition(
    arena: &mut FormulaArena,
    var_sets: &mut VarSets,
    formula: FormulaId,
    var: VarId,
    value: u32,
) -> FormulaId {
    let mut memo = HashMap::new();
    condition_rec(arena, var_sets, &mut memo, formula, var, value)
}

fn condition_rec(
    arena: &mut FormulaArena,
    var_sets: &mut VarSets,
    memo: &mut HashMap<FormulaId, FormulaId>,
    formula: FormulaId,
    var: VarId,
    value: u32,
) -> FormulaId {
    if var_sets.of(arena, formula).binary_search(&var.0).is_err() {
        return formula;
    }
    if let Some(done) = memo.get(&formula) {
        return *done;
    }
    let result = match arena.formula(formula).clone() {
        Formula::True | Formula::False => formula,
        Formula::Value(atom_var, atom_value) if atom_var == var => {
            if atom_value == value {
                arena.tru()
            } else {
                arena.fls()
            }
        }
        Formula::Value(..) => formula,
        Formula::Not(child) => {
            let child = condition_rec(arena, var_sets, memo, child, var, value);
            arena.not(child)
        }
        Formula::And(children) => {
            let children: Vec<FormulaId> = children
                .into_iter()
                .map(|child| condition_rec(arena, var_sets, memo, child, var, value))
                .collect();
            arena.and(children)
        }
        Formula::Or(children) => {
            let children: Vec<FormulaId> = children
                .into_iter()
                .map(|child| condition_rec(arena, var_sets, memo, child, var, value))
                .collect();
            arena.or(children)
        }
    };
    memo.insert(formula, result);
    result
}

/// The branching variable: the smallest variable with an atom directly under the formula's top node
/// (branching on it settles that child at once, like unit propagation) if there is one, else the smallest
/// variable the formula mentions (the first of each child's cached sorted variable set, so no traversal).
/// `None` for a constant.
///
/// The smallest id, not the variable most children mention: the least fixpoints of cyclic components are
/// ordered BDDs over the global variable order (`compile/fixpoint.rs`), and branching on the smallest
/// variable conditions each of them on its top variable only, like a BDD apply. Measured on
/// bench/programs/graph_20_17.pl: 7,393 circuit nodes against 10,272 with "most children first"; the
/// grids take the same time.
pub(super) fn most_frequent_var(
    arena: &FormulaArena,
    var_sets: &mut VarSets,
    formula: FormulaId,
) -> Option<VarId> {
    let atom_var = |id: &FormulaId| match arena.formula(*id) {
        Formula::Value(var, _) => Some(*var),
        Formula::Not(inner) => match arena.formula(*inner) {
            Formula::Value(var, _) => Some(*var),
            _ => None,
        },
        _ => None,
    };
    let children: &[FormulaId] = match arena.formula(formula) {
        Formula::And(children) | Formula::Or(children) => children,
        _ => std::slice::from_ref(&formula),
    };
    if let Some(direct) = children.iter().filter_map(atom_var).min() {
        return Some(direct);
    }
    children
        .iter()
        .filter_map(|child| var_sets.of(arena, *child).first().copied())
        .min()
        .map(VarId)
}
