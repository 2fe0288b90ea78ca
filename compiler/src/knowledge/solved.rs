//! The least fixpoints of cyclic components written out as circuits straight from their decision diagrams.
//!
//! `compile/fixpoint.rs` solves each cyclic component on reduced ordered BDDs and turns every diagram node
//! into a formula (`if leaf then high else low`). Compiling those formulas top-down gives a circuit of the
//! diagram's size, but pays per node for a memo lookup, a formula clone, variable-set merges and
//! padding searches: on all 100 pairs of the 40-edge reachability (ten components, 580 k live diagram
//! nodes) that was 14 s and most of 1.5 GB. When every leaf of a component is a Boolean variable, the
//! diagram *is* a decision circuit: a node on `v` is `[v = 1] * high * pad + [v = 0] * low * pad`, the
//! terminals are the context's `on_true` and `on_false`, and each pad is "one" over the variables the node
//! mentions and its child does not (the supports are bit sets, computed once per component, children
//! first: node ids are a topological order). The compiler uses this whenever it meets the formula of a
//! diagram node; anything else built on top (conditioning, conjunctions of components) takes the general
//! path, which is correct either way.

use rustc_hash::FxHashMap;

use super::{Compiled, Compiler, Context};
use crate::circuit::NodeId;
use crate::compile::bdd::{BddNode, BddTriple, BDD_FALSE, BDD_TRUE};
use crate::logic::{FormulaId, VarId};

/// One solved component whose leaves are Boolean variables: its diagram nodes and the variable of each
/// level.
pub(crate) struct SolvedDiagram {
    pub triples: Vec<BddTriple>,
    pub var_of_level: Vec<VarId>,
}

/// The solved components, and which diagram node each of their formulas is.
#[derive(Default)]
pub(crate) struct SolvedDiagrams {
    pub diagrams: Vec<SolvedDiagram>,
    pub node_of_formula: FxHashMap<FormulaId, (u32, BddNode)>,
}

/// Per component: the support of every node as a bit set over levels (`words` words a node).
pub(super) struct Supports {
    words: usize,
    bits: Vec<u64>,
}

impl Supports {
    fn of(diagram: &SolvedDiagram) -> Supports {
        let words = diagram.var_of_level.len().div_ceil(64).max(1);
        let mut bits = vec![0u64; diagram.triples.len() * words];
        for (idx, triple) in diagram.triples.iter().enumerate() {
            if idx as BddNode <= BDD_TRUE {
                continue;
            }
            for word in 0..words {
                let child_bits = |node: BddNode, bits: &[u64]| {
                    bits.get(node as usize * words + word).copied().unwrap_or(0)
                };
                let mut value = child_bits(triple.low, &bits) | child_bits(triple.high, &bits);
                if triple.level as usize / 64 == word {
                    value |= 1u64 << (triple.level % 64);
                }
                if let Some(slot) = bits.get_mut(idx * words + word) {
                    *slot = value;
                }
            }
        }
        Supports { words, bits }
    }

    fn row(&self, node: BddNode) -> &[u64] {
        let start = node as usize * self.words;
        self.bits.get(start..start + self.words).unwrap_or(&[])
    }
}

