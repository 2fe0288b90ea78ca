//! A circuit planned for batch evaluation: the [`Plan`] the chunk kernel runs.
//!
//! Built once from a compiled [`Circuit`], it sorts every node by what it costs per cell:
//!
//! - a leaf whose weight is a constant, or a normal interval with constant parameters (a perception
//!   fact such as `velocity(z) ~ normal(0.3, 0.1)`), becomes an [`Operand::Const`], computed once by the
//!   scalar path's own `Weight::value`; an op whose operands are all constants is folded the same way;
//! - a leaf that reads an input column as is (`over(X, red)`) or as `1 - input` becomes an operand that
//!   the first op reading it takes straight from the column ("leaves fused into their first operation"):
//!   it is never copied into the scratch;
//! - the normal interval leaves of one per-cell distribution (`distance(X, yellow)`, mean and sigma from
//!   two columns) share a [`NormalGroup`]: per cell the standardised distance `z = (t - mu) / sigma` and
//!   the tail `erfc(|z| / sqrt 2)` are computed once per distinct finite threshold `t`, and every interval
//!   of the group is formed from them with the scalar path's case analysis (upper tails above the mean,
//!   lower tails below it, the complement when the interval straddles it);
//! - any other per-cell weight (uniform, beta, exponential with parameters from columns) is a
//!   [`GenericLeaf`] filled by `Weight::fill`, exactly as before;
//! - the remaining sums and products are [`PlanOp`]s over operands, in the circuit's node order, and an
//!   op of one operand is an alias of it.
//!
//! The layout (which slots exist and which entry writes them) depends only on the circuit's structure and
//! on which weights are constant, never on the constants' values, so that a circuit recompiled with a new
//! perception value keeps its slots and a cached slot column stays meaningful ([`Plan::same_layout`]).
//!
//! Every value a cell gets is the scalar path's value up to the `erfc` implementation (1e-15 relative,
//! see `erfc.rs`): the same operations on the same operands in the same order. [`Plan::dirty`] answers
//! which entries depend on a set of changed inputs or leaves, for the incremental re-evaluation.

use coco_compiler::{Circuit, Distribution, Node, Scalar, Weight};

/// Where an op, a root or a distribution parameter reads a value from.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Operand {
    Const(f64),
    /// Input column `k`, as is.
    Column(u32),
    /// `1 - column k`.
    OneMinusColumn(u32),
    /// A scratch slot written earlier in the chunk.
    Slot(u32),
}

/// The per-cell normal distribution shared by several interval leaves.
#[derive(Clone, Debug, PartialEq)]
pub struct NormalGroup {
    pub mu: Operand,
    pub sigma: Operand,
    /// The distinct interval ends, sorted; the infinite ones too, so that `z` is the scalar path's
    /// `(lo - mu) / sigma` in every case (NaN for an infinite mean included).
    pub thresholds: Vec<f64>,
    /// Per threshold: the slot of `z = (t - mu) / sigma` and the slot of `erfc(|z| / sqrt 2)`.
    pub z_slots: Vec<u32>,
    pub tail_slots: Vec<u32>,
}

/// `P(lo < X <= hi)` of a group's distribution, into `slot`; `lo` and `hi` index the group's thresholds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NormalLeaf {
    pub group: u32,
    pub lo: u32,
    pub hi: u32,
    /// The ends themselves, for the point mass of `sigma = 0`.
    pub lo_value: f64,
    pub hi_value: f64,
    pub slot: u32,
}

/// A per-cell weight the kernel does not specialise, filled by `Weight::fill`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GenericLeaf {
    pub weight: Weight,
    pub slot: u32,
}

/// The sum or product of `operands[start..end]`, into `slot`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlanOp {
    pub is_product: bool,
    pub start: u32,
    pub end: u32,
    pub slot: u32,
}

/// What each circuit node became, for mapping changes onto plan entries.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Origin {
    /// A constant or a column operand: no work per cell of its own.
    Operand,
    NormalLeaf(u32),
    GenericLeaf(u32),
    Op(u32),
}

