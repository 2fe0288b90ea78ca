//! Splitting the children of an `and`/`or` into variable-disjoint groups.
//!
//! Union-find over the children: each variable remembers the first child that mentions it, and every later
//! child mentioning it is merged with that one. The cost is linear in the total size of the children's
//! (cached) variable sets, up to the near-constant union-find factor, so a noisy-or of k causes splits in
//! O(k) time. Groups come out in the order of their first child and keep the children's (sorted) order,
//! so the result does not depend on any hash order.

use super::condition::VarSets;
use crate::logic::{FormulaArena, FormulaId};

/// The children grouped into variable-disjoint components, or `None` when they form one component.
pub(super) fn components(
    arena: &FormulaArena,
    var_sets: &mut VarSets,
    children: &[FormulaId],
) -> Option<Vec<Vec<FormulaId>>> {
    let mut parent: Vec<usize> = (0..children.len()).collect();
    let mut owner: rustc_hash::FxHashMap<u32, usize> = rustc_hash::FxHashMap::default();
    for (idx, child) in children.iter().enumerate() {
        for var in var_sets.of(arena, *child).iter() {
            match owner.get(var) {
                Some(other) => {
                    let (a, b) = (find(&mut parent, idx), find(&mut parent, *other));
                    if let Some(slot) = parent.get_mut(a.max(b)) {
                        *slot = a.min(b);
                    }
                }
                None => {
                    owner.insert(*var, idx);
                }
            }
        }
    }
    // The representative is the smallest index of its component, so groups appear in first-child order.
    let mut group_of_rep: Vec<Option<usize>> = vec![None; children.len()];
    let mut groups: Vec<Vec<FormulaId>> = Vec::new();
    for (idx, child) in children.iter().enumerate() {
        let rep = find(&mut parent, idx);
        match group_of_rep.get(rep).copied().flatten() {
            Some(group_idx) => {
                if let Some(group) = groups.get_mut(group_idx) {
                    group.push(*child);
                }
            }
            None => {
                if let Some(slot) = group_of_rep.get_mut(rep) {
                    *slot = Some(groups.len());
                }
                groups.push(vec![*child]);
            }
        }
    }
    (groups.len() > 1).then_some(groups)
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::logic::RandomVar;

    #[test]
    fn groups_by_shared_variables_in_first_child_order() {
        let mut arena = FormulaArena::new();
        let vars: Vec<FormulaId> = (0..5)
            .map(|idx| {
                let var = arena.add_var(RandomVar::boolean(format!("v{idx}"), 0.5));
                arena.boolean(var)
            })
            .collect();
        let [a, b, c, d, e] = vars.as_slice() else {
            return;
        };
        // The atoms get the smallest ids, so the sorted children are b, d, a & c, c & e.
        let ac = arena.and([*a, *c]);
        let ce = arena.and([*c, *e]);
        let children = [*b, *d, ac, ce];
        let mut var_sets = VarSets::default();
        let groups = components(&arena, &mut var_sets, &children);
        assert_eq!(groups, Some(vec![vec![*b], vec![*d], vec![ac, ce]]));
        assert_eq!(components(&arena, &mut var_sets, &[ac, ce]), None);
    }
}
