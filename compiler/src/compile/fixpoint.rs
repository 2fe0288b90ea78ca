//! The least model of one cyclic component, computed once for all its atoms as reduced ordered BDDs.
//!
//! Inside a strongly connected component of the positive dependency graph, the meaning of an atom is the
//! least fixpoint of its rules: `a = OR over rules (choice AND body)`, iterated from "everything false".
//! Every literal of a rule that is not an atom of the component (a choice, an atom of a lower component, a
//! negated goal, a comparison) is a *leaf*: a formula built before, which the fixpoint treats as an opaque
//! Boolean input. The iteration runs on BDDs over the leaves, and because a reduced ordered BDD is
//! canonical, "nothing changed" is an id comparison and equal sub-functions are one node: the function of
//! `path(z, t)` is built once and shared by every rule that calls it, which is the sharing across contexts
//! that cutting cycles on the derivation stack could not give (that was exponential on dense cyclic graphs).
//!
//! The iteration is chaotic (a worklist: an atom is recomputed when an atom it calls changed, the atoms
//! nearest to a rule without calls first). It starts
//! from false and applies the monotone rule operator, so every value stays below the least fixpoint and
//! the stable values are the least fixpoint. Substituting each leaf's formula back into the diagram is
//! Boolean composition, so the result is exact whatever the leaves are.
//!
//! The variable order decides the diagrams' size. Choice variables the component introduces are allocated
//! in breadth-first order over the component's atoms (neighbouring rules get neighbouring variables, the
//! frontier order that keeps two-terminal reliability on a grid polynomial in the length); the BDD levels
//! are then sorted by variable id, so every component's diagram uses the same global order as the
//! knowledge compiler's branching tie-break (the smallest variable id), and a diagram's formula compiles
//! into a circuit of the diagram's own size.

use super::bdd::{BddBudgetExceeded, BddManager, BddNode, BDD_FALSE, BDD_TRUE};
use super::formula::FormulaBuilder;
use crate::ground::{AtomId, Lit};
use crate::logic::{Formula, FormulaArena, FormulaId};
use std::collections::{BTreeSet, HashMap, HashSet, VecDeque};

/// A component's fixpoint: one diagram per atom, and the leaf formula behind each level.
pub(crate) struct SolvedComponent {
    manager: BddManager,
    roots: HashMap<AtomId, BddNode>,
    leaf_of_level: Vec<FormulaId>,
    converted: HashMap<BddNode, FormulaId>,
}

/// One rule of a component atom: the conjunction of its leaves (a diagram) and its calls inside the
/// component (local indices).
struct ComponentRule {
    leaves: BddNode,
    calls: Vec<usize>,
}

impl SolvedComponent {
    /// Every atom false: what a component over the budget reads as (an error is reported beside it).
    pub fn all_false(atoms: &[AtomId]) -> SolvedComponent {
        SolvedComponent {
            manager: BddManager::new(2),
            roots: atoms.iter().map(|atom| (*atom, BDD_FALSE)).collect(),
            leaf_of_level: Vec::new(),
            converted: HashMap::new(),
        }
    }

    /// The formula of an atom of the component: its diagram, `if leaf then high else low` per node,
    /// converted children first (node ids are a topological order) and memoised per node.
    pub fn formula(&mut self, arena: &mut FormulaArena, atom: AtomId) -> FormulaId {
        let root = self.roots.get(&atom).copied().unwrap_or(BDD_FALSE);
        // The nodes under the root not converted yet.
        let mut pending: Vec<BddNode> = Vec::new();
        let mut seen: HashSet<BddNode> = HashSet::new();
        let mut stack = vec![root];
        while let Some(node) = stack.pop() {
            if node <= BDD_TRUE || self.converted.contains_key(&node) || !seen.insert(node) {
                continue;
            }
            pending.push(node);
            let triple = self.manager.triple(node);
            stack.push(triple.low);
            stack.push(triple.high);
        }
        pending.sort_unstable();
        for node in pending {
            let triple = self.manager.triple(node);
            let leaf = self
                .leaf_of_level
                .get(triple.level as usize)
                .copied()
                .unwrap_or_else(|| arena.fls());
            let high = self.node_formula(arena, triple.high);
            let low = self.node_formula(arena, triple.low);
            // The four one-terminal shapes are the smaller formulas of the same function.
            let formula = if low == arena.fls() {
                arena.and([leaf, high])
            } else if high == arena.fls() {
                let not_leaf = arena.not(leaf);
                arena.and([not_leaf, low])
            } else if high == arena.tru() {
                arena.or([leaf, low])
            } else if low == arena.tru() {
                let not_leaf = arena.not(leaf);
                arena.or([not_leaf, high])
            } else {
                let on_high = arena.and([leaf, high]);
                let not_leaf = arena.not(leaf);
                let on_low = arena.and([not_leaf, low]);
                arena.or([on_high, on_low])
            };
            self.converted.insert(node, formula);
        }
        self.node_formula(arena, root)
    }