#[derive(Clone, Debug, PartialEq)]
pub struct Plan {
    pub(crate) n_inputs: usize,
    pub(crate) n_slots: usize,
    pub(crate) groups: Vec<NormalGroup>,
    pub(crate) normal_leaves: Vec<NormalLeaf>,
    pub(crate) generic_leaves: Vec<GenericLeaf>,
    pub(crate) ops: Vec<PlanOp>,
    pub(crate) operands: Vec<Operand>,
    pub(crate) roots: Vec<Operand>,
    /// Per circuit node: its operand, the plan entry computing it, the input columns its weight reads
    /// (leaves) and its children (`node_children[node_child_ranges[i]]`).
    node_operands: Vec<Operand>,
    node_origins: Vec<Origin>,
    node_columns: Vec<Vec<u32>>,
    node_children: Vec<u32>,
    node_child_ranges: Vec<(u32, u32)>,
}

/// Which plan entries to compute: the full plan, or the part that depends on a change.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Selection {
    pub groups: Vec<bool>,
    pub normal_leaves: Vec<bool>,
    pub generic_leaves: Vec<bool>,
    pub ops: Vec<bool>,
}

/// What changed since the last evaluation: input columns, and circuit nodes whose weight changed.
#[derive(Clone, Debug, Default, PartialEq, Eq, PartialOrd, Ord)]
pub struct Change {
    pub columns: Vec<u32>,
    pub nodes: Vec<u32>,
}

fn scalar_operand(scalar: Scalar) -> Operand {
    match scalar {
        Scalar::Const(value) => Operand::Const(value),
        Scalar::Input(id) => Operand::Column(id.0),
    }
}

