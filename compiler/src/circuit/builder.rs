//! Hash-consed construction of a [`Circuit`], used by the knowledge compiler.
//!
//! Every distinct node is stored once. Constructors fold constants (a product with a zero child is zero,
//! neutral constants disappear, a one-child node is its child) and sort product children, so equal
//! subcircuits share one node. Sums are never reordered: a sum is a decision on one variable and its
//! children keep the variable's value order.
//!
//! The builder keeps no per-node variable sets: a node's variable set can be as large as the circuit (the
//! tail of a noisy-or chain mentions every later fact), so storing one per node would cost quadratic time and
//! memory. Smoothness is the knowledge compiler's job; it knows each node's variables from the formula the
//! node was compiled from and passes explicit padding factors.

// FxHash: the keys are short lists of node ids, and SipHash on them was a tenth of compiling all 100
// pairs of a 40-edge reachability (bench/scale.sh, `edges_40_all`). The table holds node ids and hashes
// the node they name, so a node's children are stored once, in `nodes` (a map keyed by a copy of them was
// two allocations a node, and 38 % of compiling a long disjunction was malloc).
use hashbrown::HashTable;
use rustc_hash::FxHasher;
use std::hash::{Hash, Hasher};

use super::{Circuit, Node, NodeId};
use crate::logic::{RandomVar, VarId};

pub(crate) struct CircuitBuilder {
    vars: Vec<RandomVar>,
    nodes: Vec<Node>,
    index: HashTable<NodeId>,
}

/// The hash of a node, with the constant as bits (as `same_node` compares it).
fn hash_node(node: &Node) -> u64 {
    let mut hasher = FxHasher::default();
    match node {
        Node::Indicator { var, value } => (0u8, var, value).hash(&mut hasher),
        Node::Const(value) => (1u8, value.to_bits()).hash(&mut hasher),
        Node::Product(children) => (2u8, children).hash(&mut hasher),
        Node::Sum(children) => (3u8, children).hash(&mut hasher),
    }
    hasher.finish()
}

/// Whether two nodes are the same node: constants by their bits (so `-0.0` and `0.0` stay apart, and a
/// NaN is itself), the rest structurally.
fn same_node(a: &Node, b: &Node) -> bool {
    match (a, b) {
        (Node::Const(x), Node::Const(y)) => x.to_bits() == y.to_bits(),
        _ => a == b,
    }
}

fn hash_of(nodes: &[Node], id: NodeId) -> u64 {
    nodes.get(id.0 as usize).map_or(0, hash_node)
}

impl CircuitBuilder {
    /// A builder with room for about `n_nodes` nodes (a guess; growing past it is fine, but each growth
    /// rehashes every key).
    pub(crate) fn with_capacity(vars: Vec<RandomVar>, n_nodes: usize) -> CircuitBuilder {
        CircuitBuilder {
            vars,
            nodes: Vec::with_capacity(n_nodes),
            index: HashTable::with_capacity(n_nodes),
        }
    }

    /// The number of nodes built so far.
    pub(crate) fn n_nodes(&self) -> usize {
        self.nodes.len()
    }

    /// The node `[var = value]`.
    pub(crate) fn indicator(&mut self, var: VarId, value: u32) -> NodeId {
        self.intern(Node::Indicator { var, value })
    }

    pub(crate) fn constant(&mut self, value: f64) -> NodeId {
        self.intern(Node::Const(value))
    }

    /// The sum over all values of `var`: the padding that makes a sum smooth.
    pub(crate) fn all_values(&mut self, var: VarId) -> NodeId {
        let n_values = self.vars.get(var.0 as usize).map_or(0, RandomVar::n_values);
        let children: Vec<NodeId> = (0..n_values)
            .map(|value| self.indicator(var, value))
            .collect();
        self.sum(children)
    }