    /// The component's diagram for the knowledge compiler (`knowledge/solved.rs`) and the formula of
    /// each node converted so far, when every leaf is a Boolean variable (`None` otherwise: then its
    /// formulas are compiled like any other).
    pub fn diagram(
        &self,
        arena: &FormulaArena,
    ) -> Option<(crate::knowledge::SolvedDiagram, Vec<(FormulaId, BddNode)>)> {
        let mut var_of_level = Vec::with_capacity(self.leaf_of_level.len());
        for leaf in &self.leaf_of_level {
            match arena.formula(*leaf) {
                Formula::Value(var, 1) if arena.var(*var).map(|v| v.n_values()) == Some(2) => {
                    var_of_level.push(*var)
                }
                _ => return None,
            }
        }
        let triples = (0..self.manager.n_nodes())
            .map(|node| self.manager.triple(node as BddNode))
            .collect();
        let formulas = self
            .converted
            .iter()
            .map(|(node, formula)| (*formula, *node))
            .collect();
        Some((
            crate::knowledge::SolvedDiagram {
                triples,
                var_of_level,
            },
            formulas,
        ))
    }

    fn node_formula(&self, arena: &FormulaArena, node: BddNode) -> FormulaId {
        match node {
            BDD_FALSE => arena.fls(),
            BDD_TRUE => arena.tru(),
            _ => self
                .converted
                .get(&node)
                .copied()
                .unwrap_or_else(|| arena.fls()),
        }
    }
}

/// The order key of a leaf: a value atom by (variable, value); any other formula after the variables
/// it mentions first (its smallest variable id), then by id.
fn leaf_order_key(arena: &FormulaArena, leaf: FormulaId) -> (u32, u32, u32) {
    if let Formula::Value(var, value) = arena.formula(leaf) {
        return (var.0, *value, 0);
    }
    let mut smallest = u32::MAX;
    let mut stack = vec![leaf];
    let mut seen: HashSet<FormulaId> = HashSet::new();
    while let Some(id) = stack.pop() {
        if !seen.insert(id) {
            continue;
        }
        match arena.formula(id) {
            Formula::Value(var, _) => smallest = smallest.min(var.0),
            Formula::Not(child) => stack.push(*child),
            Formula::And(children) | Formula::Or(children) => stack.extend(children),
            Formula::True | Formula::False => {}
        }
    }
    (smallest, u32::MAX, leaf.0)
}

/// When to collect garbage next, with `live` nodes now: after as many new nodes again (at least 2^20),
/// but never later than half-way from `live` to the budget, so a collection can still rescue a run that
/// the garbage alone would push over the budget.
fn collection_threshold(live: usize, node_budget: usize) -> usize {
    let growth = live.max(1 << 20);
    let halfway = node_budget.saturating_sub(live) / 2;
    live.saturating_add(growth.min(halfway).max(1 << 16))
}

