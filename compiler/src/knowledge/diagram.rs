//! Long connected junctions compiled through a decision diagram, in time linear in the diagram's size.
//!
//! Branching on a connected `and`/`or` of k children rebuilds its top node (k children, and a variable set
//! of O(k) entries) at every branching, so a long connected disjunction such as `q :- x_i, x_i+1.` for
//! i = 1..k costs O(k^2) time and memory in `Compiler::branch`. When a connected junction has at least
//! [`DIAGRAM_MIN_CHILDREN`] children and mentions only Boolean variables, it is first turned into a reduced
//! ordered BDD (`compile/bdd.rs`) over the global variable order (level = variable id, the order the
//! branching heuristic and the cyclic components' diagrams use), bottom-up over the formula DAG with an
//! explicit stack; a junction's children are combined from the one whose top variable is largest to the
//! one whose top variable is smallest, so each apply only touches the top of the diagram built so far (for
//! the chain above: O(1) nodes per child). A diagram over its node cap (a few times the formula's size)
//! is abandoned and the junction is compiled by branching as before, so nothing gets worse.
//!
//! The diagram is then written out as a smooth decision circuit directly, children first (node ids are a
//! topological order): a node on variable `W[p]` (`W`: the formula's sorted variables) is
//! `[v = 1] * high * pad(W[p+1 .. pos(high)]) + [v = 0] * low * pad(W[p+1 .. pos(low)])`, the terminals are
//! the context's `on_true` and `on_false`, and the padding of a suffix of `W` (what a terminal child needs)
//! is one shared chain of products, so the circuit is linear in the diagram, not in diagram x variables.

use rustc_hash::FxHashMap;

use super::{Compiled, Compiler, Context};
use crate::circuit::NodeId;
use crate::compile::bdd::{BddManager, BddNode, BDD_FALSE, BDD_TRUE};
use crate::logic::{Formula, FormulaId, RandomVar, VarId};

/// Connected junctions with at least this many children go through a diagram (the arena's flattening
/// limit: smaller ones are cheap to branch on, and keep the circuits the tests expect).
pub(super) const DIAGRAM_MIN_CHILDREN: usize = 64;

/// Diagram nodes allowed per formula node visited, on top of a fixed allowance.
const NODES_PER_FORMULA_NODE: usize = 16;
const NODE_ALLOWANCE: usize = 4096;

impl Compiler {
    /// The junction `formula` compiled through its diagram in `context`, or `None` when it mentions a
    /// variable with more than two values or its diagram goes over the cap.
    pub(super) fn junction_by_diagram(
        &mut self,
        formula: FormulaId,
        context: Context,
    ) -> Option<Compiled> {
        let (mut manager, root) = self.diagram_of(formula)?;
        let vars = self.var_sets.of(&self.arena, formula);
        let position = |manager: &BddManager, node: BddNode| -> usize {
            if node <= BDD_TRUE {
                return vars.len();
            }
            vars.binary_search(&manager.triple(node).level)
                .unwrap_or(vars.len())
        };
        // pad_suffix[i]: one over W[i..].
        let mut pad_suffix: Vec<NodeId> = Vec::with_capacity(vars.len() + 1);
        pad_suffix.push(self.one);
        for var in vars.iter().rev() {
            let all = self.builder.all_values(VarId(*var));
            let rest = pad_suffix.last().copied().unwrap_or(self.one);
            pad_suffix.push(self.builder.product([all, rest]));
        }
        pad_suffix.reverse();
        // The nodes under the root, children first: the manager holds this formula's diagrams only, and
        // ids are a topological order, so one pass down the ids marks what the root reaches (no stack, no
        // hashing), and the circuit of each node is a slot of a vector indexed by its id.
        let n_nodes = manager.n_nodes();
        let mut reached = vec![false; n_nodes];
        if let Some(slot) = reached.get_mut(root as usize) {
            *slot = true;
        }
        for node in (2..n_nodes).rev() {
            if !reached.get(node).copied().unwrap_or(false) {
                continue;
            }
            let triple = manager.triple(node as BddNode);
            for child in [triple.low, triple.high] {
                if let Some(slot) = reached.get_mut(child as usize) {
                    *slot = true;
                }
            }
        }
        let mut circuit_of: Vec<NodeId> = vec![context.on_false; n_nodes];
        if let Some(slot) = circuit_of.get_mut(BDD_TRUE as usize) {
            *slot = context.on_true;
        }
        for node in (2..n_nodes).filter(|node| reached.get(*node).copied().unwrap_or(false)) {
            let node = node as BddNode;
            let triple = manager.triple(node);
            let var = VarId(triple.level);
            let here = position(&manager, node);
            let mut children = [self.one; 2];
            let mut n_children = 0;
            for (value, child) in [(1u32, triple.high), (0u32, triple.low)] {
                let compiled = circuit_of
                    .get(child as usize)
                    .copied()
                    .unwrap_or(context.on_false);
                if self.builder.is_zero(compiled) {
                    continue;
                }
                let padding =
                    self.pad_range(&vars, &pad_suffix, here + 1, position(&manager, child));
                let indicator = self.builder.indicator(var, value);
                if let Some(slot) = children.get_mut(n_children) {
                    *slot = self.builder.product([indicator, compiled, padding]);
                    n_children += 1;
                }
            }
            let sum = self.builder.sum(children.into_iter().take(n_children));
            if let Some(slot) = circuit_of.get_mut(node as usize) {
                *slot = sum;
            }
        }
        let top = circuit_of
            .get(root as usize)
            .copied()
            .unwrap_or(context.on_false);
        let padding = self.pad_range(&vars, &pad_suffix, 0, position(&manager, root));
        manager.clear_computed();
        Some(Compiled {
            node: self.builder.product([top, padding]),
            pad: pad_suffix.first().copied().unwrap_or(self.one),
        })
    }