impl Plan {
    pub fn new(circuit: &Circuit) -> Plan {
        let mut plan = Plan {
            n_inputs: 0,
            n_slots: 0,
            groups: Vec::new(),
            normal_leaves: Vec::new(),
            generic_leaves: Vec::new(),
            ops: Vec::new(),
            operands: Vec::new(),
            roots: Vec::new(),
            node_operands: Vec::with_capacity(circuit.n_nodes()),
            node_origins: Vec::with_capacity(circuit.n_nodes()),
            node_columns: Vec::with_capacity(circuit.n_nodes()),
            node_children: Vec::new(),
            node_child_ranges: Vec::with_capacity(circuit.n_nodes()),
        };
        let mut group_keys: Vec<(Operand, Operand)> = Vec::new();
        // Leaves of per-cell normals are planned after the group's thresholds are all known.
        let mut pending_normals: Vec<(usize, u32, f64, f64)> = Vec::new();
        for node in circuit.nodes() {
            let start = to_u32(plan.node_children.len());
            let mut columns = Vec::new();
            match node {
                Node::Product(children) | Node::Sum(children) => {
                    plan.node_children
                        .extend(children.iter().map(|child| child.0));
                }
                Node::Indicator { var, value } => {
                    if let Some(weight) = circuit
                        .vars()
                        .get(var.0 as usize)
                        .and_then(|var| var.weights.get(*value as usize))
                    {
                        columns = weight_columns(weight);
                    }
                }
                Node::Const(_) => {}
            }
            plan.node_child_ranges
                .push((start, to_u32(plan.node_children.len())));
            plan.node_columns.push(columns);
            let (operand, origin) = match node {
                Node::Const(value) => (Operand::Const(*value), Origin::Operand),
                Node::Indicator { var, value } => {
                    let weight = circuit
                        .vars()
                        .get(var.0 as usize)
                        .and_then(|var| var.weights.get(*value as usize))
                        .copied()
                        .unwrap_or(Weight::Const(f64::NAN));
                    if let Some(id) = weight.max_input() {
                        plan.n_inputs = plan.n_inputs.max(id.0 as usize + 1);
                    }
                    match weight {
                        Weight::Const(value) => (Operand::Const(value), Origin::Operand),
                        Weight::Input(id) => (Operand::Column(id.0), Origin::Operand),
                        Weight::OneMinusInput(id) => {
                            (Operand::OneMinusColumn(id.0), Origin::Operand)
                        }
                        Weight::Interval { .. } if weight.max_input().is_none() => {
                            (Operand::Const(weight.value(&[])), Origin::Operand)
                        }
                        Weight::Interval {
                            dist: Distribution::Normal { mu, sigma },
                            lo,
                            hi,
                        } if !lo.is_nan() && !hi.is_nan() && lo < hi => {
                            let key = (scalar_operand(mu), scalar_operand(sigma));
                            let group = match group_keys.iter().position(|k| *k == key) {
                                Some(group) => group,
                                None => {
                                    group_keys.push(key);
                                    plan.groups.push(NormalGroup {
                                        mu: key.0,
                                        sigma: key.1,
                                        thresholds: Vec::new(),
                                        z_slots: Vec::new(),
                                        tail_slots: Vec::new(),
                                    });
                                    group_keys.len() - 1
                                }
                            };
                            if let Some(group) = plan.groups.get_mut(group) {
                                for bound in [lo, hi] {
                                    if !group.thresholds.contains(&bound) {
                                        group.thresholds.push(bound);
                                    }
                                }
                            }
                            let slot = plan.new_slot();
                            let leaf = to_u32(pending_normals.len());
                            pending_normals.push((group, slot, lo, hi));
                            (Operand::Slot(slot), Origin::NormalLeaf(leaf))
                        }
                        Weight::Interval { .. } => {
                            // A constant NaN/empty interval, or a per-cell non-normal distribution.
                            let slot = plan.new_slot();
                            plan.generic_leaves.push(GenericLeaf { weight, slot });
                            (
                                Operand::Slot(slot),
                                Origin::GenericLeaf(to_u32(plan.generic_leaves.len() - 1)),
                            )
                        }
                    }
                }
                Node::Product(children) | Node::Sum(children) => {
                    let is_product = matches!(node, Node::Product(_));
                    let operands: Vec<Operand> = children
                        .iter()
                        .map(|child| {
                            plan.node_operands
                                .get(child.0 as usize)
                                .copied()
                                .unwrap_or(Operand::Const(f64::NAN))
                        })
                        .collect();
                    plan.plan_op(is_product, &operands)
                }
            };
            plan.node_operands.push(operand);
            plan.node_origins.push(origin);
        }
        for group in &mut plan.groups {
            group.thresholds.sort_by(f64::total_cmp);
        }
        for group_idx in 0..plan.groups.len() {
            for _ in 0..plan.groups[group_idx].thresholds.len() {
                let z_slot = plan.new_slot();
                let tail_slot = plan.new_slot();
                plan.groups[group_idx].z_slots.push(z_slot);
                plan.groups[group_idx].tail_slots.push(tail_slot);
            }
        }
        for (group, slot, lo, hi) in pending_normals {
            let thresholds = plan
                .groups
                .get(group)
                .map_or(&[][..], |g| g.thresholds.as_slice());
            let bound =
                |value: f64| to_u32(thresholds.iter().position(|t| *t == value).unwrap_or(0));
            plan.normal_leaves.push(NormalLeaf {
                group: to_u32(group),
                lo: bound(lo),
                hi: bound(hi),
                lo_value: lo,
                hi_value: hi,
                slot,
            });
        }
        plan.roots = circuit
            .roots()
            .iter()
            .map(|root| {
                plan.node_operands
                    .get(root.0 as usize)
                    .copied()
                    .unwrap_or(Operand::Const(f64::NAN))
            })
            .collect();
        plan
    }

    fn new_slot(&mut self) -> u32 {
        self.n_slots += 1;
        to_u32(self.n_slots - 1)
    }

    /// An op over `operands`, folded when it needs no per-cell work.
    fn plan_op(&mut self, is_product: bool, operands: &[Operand]) -> (Operand, Origin) {
        match operands {
            [] => (
                Operand::Const(if is_product { 1.0 } else { 0.0 }),
                Origin::Operand,
            ),
            // Sum or product of one value is that value (the kernel would copy it).
            // (Its node is then dirty exactly when the child is: nothing of its own to recompute.)
            [single] => (*single, Origin::Operand),
            _ if operands.iter().all(|o| matches!(o, Operand::Const(_))) => {
                let mut values = operands.iter().map(|o| match o {
                    Operand::Const(value) => *value,
                    _ => f64::NAN,
                });
                let first = values.next().unwrap_or(f64::NAN);
                let folded = values.fold(
                    first,
                    |acc, value| {
                        if is_product {
                            acc * value
                        } else {
                            acc + value
                        }
                    },
                );
                (Operand::Const(folded), Origin::Operand)
            }
            _ => {
                let start = to_u32(self.operands.len());
                self.operands.extend_from_slice(operands);
                let slot = self.new_slot();
                self.ops.push(PlanOp {
                    is_product,
                    start,
                    end: to_u32(self.operands.len()),
                    slot,
                });
                (Operand::Slot(slot), Origin::Op(to_u32(self.ops.len() - 1)))
            }
        }
    }