/// Solves the component whose (sorted) atoms are given; `own_order` when only queries read its atoms
/// (`scc.rs`): then, if every leaf is a Boolean variable, its levels follow its own frontier order.
pub(crate) fn solve(
    builder: &mut FormulaBuilder<'_>,
    atoms: &[AtomId],
    node_budget: usize,
    own_order: bool,
) -> Result<SolvedComponent, BddBudgetExceeded> {
    let local = |atom: AtomId| atoms.binary_search(&atom).ok();
    // Breadth-first over the component from its smallest atom: the order leaves are built in, so the
    // variables the component introduces come out in frontier order.
    let mut bfs_order: Vec<usize> = Vec::with_capacity(atoms.len());
    let mut visited = vec![false; atoms.len()];
    let mut queue: VecDeque<usize> = VecDeque::new();
    for start in 0..atoms.len() {
        if visited.get(start).copied().unwrap_or(true) {
            continue;
        }
        if let Some(slot) = visited.get_mut(start) {
            *slot = true;
        }
        queue.push_back(start);
        while let Some(idx) = queue.pop_front() {
            bfs_order.push(idx);
            let Some(rules) = atoms.get(idx).and_then(|a| builder.program.rules.get(a)) else {
                continue;
            };
            for lit in rules.iter().flat_map(|rule| rule.body.iter()) {
                if let Some(next) = match lit {
                    Lit::Pos(atom) => local(*atom),
                    _ => None,
                } {
                    if let Some(slot) = visited.get_mut(next) {
                        if !*slot {
                            *slot = true;
                            queue.push_back(next);
                        }
                    }
                }
            }
        }
    }
    // The rules with their leaf formulas, built in breadth-first order.
    let mut raw_rules: Vec<Vec<(Vec<FormulaId>, Vec<usize>)>> = vec![Vec::new(); atoms.len()];
    for &idx in &bfs_order {
        let Some(rules) = atoms
            .get(idx)
            .and_then(|a| builder.program.rules.get(a))
            .cloned()
        else {
            continue;
        };
        for rule in &rules {
            let mut leaves = Vec::new();
            let mut calls = Vec::new();
            if let Some((choice, value)) = rule.choice {
                leaves.push(builder.choice_value(choice, value));
            }
            for lit in &rule.body {
                match lit {
                    Lit::Pos(atom) if local(*atom).is_some() => {
                        calls.extend(local(*atom));
                    }
                    _ => leaves.push(builder.lit(lit)),
                }
            }
            if leaves.contains(&builder.arena.fls()) {
                continue;
            }
            leaves.retain(|leaf| *leaf != builder.arena.tru());
            if let Some(slot) = raw_rules.get_mut(idx) {
                slot.push((leaves, calls));
            }
        }
    }
    // Levels: the distinct leaves in the global order, a negated leaf (`\+ g`, the false value of a Boolean
    // variable) sharing the level of its positive form, so the diagrams see that the two are complements.
    let signed = |arena: &FormulaArena, leaf: FormulaId| -> (FormulaId, bool) {
        match arena.formula(leaf) {
            Formula::Not(inner) => (*inner, false),
            Formula::Value(var, 0) if arena.var(*var).map(|v| v.n_values()) == Some(2) => {
                let var = *var;
                let positive = arena.formula_id_of(&Formula::Value(var, 1));
                positive.map_or((leaf, true), |positive| (positive, false))
            }
            _ => (leaf, true),
        }
    };
    let mut distinct: Vec<FormulaId> = raw_rules
        .iter()
        .flatten()
        .flat_map(|(leaves, _)| leaves.iter().map(|leaf| signed(&builder.arena, *leaf).0))
        .collect();
    distinct.sort_unstable();
    distinct.dedup();
    let mut keyed: Vec<((u32, u32, u32), FormulaId)> = distinct
        .iter()
        .map(|leaf| (leaf_order_key(&builder.arena, *leaf), *leaf))
        .collect();
    keyed.sort_unstable();
    let mut leaf_of_level: Vec<FormulaId> = keyed.iter().map(|(_, leaf)| *leaf).collect();
    let all_boolean = leaf_of_level.iter().all(|leaf| {
        matches!(builder.arena.formula(*leaf),
            Formula::Value(var, 1) if builder.arena.var(*var).map(|v| v.n_values()) == Some(2))
    });
    if own_order && all_boolean {
        // Every leaf a Boolean variable and only queries reading the atoms: the diagrams are written out
        // straight (`knowledge/solved.rs`), which does not need the global order, so the levels follow
        // this component's own frontier order: the leaves in the order its rules first mention them,
        // breadth-first over its atoms. (A component read by other rules keeps the global order: its
        // formulas meet other components' in conjunctions, which the compiler branches on by variable
        // id; there the own order doubled `graph_20_17`'s circuit.)
        let mut first_seen: HashMap<FormulaId, usize> = HashMap::with_capacity(leaf_of_level.len());
        for leaves in bfs_order
            .iter()
            .filter_map(|idx| raw_rules.get(*idx))
            .flatten()
            .map(|(leaves, _)| leaves)
        {
            for leaf in leaves {
                let base = signed(&builder.arena, *leaf).0;
                let next = first_seen.len();
                first_seen.entry(base).or_insert(next);
            }
        }
        leaf_of_level.sort_by_key(|leaf| first_seen.get(leaf).copied().unwrap_or(usize::MAX));
    }
    let level_of: HashMap<FormulaId, u32> = leaf_of_level
        .iter()
        .enumerate()
        .map(|(level, leaf)| (*leaf, u32::try_from(level).unwrap_or(u32::MAX)))
        .collect();
    let mut manager = BddManager::new(node_budget);
    manager.cancel = builder.cancel.clone();
    let mut rules: Vec<Vec<ComponentRule>> = Vec::with_capacity(atoms.len());
    for atom_rules in &raw_rules {
        let mut compiled = Vec::with_capacity(atom_rules.len());
        for (leaves, calls) in atom_rules {
            let mut conjunction = BDD_TRUE;
            // From the deepest level up, so each step adds one node on top.
            let mut levels: Vec<(u32, bool)> = leaves
                .iter()
                .filter_map(|leaf| {
                    let (base, positive) = signed(&builder.arena, *leaf);
                    level_of.get(&base).map(|level| (*level, positive))
                })
                .collect();
            levels.sort_unstable_by(|a, b| b.cmp(a));
            for (level, positive) in levels {
                let literal = manager.literal(level, positive)?;
                conjunction = manager.and(literal, conjunction)?;
            }
            compiled.push(ComponentRule {
                leaves: conjunction,
                calls: calls.clone(),
            });
        }
        rules.push(compiled);
    }
    // Who calls whom, for the worklist.
    let mut callers: Vec<Vec<usize>> = vec![Vec::new(); atoms.len()];
    for (idx, atom_rules) in rules.iter().enumerate() {
        for call in atom_rules.iter().flat_map(|rule| rule.calls.iter()) {
            if let Some(list) = callers.get_mut(*call) {
                if list.last() != Some(&idx) {
                    list.push(idx);
                }
            }
        }
    }
    // Start with the atoms closest to a rule without calls (where truth enters the component), so the
    // first sweep already carries it most of the way.
    let mut distance = vec![usize::MAX; atoms.len()];
    let mut frontier: VecDeque<usize> = VecDeque::new();
    for (idx, atom_rules) in rules.iter().enumerate() {
        if atom_rules.iter().any(|rule| rule.calls.is_empty()) {
            if let Some(slot) = distance.get_mut(idx) {
                *slot = 0;
            }
            frontier.push_back(idx);
        }
    }
    while let Some(idx) = frontier.pop_front() {
        let next_distance = distance
            .get(idx)
            .copied()
            .unwrap_or(usize::MAX)
            .saturating_add(1);
        for caller in callers.get(idx).cloned().unwrap_or_default() {
            if let Some(slot) = distance.get_mut(caller) {
                if *slot == usize::MAX {
                    *slot = next_distance;
                    frontier.push_back(caller);
                }
            }
        }
    }
    let mut initial: Vec<usize> = (0..atoms.len()).collect();
    initial.sort_by_key(|idx| (distance.get(*idx).copied().unwrap_or(usize::MAX), *idx));
    let mut values = vec![BDD_FALSE; atoms.len()];
    // Nearest to where truth enters first (measured against first-in-first-out on grids: 5 x 5 makes 28 %
    // fewer diagram nodes, 6 x 6 stays under the budget where FIFO does not).
    let priority_of = |idx: usize| (distance.get(idx).copied().unwrap_or(usize::MAX), idx);
    let mut worklist: BTreeSet<(usize, usize)> =
        initial.iter().map(|idx| priority_of(*idx)).collect();
    // Each step leaves the atom's old value and the apply's intermediate results behind; once the diagram
    // has grown past `next_collection` nodes, only what the atoms' values and the rules' leaves reach is
    // kept, so the budget and the memory follow the live diagrams, not everything the iteration built.
    let mut next_collection = collection_threshold(manager.n_nodes(), node_budget);
    while let Some((_, idx)) = worklist.pop_first() {
        if manager.n_nodes() > next_collection {
            let mut roots: Vec<BddNode> = values.clone();
            roots.extend(rules.iter().flatten().map(|rule| rule.leaves));
            let renumbered = manager.collect_garbage(&roots);
            let renumber = |node: &mut BddNode| {
                *node = renumbered.get(*node as usize).copied().unwrap_or(BDD_FALSE);
            };
            values.iter_mut().for_each(renumber);
            rules
                .iter_mut()
                .flatten()
                .for_each(|rule| renumber(&mut rule.leaves));
            next_collection = collection_threshold(manager.n_nodes(), node_budget);
        }
        let mut value = BDD_FALSE;
        for rule in rules.get(idx).map_or(&[][..], Vec::as_slice) {
            let mut conjunction = rule.leaves;
            for call in &rule.calls {
                if conjunction == BDD_FALSE {
                    break;
                }
                let called = values.get(*call).copied().unwrap_or(BDD_FALSE);
                conjunction = manager.and(conjunction, called)?;
            }
            value = manager.or(value, conjunction)?;
        }
        if values.get(idx) == Some(&value) {
            continue;
        }
        if let Some(slot) = values.get_mut(idx) {
            *slot = value;
        }
        for caller in callers.get(idx).map_or(&[][..], Vec::as_slice) {
            worklist.insert(priority_of(*caller));
        }
    }
    let renumbered = manager.freeze(&values);
    for value in &mut values {
        *value = renumbered
            .get(*value as usize)
            .copied()
            .unwrap_or(BDD_FALSE);
    }
    Ok(SolvedComponent {
        manager,
        roots: atoms.iter().copied().zip(values).collect(),
        leaf_of_level,
        converted: HashMap::new(),
    })
}