impl Compiler {
    /// The formula of diagram node `node` of component `component`, in `context`.
    pub(super) fn solved_node(
        &mut self,
        component: u32,
        root: BddNode,
        context: Context,
    ) -> Compiled {
        if let Some(stopped) = self.stopped() {
            return stopped;
        }
        let Some(diagram) = self.solved.diagrams.get(component as usize) else {
            return self.stopped_or_zero();
        };
        if self.supports.len() <= component as usize {
            self.supports.resize_with(component as usize + 1, || None);
        }
        if matches!(self.supports.get(component as usize), Some(None)) {
            let supports = Supports::of(diagram);
            if let Some(slot) = self.supports.get_mut(component as usize) {
                *slot = Some(supports);
            }
        }
        // The nodes under the root not written out in this context yet, children first.
        let mut pending: Vec<BddNode> = Vec::new();
        let mut stack = vec![root];
        let mut seen = rustc_hash::FxHashSet::default();
        while let Some(node) = stack.pop() {
            if node <= BDD_TRUE
                || self.solved_memo.contains_key(&(component, node, context))
                || !seen.insert(node)
            {
                continue;
            }
            pending.push(node);
            if let Some(triple) = diagram.triples.get(node as usize) {
                stack.push(triple.low);
                stack.push(triple.high);
            }
        }
        pending.sort_unstable();
        let var_of_level = diagram.var_of_level.clone();
        let triples: Vec<BddTriple> = pending
            .iter()
            .filter_map(|node| diagram.triples.get(*node as usize).copied())
            .collect();
        let Some(Some(supports)) = self.supports.get(component as usize) else {
            return self.stopped_or_zero();
        };
        // Each node's missing variables per child, taken before the builder is borrowed mutably.
        let missing: Vec<[Vec<VarId>; 2]> = pending
            .iter()
            .zip(&triples)
            .map(|(node, triple)| {
                let own = supports.row(*node);
                [triple.low, triple.high].map(|child| {
                    let child_row = supports.row(child);
                    let mut vars = Vec::new();
                    for (word, bits) in own.iter().enumerate() {
                        let mut left = bits & !child_row.get(word).copied().unwrap_or(0);
                        if word == triple.level as usize / 64 {
                            left &= !(1u64 << (triple.level % 64));
                        }
                        while left != 0 {
                            let level = word * 64 + left.trailing_zeros() as usize;
                            left &= left - 1;
                            vars.extend(var_of_level.get(level).copied());
                        }
                    }
                    vars
                })
            })
            .collect();
        for ((node, triple), missing) in pending.iter().zip(&triples).zip(missing) {
            let var = var_of_level
                .get(triple.level as usize)
                .copied()
                .unwrap_or(VarId(0));
            let mut children: Vec<NodeId> = Vec::with_capacity(2);
            for (value, (child, missing)) in [triple.low, triple.high]
                .into_iter()
                .zip(missing)
                .enumerate()
            {
                let child = self.solved_circuit(component, child, context);
                if self.builder.is_zero(child) {
                    continue;
                }
                let padding: Vec<NodeId> = missing
                    .into_iter()
                    .map(|other| self.builder.all_values(other))
                    .collect();
                let padding = self.builder.product(padding);
                let indicator = self.builder.indicator(var, value as u32);
                children.push(self.builder.product([indicator, child, padding]));
            }
            let sum = self.builder.sum(children);
            self.solved_memo.insert((component, *node, context), sum);
        }
        if self.builder.n_nodes() > self.node_budget {
            self.over_budget = true;
        }
        let node = self.solved_circuit(component, root, context);
        // One over the root's support.
        let mut pad_vars: Vec<VarId> = Vec::new();
        if let Some(Some(supports)) = self.supports.get(component as usize) {
            for (word, bits) in supports.row(root).iter().enumerate() {
                let mut left = *bits;
                while left != 0 {
                    let level = word * 64 + left.trailing_zeros() as usize;
                    left &= left - 1;
                    pad_vars.extend(var_of_level.get(level).copied());
                }
            }
        }
        let pad: Vec<NodeId> = pad_vars
            .into_iter()
            .map(|var| self.builder.all_values(var))
            .collect();
        let pad = self.builder.product(pad);
        Compiled { node, pad }
    }

    /// The circuit of a node already written out in `context` (terminals: the context's nodes).
    fn solved_circuit(&self, component: u32, node: BddNode, context: Context) -> NodeId {
        match node {
            BDD_FALSE => context.on_false,
            BDD_TRUE => context.on_true,
            _ => self
                .solved_memo
                .get(&(component, node, context))
                .copied()
                .unwrap_or(self.root_context.on_false),
        }
    }

    /// The zero node (a component that is not there: a builder bug, never user input).
    fn stopped_or_zero(&mut self) -> Compiled {
        self.stopped().unwrap_or(Compiled {
            node: self.root_context.on_false,
            pad: self.one,
        })
    }
}