    /// The number of input columns the plan reads.
    pub fn n_inputs(&self) -> usize {
        self.n_inputs
    }

    pub fn n_roots(&self) -> usize {
        self.roots.len()
    }

    /// Scratch slots per cell of a chunk.
    pub fn n_slots(&self) -> usize {
        self.n_slots
    }

    /// Sums and products evaluated per cell (after folding).
    pub fn n_ops(&self) -> usize {
        self.ops.len()
    }

    /// Everything.
    pub fn full(&self) -> Selection {
        Selection {
            groups: vec![true; self.groups.len()],
            normal_leaves: vec![true; self.normal_leaves.len()],
            generic_leaves: vec![true; self.generic_leaves.len()],
            ops: vec![true; self.ops.len()],
        }
    }

    /// The entries whose values depend on `change`: a node is dirty when its weight changed, when it
    /// reads a changed column, or when a child is dirty; a dirty group recomputes all its leaves.
    pub fn dirty(&self, change: &Change) -> Selection {
        let mut selection = Selection {
            groups: vec![false; self.groups.len()],
            normal_leaves: vec![false; self.normal_leaves.len()],
            generic_leaves: vec![false; self.generic_leaves.len()],
            ops: vec![false; self.ops.len()],
        };
        let mut node_dirty = vec![false; self.node_origins.len()];
        for idx in 0..self.node_origins.len() {
            let (start, end) = self.node_child_ranges.get(idx).copied().unwrap_or((0, 0));
            let children = self
                .node_children
                .get(start as usize..end as usize)
                .unwrap_or(&[]);
            let dirty = change.nodes.contains(&to_u32(idx))
                || self
                    .node_columns
                    .get(idx)
                    .is_some_and(|columns| columns.iter().any(|k| change.columns.contains(k)))
                || children
                    .iter()
                    .any(|child| node_dirty.get(*child as usize).copied().unwrap_or(false));
            if !dirty {
                continue;
            }
            node_dirty[idx] = true;
            match self.node_origins.get(idx) {
                Some(Origin::NormalLeaf(leaf)) => {
                    if let Some(group) = self.normal_leaves.get(*leaf as usize).map(|l| l.group) {
                        set(&mut selection.groups, group);
                    }
                }
                Some(Origin::GenericLeaf(leaf)) => set(&mut selection.generic_leaves, *leaf),
                Some(Origin::Op(op)) => set(&mut selection.ops, *op),
                Some(Origin::Operand) | None => {}
            }
        }
        for (leaf, dirty) in self.normal_leaves.iter().zip(&mut selection.normal_leaves) {
            *dirty = selection
                .groups
                .get(leaf.group as usize)
                .copied()
                .unwrap_or(false);
        }
        selection
    }

    /// True when `other` has the same slots written by the same entries (constants may differ).
    pub fn same_layout(&self, other: &Plan) -> bool {
        let kind = |operand: &Operand| match operand {
            Operand::Const(_) => Operand::Const(0.0),
            other => *other,
        };
        let same_operands = |a: &[Operand], b: &[Operand]| {
            a.len() == b.len() && a.iter().zip(b).all(|(a, b)| kind(a) == kind(b))
        };
        let group_shape = |g: &NormalGroup| {
            (
                kind(&g.mu),
                kind(&g.sigma),
                g.z_slots.clone(),
                g.tail_slots.clone(),
            )
        };
        self.n_slots == other.n_slots
            && self.n_inputs == other.n_inputs
            && self.ops == other.ops
            && same_operands(&self.operands, &other.operands)
            && same_operands(&self.roots, &other.roots)
            && self.normal_leaves == other.normal_leaves
            && self.groups.len() == other.groups.len()
            && self
                .groups
                .iter()
                .zip(&other.groups)
                .all(|(a, b)| group_shape(a) == group_shape(b))
            && self.generic_leaves.len() == other.generic_leaves.len()
            && self
                .generic_leaves
                .iter()
                .zip(&other.generic_leaves)
                .all(|(a, b)| a.slot == b.slot)
    }

