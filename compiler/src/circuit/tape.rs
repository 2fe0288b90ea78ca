//! The flattened, evaluation-ready form of a circuit: a [`Tape`].
//!
//! Every circuit node gets a *slot*. The leaf stage fills the first slots, one per indicator or constant,
//! with weights computed from the input columns; then a list of sum/product ops in topological order
//! fills one slot each from earlier slots; the roots are slot indices. The kernel, `evaluate_chunk`, works
//! on a chunk of cells at once in structure-of-arrays form (slot-major scratch, `n_cells` values per slot;
//! each leaf is written by `Weight::fill`, a tight loop over the input columns it reads),
//! so the loop over cells is the inner loop of every leaf and op. The per-cell arithmetic does not depend
//! on how cells are grouped into chunks (each cell sees the same operations in the same order), which is why
//! batch evaluation equals single-point evaluation bit for bit. The tape is pure data; threading is the
//! runtime's business.

use super::{Circuit, Node, Scaled};
use crate::logic::Weight;

/// Sum or product of the `args[start..end]` slots.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Op {
    is_product: bool,
    start: u32,
    end: u32,
}

/// A circuit flattened into a leaf stage and a straight-line list of sum/product ops over slots.
#[derive(Clone, Debug, PartialEq)]
pub struct Tape {
    /// Slot `i < leaves.len()` holds this weight.
    leaves: Vec<Weight>,
    /// Op `j` writes slot `leaves.len() + j`.
    ops: Vec<Op>,
    args: Vec<u32>,
    roots: Vec<u32>,
    n_inputs: usize,
}

/// The scratch budget of one chunk, chosen to stay within a core's L2 cache.
const CHUNK_BYTES: usize = 256 * 1024;

impl Tape {
    /// Flattens a circuit: leaves first (in node order), then the ops (in node order).
    pub fn new(circuit: &Circuit) -> Tape {
        let mut leaves = Vec::new();
        let mut inner = Vec::new();
        // Position of each node within its own group; the slot is known once the leaf count is.
        let mut place: Vec<(bool, u32)> = Vec::with_capacity(circuit.nodes.len());
        for (idx, node) in circuit.nodes.iter().enumerate() {
            let weight = match node {
                Node::Indicator { var, value } => Some(
                    circuit
                        .vars
                        .get(var.0 as usize)
                        .and_then(|var| var.weights.get(*value as usize))
                        .copied()
                        .unwrap_or(Weight::Const(f64::NAN)),
                ),
                Node::Const(value) => Some(Weight::Const(*value)),
                Node::Product(_) | Node::Sum(_) => None,
            };
            match weight {
                Some(weight) => {
                    place.push((true, to_u32(leaves.len())));
                    leaves.push(weight);
                }
                None => {
                    place.push((false, to_u32(inner.len())));
                    inner.push(idx);
                }
            }
        }
        let n_leaves = to_u32(leaves.len());
        let slot = |id: usize| match place.get(id) {
            Some((true, position)) => *position,
            Some((false, position)) => n_leaves + position,
            None => 0,
        };
        let mut ops = Vec::with_capacity(inner.len());
        let mut args = Vec::new();
        for idx in inner {
            let (is_product, children) = match circuit.nodes.get(idx) {
                Some(Node::Product(children)) => (true, children.as_slice()),
                Some(Node::Sum(children)) => (false, children.as_slice()),
                _ => (false, [].as_slice()),
            };
            let start = to_u32(args.len());
            args.extend(children.iter().map(|child| slot(child.0 as usize)));
            ops.push(Op {
                is_product,
                start,
                end: to_u32(args.len()),
            });
        }
        let roots = circuit
            .roots
            .iter()
            .map(|root| slot(root.0 as usize))
            .collect();
        let n_inputs = leaves
            .iter()
            .filter_map(Weight::max_input)
            .map(|id| id.0 as usize + 1)
            .max()
            .unwrap_or(0);
        Tape {
            leaves,
            ops,
            args,
            roots,
            n_inputs,
        }
    }

    /// The number of input columns the tape reads (one more than the largest input id).
    pub fn n_inputs(&self) -> usize {
        self.n_inputs
    }

    pub fn n_roots(&self) -> usize {
        self.roots.len()
    }

    pub fn n_slots(&self) -> usize {
        self.leaves.len() + self.ops.len()
    }

    /// A chunk length (in cells) whose scratch fits the cache budget, between 16 and 1024.
    pub fn chunk_len(&self) -> usize {
        (CHUNK_BYTES / 8 / self.n_slots().max(1)).clamp(16, 1024)
    }