    /// One over `W[from..to]`: the shared suffix chain when `to` is the end, else one factor per variable.
    fn pad_range(&mut self, vars: &[u32], pad_suffix: &[NodeId], from: usize, to: usize) -> NodeId {
        if from >= to {
            return self.one;
        }
        if to >= vars.len() {
            return pad_suffix.get(from).copied().unwrap_or(self.one);
        }
        let factors: Vec<NodeId> = vars
            .get(from..to)
            .unwrap_or(&[])
            .iter()
            .map(|var| self.builder.all_values(VarId(*var)))
            .collect();
        self.builder.product(factors)
    }

    /// The reduced ordered BDD of a formula over its (Boolean) variables, level = variable id; `None` for
    /// a variable with more than two values or a diagram over the cap.
    fn diagram_of(&self, formula: FormulaId) -> Option<(BddManager, BddNode)> {
        let mut cap = NODE_ALLOWANCE;
        let mut done: FxHashMap<FormulaId, BddNode> = FxHashMap::default();
        let mut manager = BddManager::new(usize::MAX);
        // Post-order with an explicit stack: (formula, children already pushed).
        let mut stack: Vec<(FormulaId, bool)> = vec![(formula, false)];
        while let Some((id, expanded)) = stack.pop() {
            if done.contains_key(&id) {
                continue;
            }
            let node = &self.arena.formula(id);
            let children: &[FormulaId] = match node {
                Formula::And(children) | Formula::Or(children) => children,
                Formula::Not(child) => std::slice::from_ref(child),
                _ => &[],
            };
            if !expanded && !children.is_empty() {
                stack.push((id, true));
                stack.extend(children.iter().map(|child| (*child, false)));
                continue;
            }
            cap = cap.saturating_add(NODES_PER_FORMULA_NODE);
            let result = match node {
                Formula::True => BDD_TRUE,
                Formula::False => BDD_FALSE,
                Formula::Value(var, value) => {
                    if self.arena.var(*var).map(RandomVar::n_values) != Some(2) {
                        return None;
                    }
                    manager.literal(var.0, *value == 1).ok()?
                }
                Formula::Not(child) => manager.not(*done.get(child)?).ok()?,
                Formula::And(children) | Formula::Or(children) => {
                    let is_and = matches!(node, Formula::And(_));
                    let mut parts: Vec<BddNode> = children
                        .iter()
                        .map(|child| done.get(child).copied())
                        .collect::<Option<_>>()?;
                    // Deepest top variable first, so each step adds on top of what is built.
                    parts.sort_by_key(|part| std::cmp::Reverse(manager.triple(*part).level));
                    let mut acc = if is_and { BDD_TRUE } else { BDD_FALSE };
                    for part in parts {
                        acc = if is_and {
                            manager.and(part, acc).ok()?
                        } else {
                            manager.or(part, acc).ok()?
                        };
                        if manager.n_nodes() > cap {
                            return None;
                        }
                    }
                    acc
                }
            };
            done.insert(id, result);
        }
        let root = done.get(&formula).copied()?;
        Some((manager, root))
    }
}
