//! Hash-consed construction of a [`Circuit`], used by the knowledge compiler.
//!
//! Every distinct node is stored once. Constructors fold constants (a product with a zero child is zero,
//! neutral constants disappear, a one-child node is its child) and sort product children, so equal
//! subcircuits share one node. Sums are never reordered: a sum is a decision on one variable and its
//! children keep the variable's value order. The builder tracks the sorted set of variables below each
//! node, which `smooth_sum` uses to pad every child of a sum for the variables it lacks.
//!
//! Padding in linear size: padding a child with one "sum over all values" node per missing variable costs
//! O(k) edges per sum in a noisy-or chain and O(k^2) overall. Instead the missing variables are covered by
//! the siblings' own structure: `padding(n)` is a copy of subcircuit `n` with every indicator replaced by
//! the sum over its variable's values (and every sum by its first child's padding), memoised per node, and
//! `cover` uses it for each maximal sibling subcircuit whose variables are all missing. Single variables
//! left over get their own "sum over all values" node.

use std::collections::{HashMap, HashSet};
use std::rc::Rc;

use super::{Circuit, Node, NodeId};
use crate::logic::{RandomVar, VarId};

/// The hash key of a node: like [`Node`] but with the constant as bits, so it can be hashed.
#[derive(Clone, PartialEq, Eq, Hash)]
enum Key {
    Indicator(VarId, u32),
    Const(u64),
    Product(Vec<NodeId>),
    Sum(Vec<NodeId>),
}

pub(crate) struct CircuitBuilder {
    vars: Vec<RandomVar>,
    nodes: Vec<Node>,
    /// Sorted variable ids mentioned below each node.
    var_sets: Vec<Rc<[u32]>>,
    index: HashMap<Key, NodeId>,
    /// `padding(node)` results.
    paddings: HashMap<NodeId, NodeId>,
}

impl CircuitBuilder {
    pub(crate) fn new(vars: Vec<RandomVar>) -> CircuitBuilder {
        CircuitBuilder {
            vars,
            nodes: Vec::new(),
            var_sets: Vec::new(),
            index: HashMap::new(),
            paddings: HashMap::new(),
        }
    }

    /// The node `[var = value]`.
    pub(crate) fn indicator(&mut self, var: VarId, value: u32) -> NodeId {
        self.intern(
            Key::Indicator(var, value),
            Node::Indicator { var, value },
            Rc::from([var.0]),
        )
    }