    /// The slots that a selection's entries read but do not write: the values to keep from the last full
    /// evaluation so that only the selection needs recomputing.
    pub fn frontier(&self, selection: &Selection) -> Vec<u32> {
        let mut written = vec![false; self.n_slots];
        let mut frontier = Vec::new();
        for (group, _) in self.selected_groups(selection) {
            for slot in group.z_slots.iter().chain(&group.tail_slots) {
                set(&mut written, *slot);
            }
        }
        for (idx, leaf) in self.normal_leaves.iter().enumerate() {
            if selection.normal_leaves.get(idx).copied().unwrap_or(false) {
                set(&mut written, leaf.slot);
            }
        }
        for (idx, leaf) in self.generic_leaves.iter().enumerate() {
            if selection.generic_leaves.get(idx).copied().unwrap_or(false) {
                set(&mut written, leaf.slot);
            }
        }
        let note = |operand: &Operand, written: &[bool], frontier: &mut Vec<u32>| {
            if let Operand::Slot(slot) = operand {
                if !written.get(*slot as usize).copied().unwrap_or(true) && !frontier.contains(slot)
                {
                    frontier.push(*slot);
                }
            }
        };
        for (idx, op) in self.ops.iter().enumerate() {
            if !selection.ops.get(idx).copied().unwrap_or(false) {
                continue;
            }
            for operand in self
                .operands
                .get(op.start as usize..op.end as usize)
                .unwrap_or(&[])
            {
                note(operand, &written, &mut frontier);
            }
            set(&mut written, op.slot);
        }
        for root in &self.roots {
            note(root, &written, &mut frontier);
        }
        frontier.sort_unstable();
        frontier
    }

    fn selected_groups<'a>(
        &'a self,
        selection: &'a Selection,
    ) -> impl Iterator<Item = (&'a NormalGroup, usize)> + 'a {
        self.groups
            .iter()
            .enumerate()
            .filter(|(idx, _)| selection.groups.get(*idx).copied().unwrap_or(false))
            .map(|(idx, group)| (group, idx))
    }

    /// The circuit nodes whose leaf weights differ between two circuits of the same structure, or `None`
    /// when the structures differ (then only a full evaluation of the new plan is right).
    pub fn changed_nodes(old: &Circuit, new: &Circuit) -> Option<Vec<u32>> {
        if old.nodes() != new.nodes() || old.roots() != new.roots() {
            return None;
        }
        if old.vars().len() != new.vars().len() {
            return None;
        }
        let mut changed = Vec::new();
        for (idx, node) in new.nodes().iter().enumerate() {
            if let Node::Indicator { var, value } = node {
                let weight = |circuit: &Circuit| {
                    circuit
                        .vars()
                        .get(var.0 as usize)
                        .and_then(|var| var.weights.get(*value as usize))
                        .copied()
                };
                if weight(old) != weight(new) {
                    changed.push(to_u32(idx));
                }
            }
        }
        Some(changed)
    }
}

/// The input columns a weight reads.
fn weight_columns(weight: &Weight) -> Vec<u32> {
    match weight {
        Weight::Const(_) => Vec::new(),
        Weight::Input(id) | Weight::OneMinusInput(id) => vec![id.0],
        Weight::Interval { dist, .. } => {
            let (a, b) = dist.params();
            [a, b]
                .into_iter()
                .filter_map(|scalar| match scalar {
                    Scalar::Input(id) => Some(id.0),
                    Scalar::Const(_) => None,
                })
                .collect()
        }
    }
}

fn set(flags: &mut [bool], idx: u32) {
    if let Some(flag) = flags.get_mut(idx as usize) {
        *flag = true;
    }
}

pub(crate) fn to_u32(value: usize) -> u32 {
    u32::try_from(value).unwrap_or(u32::MAX)
}