    /// Evaluates `n_cells` cells. `columns[k]` is input column `k` for these cells (each at least `n_cells`
    /// long; a missing column reads as NaN); `out` is resized to `n_roots * n_cells`, root-major, each value
    /// clamped into `[0, 1]` (NaN stays NaN). `scratch` is reused between calls to avoid allocation.
    pub fn evaluate_chunk(
        &self,
        columns: &[&[f64]],
        n_cells: usize,
        scratch: &mut Vec<f64>,
        out: &mut Vec<f64>,
    ) {
        scratch.clear();
        scratch.resize(self.n_slots() * n_cells, 0.0);
        for (leaf, values) in self
            .leaves
            .iter()
            .zip(scratch.chunks_exact_mut(n_cells.max(1)))
        {
            leaf.fill(columns, values);
        }
        let n_leaves = self.leaves.len();
        for (op_idx, op) in self.ops.iter().enumerate() {
            let (before, after) = scratch.split_at_mut((n_leaves + op_idx) * n_cells);
            let Some(target) = after.get_mut(..n_cells) else {
                continue;
            };
            let args = self
                .args
                .get(op.start as usize..op.end as usize)
                .unwrap_or(&[]);
            let source =
                |arg: &u32| before.get(*arg as usize * n_cells..(*arg as usize + 1) * n_cells);
            let mut args = args.iter().filter_map(source);
            match args.next() {
                Some(first) => target.copy_from_slice(first),
                None => target.fill(if op.is_product { 1.0 } else { 0.0 }),
            }
            for values in args {
                if op.is_product {
                    target.iter_mut().zip(values).for_each(|(t, v)| *t *= v);
                } else {
                    target.iter_mut().zip(values).for_each(|(t, v)| *t += v);
                }
            }
        }
        out.clear();
        for root in &self.roots {
            let start = *root as usize * n_cells;
            match scratch.get(start..start + n_cells) {
                Some(values) => out.extend(values.iter().map(|value| value.clamp(0.0, 1.0))),
                None => out.resize(out.len() + n_cells, f64::NAN),
            }
        }
    }
}

impl Tape {
    /// Evaluates one point in scaled arithmetic ([`Scaled`]): the roots' values, unclamped, without the
    /// underflow of floats, so that a query can be conditioned on evidence of probability 1e-330.
    pub fn evaluate_point_scaled(&self, inputs: &[f64]) -> Vec<Scaled> {
        let columns: Vec<&[f64]> = inputs.iter().map(std::slice::from_ref).collect();
        let mut slots: Vec<Scaled> = Vec::with_capacity(self.n_slots());
        for leaf in &self.leaves {
            let mut value = [f64::NAN];
            leaf.fill(&columns, &mut value);
            slots.push(Scaled::new(value[0]));
        }
        for op in &self.ops {
            let args = self
                .args
                .get(op.start as usize..op.end as usize)
                .unwrap_or(&[]);
            let values = args
                .iter()
                .filter_map(|arg| slots.get(*arg as usize).copied());
            let value = if op.is_product {
                values.fold(Scaled::ONE, Scaled::times)
            } else {
                values.fold(Scaled::ZERO, Scaled::plus)
            };
            slots.push(value);
        }
        self.roots
            .iter()
            .map(|root| {
                slots
                    .get(*root as usize)
                    .copied()
                    .unwrap_or(Scaled::new(f64::NAN))
            })
            .collect()
    }
}

fn to_u32(value: usize) -> u32 {
    u32::try_from(value).unwrap_or(u32::MAX)
}

#[cfg(test)]
mod tests {
    use super::super::tests::small_circuit;
    use super::*;

    #[test]
    fn tape_matches_direct_evaluation() {
        let circuit = small_circuit();
        let tape = Tape::new(&circuit);
        assert_eq!(tape.n_inputs(), 1);
        assert_eq!(tape.n_slots(), 5);
        let column = [0.0, 0.5, 1.0, 0.123];
        let mut scratch = Vec::new();
        let mut out = Vec::new();
        tape.evaluate_chunk(&[&column], column.len(), &mut scratch, &mut out);
        let expected: Vec<f64> = column
            .iter()
            .flat_map(|p| circuit.evaluate(&[*p]))
            .collect();
        assert_eq!(out, expected);
        // One cell at a time gives the same bits.
        for (cell, p) in column.iter().enumerate() {
            tape.evaluate_chunk(&[&[*p]], 1, &mut scratch, &mut out);
            assert_eq!(
                out.first().map(|v| v.to_bits()),
                expected.get(cell).map(|v| v.to_bits())
            );
        }
        // A missing column reads as NaN.
        tape.evaluate_chunk(&[], 1, &mut scratch, &mut out);
        assert!(out.first().is_some_and(|v| v.is_nan()));
    }
}
