//! Strongly connected components of the ground program's positive dependency graph.
//!
//! Atom `a` depends on atom `b` when `b` occurs as a positive literal in a body of one of `a`'s rules.
//! Negated goals and the definedness conditions of comparisons are left out: they belong to lower strata
//! (stratification is checked before grounding), so they can never close a cycle. An SCC is *cyclic* when it
//! has more than one atom or its one atom depends on itself; only cyclic SCCs need the least-fixpoint
//! construction of `fixpoint.rs`, every other atom's formula is just the disjunction of its rules.
//!
//! Tarjan's algorithm, written with an explicit stack so that a chain of 10^5 rules does not recurse 10^5
//! deep. Atoms are visited in id order and successors in rule order, so the result does not depend on any
//! hash order.

use crate::ground::{AtomId, GroundProgram, Lit};
use std::collections::HashMap;

/// The cyclic SCCs and, for every atom in one, the index of its SCC.
#[derive(Debug, Default)]
pub(crate) struct CyclicComponents {
    pub components: Vec<Vec<AtomId>>,
    pub component_of: HashMap<AtomId, usize>,
    /// Per component: whether only queries read its atoms (no rule of an atom outside it mentions one,
    /// positively or under a negation, and the program has no evidence), so its atoms' formulas reach
    /// the knowledge compiler alone and never in a conjunction with another component's.
    pub read_by_queries_only: Vec<bool>,
}

/// The positive body atoms of every rule of `atom`, in rule order (repeats kept: they are cheap).
fn successors(program: &GroundProgram, atom: AtomId) -> Vec<AtomId> {
    program.rules.get(&atom).map_or_else(Vec::new, |rules| {
        rules
            .iter()
            .flat_map(|rule| rule.body.iter())
            .filter_map(|lit| match lit {
                Lit::Pos(body_atom) => Some(*body_atom),
                _ => None,
            })
            .collect()
    })
}

/// Tarjan's SCCs over the atoms with rules; keeps only the cyclic ones.
pub(crate) fn cyclic_components(program: &GroundProgram) -> CyclicComponents {
    const UNVISITED: u32 = u32::MAX;
    let mut index_of: HashMap<AtomId, u32> = HashMap::new();
    let mut lowlink: HashMap<AtomId, u32> = HashMap::new();
    let mut on_stack: HashMap<AtomId, bool> = HashMap::new();
    let mut tarjan_stack: Vec<AtomId> = Vec::new();
    let mut next_index: u32 = 0;
    let mut result = CyclicComponents::default();
    for &root in program.rules.keys() {
        if index_of.contains_key(&root) {
            continue;
        }
        // Each frame: the atom, its successors, the position of the next successor to look at.
        let mut frames: Vec<(AtomId, Vec<AtomId>, usize)> = Vec::new();
        index_of.insert(root, next_index);
        lowlink.insert(root, next_index);
        next_index += 1;
        tarjan_stack.push(root);
        on_stack.insert(root, true);
        frames.push((root, successors(program, root), 0));
        while let Some(frame) = frames.last_mut() {
            let atom = frame.0;
            let next = frame.1.get(frame.2).copied();
            if let Some(next) = next {
                frame.2 += 1;
                match index_of.get(&next).copied() {
                    None if program.rules.contains_key(&next) => {
                        index_of.insert(next, next_index);
                        lowlink.insert(next, next_index);
                        next_index += 1;
                        tarjan_stack.push(next);
                        on_stack.insert(next, true);
                        let next_succ = successors(program, next);
                        frames.push((next, next_succ, 0));
                    }
                    // An atom without rules (a fact-less, rule-less atom) is false: no edge.
                    None => {}
                    Some(next_index_value) if on_stack.get(&next).copied().unwrap_or(false) => {
                        let low = lowlink.get(&atom).copied().unwrap_or(UNVISITED);
                        lowlink.insert(atom, low.min(next_index_value));
                    }
                    Some(_) => {}
                }
                continue;
            }
            // All successors done: close the frame, propagate the lowlink, pop an SCC at its root.
            let atom_low = lowlink.get(&atom).copied().unwrap_or(UNVISITED);
            let atom_index = index_of.get(&atom).copied().unwrap_or(UNVISITED);
            let self_loop = frame.1.contains(&atom);
            frames.pop();
            if let Some((parent, _, _)) = frames.last() {
                let parent_low = lowlink.get(parent).copied().unwrap_or(UNVISITED);
                lowlink.insert(*parent, parent_low.min(atom_low));
            }
            if atom_low == atom_index {
                let mut component = Vec::new();
                while let Some(member) = tarjan_stack.pop() {
                    on_stack.insert(member, false);
                    component.push(member);
                    if member == atom {
                        break;
                    }
                }
                if component.len() > 1 || self_loop {
                    component.sort_unstable();
                    let idx = result.components.len();
                    for member in &component {
                        result.component_of.insert(*member, idx);
                    }
                    result.components.push(component);
                }
            }
        }
    }
    result.read_by_queries_only = read_by_queries_only(program, &result);
    result
}

/// [`CyclicComponents::read_by_queries_only`]: the components that no rule outside them reads.
fn read_by_queries_only(program: &GroundProgram, cyclic: &CyclicComponents) -> Vec<bool> {
    let mut only = vec![program.evidence.is_empty(); cyclic.components.len()];
    let mut lits: Vec<&Lit> = Vec::new();
    for (atom, rules) in &program.rules {
        let own = cyclic.component_of.get(atom).copied();
        lits.extend(rules.iter().flat_map(|rule| rule.body.iter()));
        while let Some(lit) = lits.pop() {
            match lit {
                Lit::Pos(read) => {
                    if let Some(component) = cyclic.component_of.get(read).copied() {
                        if own != Some(component) {
                            if let Some(slot) = only.get_mut(component) {
                                *slot = false;
                            }
                        }
                    }
                }
                Lit::Neg(proofs) => lits.extend(proofs.iter().flatten()),
                Lit::Compare(_) => {}
            }
        }
    }
    only
}
