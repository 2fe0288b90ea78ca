//! Conditioning a formula on `var = value`, the variable sets of formulas, and the branching heuristic.
//!
//! `condition` replaces every `var = k` atom by `True` (k = value) or `False` and rebuilds the formula with
//! the arena's simplifying constructors; subformulas whose variable set does not contain `var` are reused
//! as they are, so the work is proportional to the part of the formula that mentions `var`. Variable sets
//! are computed on demand and cached per formula id (the arena grows during compilation, so the cache
//! grows with it). `most_frequent_var` prefers a variable with an atom directly under the top node (settling
//! that child at once), then the variable whose atoms are referenced most often in the distinct nodes of
//! the formula DAG, then the smallest id.

use std::collections::{HashMap, HashSet};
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
                all.sort_unstable();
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

/// The branching variable: a variable with an atom directly under the formula's top node (branching on it
/// settles that child at once, like unit propagation) if there is one, then the most referenced atoms in the
/// formula DAG, then the smallest id. `None` for a constant.
pub(super) fn most_frequent_var(arena: &FormulaArena, formula: FormulaId) -> Option<VarId> {
    let atom_var = |id: &FormulaId| match arena.formula(*id) {
        Formula::Value(var, _) => Some(*var),
        Formula::Not(inner) => match arena.formula(*inner) {
            Formula::Value(var, _) => Some(*var),
            _ => None,
        },
        _ => None,
    };
    let direct: HashSet<VarId> = match arena.formula(formula) {
        Formula::And(children) | Formula::Or(children) => {
            children.iter().filter_map(atom_var).collect()
        }
        _ => atom_var(&formula).into_iter().collect(),
    };
    let mut counts: HashMap<VarId, usize> = HashMap::new();
    let mut visited: HashSet<FormulaId> = HashSet::new();
    let mut stack = vec![formula];
    if let Formula::Value(var, _) = arena.formula(formula) {
        counts.insert(*var, 1);
    }
    while let Some(node) = stack.pop() {
        if !visited.insert(node) {
            continue;
        }
        let children: &[FormulaId] = match arena.formula(node) {
            Formula::Not(child) => std::slice::from_ref(child),
            Formula::And(children) | Formula::Or(children) => children,
            Formula::True | Formula::False | Formula::Value(..) => &[],
        };
        for child in children {
            match arena.formula(*child) {
                Formula::Value(var, _) => *counts.entry(*var).or_insert(0) += 1,
                _ => stack.push(*child),
            }
        }
    }
    // A total order on (direct, count, smaller id), so the map's iteration order cannot matter.
    let key = |var: &VarId, count: &usize| (direct.contains(var), *count, std::cmp::Reverse(*var));
    counts
        .into_iter()
        .max_by_key(|(var, count)| key(var, count))
        .map(|(var, _)| var)
}
