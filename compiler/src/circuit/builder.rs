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
    /// Each node's id with the low half of its hash: growing the table rehashes from the stored half
    /// (no look at the node, whose children are scattered over the heap), and a probe looks at a
    /// stored node only when the halves agree.
    index: HashTable<(NodeId, u32)>,
    /// The children of the product or sum being built, reused from call to call: a node that exists
    /// already is found from this slice, so only a new node allocates (once, at its exact length).
    scratch: Vec<NodeId>,
    /// The indicators of [`Self::all_values`], reused likewise.
    values_scratch: Vec<NodeId>,
    /// The leaves every branching asks for again, by position instead of by hash (a probe of a large
    /// table is a cache miss): for each variable, from `leaf_start[var]`, its indicators in value order and
    /// then its "sum over all values"; [`UNSET`] until built.
    leaf_ids: Vec<NodeId>,
    leaf_start: Vec<usize>,
    /// The constants zero and one, once built.
    zero_one: [NodeId; 2],
}

/// A slot of [`CircuitBuilder::leaf_ids`] or [`CircuitBuilder::zero_one`] not built yet.
const UNSET: NodeId = NodeId(u32::MAX);

/// Which of the two junctions a node is, for hashing a node from its children alone.
#[derive(Clone, Copy)]
enum JunctionKind {
    Product,
    Sum,
}

/// The hash of a node, with the constant as bits (as `same_node` compares it).
fn hash_node(node: &Node) -> u64 {
    match node {
        Node::Product(children) => hash_junction(JunctionKind::Product, children),
        Node::Sum(children) => hash_junction(JunctionKind::Sum, children),
        Node::Indicator { var, value } => {
            let mut hasher = FxHasher::default();
            (0u8, var, value).hash(&mut hasher);
            hasher.finish()
        }
        Node::Const(value) => {
            let mut hasher = FxHasher::default();
            (1u8, value.to_bits()).hash(&mut hasher);
            hasher.finish()
        }
    }
}