    /// The product of the children; the caller guarantees they mention disjoint variables. Nested products
    /// are kept (not flattened) so that shared padding chains stay shared.
    pub(crate) fn product(&mut self, children: impl IntoIterator<Item = NodeId>) -> NodeId {
        let mut kept: Vec<NodeId> = Vec::new();
        for child in children {
            match self.node(child) {
                Node::Const(value) if *value == 0.0 => return self.constant(0.0),
                Node::Const(value) if *value == 1.0 => {}
                _ => kept.push(child),
            }
        }
        kept.sort_unstable();
        match kept.as_slice() {
            [] => self.constant(1.0),
            [only] => *only,
            _ => self.intern(Node::Product(kept)),
        }
    }

    /// The sum of the children, in the given order; the caller guarantees they are mutually exclusive and
    /// mention the same variables.
    pub(crate) fn sum(&mut self, children: impl IntoIterator<Item = NodeId>) -> NodeId {
        let kept: Vec<NodeId> = children
            .into_iter()
            .filter(|child| !matches!(self.node(*child), Node::Const(value) if *value == 0.0))
            .collect();
        match kept.as_slice() {
            [] => self.constant(0.0),
            [only] => *only,
            _ => self.intern(Node::Sum(kept)),
        }
    }

    /// The circuit of the nodes reachable from the roots (renumbered, order kept), so the constants and
    /// indicators that folding made dead do not reach the output.
    pub(crate) fn finish(self, roots: Vec<NodeId>) -> Result<Circuit, String> {
        let mut live = vec![false; self.nodes.len()];
        for root in &roots {
            if let Some(flag) = live.get_mut(root.0 as usize) {
                *flag = true;
            }
        }
        // Children precede parents, so one backward pass marks everything reachable.
        for (idx, node) in self.nodes.iter().enumerate().rev() {
            if live.get(idx) != Some(&true) {
                continue;
            }
            if let Node::Product(children) | Node::Sum(children) = node {
                for child in children {
                    if let Some(flag) = live.get_mut(child.0 as usize) {
                        *flag = true;
                    }
                }
            }
        }
        let mut renumber = vec![NodeId(u32::MAX); self.nodes.len()];
        let mut nodes = Vec::new();
        let map =
            |renumber: &[NodeId], id: &NodeId| renumber.get(id.0 as usize).copied().unwrap_or(*id);
        for (idx, node) in self.nodes.into_iter().enumerate() {
            if live.get(idx) != Some(&true) {
                continue;
            }
            if let Some(slot) = renumber.get_mut(idx) {
                *slot = NodeId(u32::try_from(nodes.len()).unwrap_or(u32::MAX));
            }
            nodes.push(match node {
                Node::Product(children) => {
                    Node::Product(children.iter().map(|c| map(&renumber, c)).collect())
                }
                Node::Sum(children) => {
                    Node::Sum(children.iter().map(|c| map(&renumber, c)).collect())
                }
                leaf => leaf,
            });
        }
        let roots = roots.iter().map(|root| map(&renumber, root)).collect();
        Circuit::new(self.vars, nodes, roots)
    }

    /// Whether the node is the constant zero (the compiler drops such children and skips their padding).
    pub(crate) fn is_zero(&self, id: NodeId) -> bool {
        matches!(self.node(id), Node::Const(value) if *value == 0.0)
    }

    fn node(&self, id: NodeId) -> &Node {
        const ZERO: Node = Node::Const(0.0);
        self.nodes.get(id.0 as usize).unwrap_or(&ZERO)
    }

    fn intern(&mut self, node: Node) -> NodeId {
        let hash = hash_node(&node);
        let nodes = &self.nodes;
        let found = self.index.find(hash, |id| {
            nodes
                .get(id.0 as usize)
                .is_some_and(|stored| same_node(stored, &node))
        });
        if let Some(id) = found {
            return *id;
        }
        let id = NodeId(u32::try_from(self.nodes.len()).unwrap_or(u32::MAX));
        self.nodes.push(node);
        let nodes = &self.nodes;
        self.index.insert_unique(hash, id, |id| hash_of(nodes, *id));
        id
    }
}