    pub(crate) fn constant(&mut self, value: f64) -> NodeId {
        self.intern(
            Key::Const(value.to_bits()),
            Node::Const(value),
            Rc::from([]),
        )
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
            _ => {
                let var_sets = self.union(&kept);
                self.intern(Key::Product(kept.clone()), Node::Product(kept), var_sets)
            }
        }
    }

    /// The sum of the children, in the given order; the caller guarantees they are mutually exclusive and
    /// mention the same variables (use `smooth_sum` otherwise).
    pub(crate) fn sum(&mut self, children: impl IntoIterator<Item = NodeId>) -> NodeId {
        let kept: Vec<NodeId> = children
            .into_iter()
            .filter(|child| !matches!(self.node(*child), Node::Const(value) if *value == 0.0))
            .collect();
        match kept.as_slice() {
            [] => self.constant(0.0),
            [only] => *only,
            _ => {
                let var_sets = self.union(&kept);
                self.intern(Key::Sum(kept.clone()), Node::Sum(kept), var_sets)
            }
        }
    }

    /// The sum of mutually exclusive children, each first multiplied by padding for the variables that
    /// other children mention and it does not. A padded product child is rebuilt with the padding as extra
    /// factors, so its direct indicator (what makes the sum a recognisable decision) stays direct.
    pub(crate) fn smooth_sum(&mut self, children: Vec<NodeId>) -> NodeId {
        let children: Vec<NodeId> = children
            .into_iter()
            .filter(|child| !matches!(self.node(*child), Node::Const(value) if *value == 0.0))
            .collect();
        let all = self.union(&children);
        let mut padded = Vec::with_capacity(children.len());
        for (idx, child) in children.iter().enumerate() {
            let own = self.vars_of(*child);
            let mut need: HashSet<u32> = all
                .iter()
                .copied()
                .filter(|var| own.binary_search(var).is_err())
                .collect();
            if need.is_empty() {
                padded.push(*child);
                continue;
            }
            let mut factors = match self.node(*child) {
                Node::Product(grand) => grand.clone(),
                _ => vec![*child],
            };
            for (other_idx, other) in children.iter().enumerate() {
                if other_idx != idx && !need.is_empty() {
                    self.cover(*other, &mut need, &mut factors);
                }
            }
            let mut rest: Vec<u32> = need.into_iter().collect();
            rest.sort_unstable();
            factors.extend(rest.into_iter().map(|var| self.all_values(VarId(var))));
            padded.push(self.product(factors));
        }
        self.sum(padded)
    }

    /// Pushes padding factors for the variables of `node` that are in `need` (and removes them from it),
    /// reusing `padding(sub)` for every maximal subcircuit whose variables are all needed.
    fn cover(&mut self, node: NodeId, need: &mut HashSet<u32>, factors: &mut Vec<NodeId>) {
        let vars = self.vars_of(node);
        if vars.is_empty() || vars.iter().all(|var| !need.contains(var)) {
            return;
        }
        if vars.iter().all(|var| need.contains(var)) {
            factors.push(self.padding(node));
            for var in vars.iter() {
                need.remove(var);
            }
            return;
        }
        match self.node(node).clone() {
            Node::Product(children) => {
                for child in children {
                    self.cover(child, need, factors);
                }
            }
            // A smooth sum's children all mention the sum's variables; the first stands for all.
            Node::Sum(children) => {
                if let Some(first) = children.first() {
                    self.cover(*first, need, factors);
                }
            }
            Node::Indicator { .. } | Node::Const(_) => {}
        }
    }

    /// A node equal to the sum over all assignments of `node`'s variables (1 for weights summing to one),
    /// built with the shape of `node` and memoised, so padding costs at most one node per circuit node.
    fn padding(&mut self, node: NodeId) -> NodeId {
        if let Some(pad) = self.paddings.get(&node) {
            return *pad;
        }
        let pad = match self.node(node).clone() {
            Node::Indicator { var, .. } => self.all_values(var),
            Node::Const(_) => self.constant(1.0),
            Node::Product(children) => {
                let pads: Vec<NodeId> = children
                    .into_iter()
                    .map(|child| self.padding(child))
                    .collect();
                self.product(pads)
            }
            Node::Sum(children) => match children.first() {
                Some(first) => self.padding(*first),
                None => self.constant(1.0),
            },
        };
        self.paddings.insert(node, pad);
        pad
    }

    /// The sorted variables mentioned below a node.
    pub(crate) fn vars_of(&self, id: NodeId) -> Rc<[u32]> {
        self.var_sets
            .get(id.0 as usize)
            .cloned()
            .unwrap_or_else(|| Rc::from([]))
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

    fn node(&self, id: NodeId) -> &Node {
        const ZERO: Node = Node::Const(0.0);
        self.nodes.get(id.0 as usize).unwrap_or(&ZERO)
    }

    fn union(&self, children: &[NodeId]) -> Rc<[u32]> {
        let mut all: Vec<u32> = children
            .iter()
            .flat_map(|child| self.vars_of(*child).to_vec())
            .collect();
        all.sort_unstable();
        all.dedup();
        Rc::from(all)
    }

    fn intern(&mut self, key: Key, node: Node, var_set: Rc<[u32]>) -> NodeId {
        if let Some(id) = self.index.get(&key) {
            return *id;
        }
        let id = NodeId(u32::try_from(self.nodes.len()).unwrap_or(u32::MAX));
        self.nodes.push(node);
        self.var_sets.push(var_set);
        self.index.insert(key, id);
        id
    }
}