/// The hash of a product or sum of these children (what [`hash_node`] gives for the stored node).
fn hash_junction(kind: JunctionKind, children: &[NodeId]) -> u64 {
    let mut hasher = FxHasher::default();
    let tag: u8 = match kind {
        JunctionKind::Product => 2,
        JunctionKind::Sum => 3,
    };
    (tag, children).hash(&mut hasher);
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

/// The table's hash of an entry: the stored half of the node's hash, spread again over 64 bits (the table
/// takes its buckets from the low bits and its tags from the top seven).
fn table_hash(half: u32) -> u64 {
    u64::from(half).wrapping_mul(0x9e37_79b9_7f4a_7c15)
}

impl CircuitBuilder {
    /// A builder with room for about `n_nodes` nodes (a guess; growing past it is fine, but each growth
    /// rehashes every key).
    pub(crate) fn with_capacity(vars: Vec<RandomVar>, n_nodes: usize) -> CircuitBuilder {
        let mut leaf_start = Vec::with_capacity(vars.len() + 1);
        let mut n_slots = 0;
        for var in &vars {
            leaf_start.push(n_slots);
            n_slots += var.n_values() as usize + 1;
        }
        leaf_start.push(n_slots);
        CircuitBuilder {
            vars,
            nodes: Vec::with_capacity(n_nodes),
            index: HashTable::with_capacity(n_nodes),
            scratch: Vec::new(),
            values_scratch: Vec::new(),
            leaf_ids: vec![UNSET; n_slots],
            leaf_start,
            zero_one: [UNSET; 2],
        }
    }

    /// The number of nodes built so far.
    pub(crate) fn n_nodes(&self) -> usize {
        self.nodes.len()
    }

    /// The node `[var = value]`.
    pub(crate) fn indicator(&mut self, var: VarId, value: u32) -> NodeId {
        let n_values = self.n_values(var);
        let value_slot = (value as usize) < n_values;
        match self
            .leaf_slot(var, value as usize, n_values)
            .filter(|_| value_slot)
        {
            Some(slot) => self.cached(slot, |builder| {
                builder.intern(Node::Indicator { var, value })
            }),
            None => self.intern(Node::Indicator { var, value }),
        }
    }

    pub(crate) fn constant(&mut self, value: f64) -> NodeId {
        let idx = if value.to_bits() == 0.0f64.to_bits() {
            0
        } else if value.to_bits() == 1.0f64.to_bits() {
            1
        } else {
            return self.intern(Node::Const(value));
        };
        match self.zero_one.get(idx).copied() {
            Some(id) if id != UNSET => id,
            _ => {
                let id = self.intern(Node::Const(value));
                if let Some(slot) = self.zero_one.get_mut(idx) {
                    *slot = id;
                }
                id
            }
        }
    }

    /// The sum over all values of `var`: the padding that makes a sum smooth.
    pub(crate) fn all_values(&mut self, var: VarId) -> NodeId {
        let n_values = self.n_values(var);
        let build = |builder: &mut CircuitBuilder| {
            let mut children = std::mem::take(&mut builder.values_scratch);
            children.clear();
            children.extend((0..n_values).map(|value| builder.indicator(var, value as u32)));
            let sum = builder.sum(children.iter().copied());
            builder.values_scratch = children;
            sum
        };
        match self.leaf_slot(var, n_values, n_values) {
            Some(slot) => self.cached(slot, build),
            None => build(self),
        }
    }

    fn n_values(&self, var: VarId) -> usize {
        self.vars
            .get(var.0 as usize)
            .map_or(0, |var| var.n_values() as usize)
    }

    /// The slot of `var`'s leaf `idx` (a value, or `n_values` for the sum over all values).
    fn leaf_slot(&self, var: VarId, idx: usize, n_values: usize) -> Option<usize> {
        let start = self.leaf_start.get(var.0 as usize).copied()?;
        (idx <= n_values).then_some(start + idx)
    }

    /// The node in `slot`, built by `build` the first time.
    fn cached(&mut self, slot: usize, build: impl FnOnce(&mut CircuitBuilder) -> NodeId) -> NodeId {
        match self.leaf_ids.get(slot).copied() {
            Some(id) if id != UNSET => id,
            _ => {
                let id = build(self);
                if let Some(stored) = self.leaf_ids.get_mut(slot) {
                    *stored = id;
                }
                id
            }
        }
    }

    /// The product of the children; the caller guarantees they mention disjoint variables. Nested products
    /// are kept (not flattened) so that shared padding chains stay shared.
    pub(crate) fn product(&mut self, children: impl IntoIterator<Item = NodeId>) -> NodeId {
        let mut kept = std::mem::take(&mut self.scratch);
        kept.clear();
        for child in children {
            match self.node(child) {
                Node::Const(value) if *value == 0.0 => {
                    self.scratch = kept;
                    return self.constant(0.0);
                }
                Node::Const(value) if *value == 1.0 => {}
                _ => kept.push(child),
            }
        }
        kept.sort_unstable();
        let id = match kept.as_slice() {
            [] => self.constant(1.0),
            [only] => *only,
            _ => self.intern_junction(JunctionKind::Product, &kept),
        };
        self.scratch = kept;
        id
    }

    /// The sum of the children, in the given order; the caller guarantees they are mutually exclusive and
    /// mention the same variables.
    pub(crate) fn sum(&mut self, children: impl IntoIterator<Item = NodeId>) -> NodeId {
        let mut kept = std::mem::take(&mut self.scratch);
        kept.clear();
        for child in children {
            if !self.is_zero(child) {
                kept.push(child);
            }
        }
        let id = match kept.as_slice() {
            [] => self.constant(0.0),
            [only] => *only,
            _ => self.intern_junction(JunctionKind::Sum, &kept),
        };
        self.scratch = kept;
        id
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
        let mut nodes = Vec::with_capacity(live.iter().filter(|flag| **flag).count());
        let map =
            |renumber: &[NodeId], id: &NodeId| renumber.get(id.0 as usize).copied().unwrap_or(*id);
        for (idx, node) in self.nodes.into_iter().enumerate() {
            if live.get(idx) != Some(&true) {
                continue;
            }
            if let Some(slot) = renumber.get_mut(idx) {
                *slot = NodeId(u32::try_from(nodes.len()).unwrap_or(u32::MAX));
            }
            // Renumbered in place: the children's vectors move into the circuit as they are.
            let mut node = node;
            if let Node::Product(children) | Node::Sum(children) = &mut node {
                for child in children.iter_mut() {
                    *child = map(&renumber, child);
                }
            }
            nodes.push(node);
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
        let half = hash_node(&node) as u32;
        let nodes = &self.nodes;
        let found = self.index.find(table_hash(half), |(id, stored_half)| {
            *stored_half == half
                && nodes
                    .get(id.0 as usize)
                    .is_some_and(|stored| same_node(stored, &node))
        });
        if let Some((id, _)) = found {
            return *id;
        }
        self.insert_new(half, node)
    }

    /// A product or sum of these children, looked up by the slice, so that only a new node copies them.
    fn intern_junction(&mut self, kind: JunctionKind, children: &[NodeId]) -> NodeId {
        let half = hash_junction(kind, children) as u32;
        let nodes = &self.nodes;
        let found = self.index.find(table_hash(half), |(id, stored_half)| {
            *stored_half == half
                && matches!(
                    (kind, nodes.get(id.0 as usize)),
                    (JunctionKind::Product, Some(Node::Product(stored)))
                        | (JunctionKind::Sum, Some(Node::Sum(stored)))
                        if stored.as_slice() == children
                )
        });
        if let Some((id, _)) = found {
            return *id;
        }
        let node = match kind {
            JunctionKind::Product => Node::Product(children.to_vec()),
            JunctionKind::Sum => Node::Sum(children.to_vec()),
        };
        self.insert_new(half, node)
    }

    fn insert_new(&mut self, half: u32, node: Node) -> NodeId {
        let id = NodeId(u32::try_from(self.nodes.len()).unwrap_or(u32::MAX));
        self.nodes.push(node);
        self.index
            .insert_unique(table_hash(half), (id, half), |(_, half)| table_hash(*half));
        id
    }
}
