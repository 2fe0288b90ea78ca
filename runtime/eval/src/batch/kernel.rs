//! The chunk kernel: one [`Plan`] over a range of cells, column by column.
//!
//! A chunk of at most [`CHUNK_LEN`] cells has one scratch column per slot (slot-major, so every loop
//! below is a straight pass over a few kilobytes that stay in L1). A task is a contiguous run of chunks,
//! dispatched once to the instruction set and reusing one scratch for all its chunks. Per chunk, in order: the slots kept
//! from an earlier evaluation are copied in (incremental re-evaluation), each selected normal group
//! computes `z` and the tail `0.5 erfc(|z| / sqrt 2)` per threshold (vectorised `erfc`), its interval
//! leaves are formed from the tails, generic leaves are filled by `Weight::fill`, the selected ops fold
//! their operands (input columns read in place, constants as scalars) into their slots, and the sinks
//! (root values clamped into `[0, 1]`, query probabilities with the evidence divided out, or raw slots to
//! keep) are written into their slices of the output columns.
//!
//! The kernel is written as plain loops without branches per cell and is monomorphised by `pulp` for the
//! best instruction set of the machine (SSE2, AVX2, AVX-512), chosen once per task at run time; since
//! no fused multiply-add is ever asked for, every instruction set gives the same bits.

use super::erfc;
use super::plan::{Operand, Plan, Selection};

/// Cells per chunk: 16 slots of 1024 cells are 128 KiB, a core's share of L2.
pub const CHUNK_LEN: usize = 64;

/// What one output column receives.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Sink {
    /// Root `r`'s value clamped into `[0, 1]` (NaN stays NaN).
    Root(usize),
    /// `clamp(root q) / clamp(root e)` clamped, NaN where the evidence has probability 0; the root alone
    /// without evidence (as `CompiledProgram::probabilities`).
    Probability {
        query_root: usize,
        evidence_root: Option<usize>,
    },
    /// Slot `s` as is (kept for re-evaluating part of the plan later).
    Slot(u32),
}

/// Everything one task reads: a contiguous run of cells, evaluated chunk after chunk.
pub struct TaskJob<'a, 'c> {
    pub plan: &'c Plan,
    pub selection: &'c Selection,
    /// Full-length input columns.
    pub columns: &'c [&'c [f64]],
    /// Full-length columns of slots kept from an earlier evaluation.
    pub restore: &'c [(u32, &'c [f64])],
    pub sinks: &'c [Sink],
    /// The task's first cell and number of cells.
    pub start: usize,
    pub len: usize,
    pub scratch: &'a mut Vec<f64>,
    pub chunk_columns: &'a mut Vec<&'c [f64]>,
    /// The task's slice (`len` long) of every output column, one per sink.
    pub outputs: &'a mut [&'a mut [f64]],
}

impl pulp::WithSimd for TaskJob<'_, '_> {
    type Output = ();

    /// One dispatch per task, so the whole loop over its chunks runs in the chosen instruction set.
    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _simd: S) {
        let needed = self.plan.n_slots * CHUNK_LEN;
        if self.scratch.len() < needed {
            self.scratch.resize(needed, 0.0);
        }
        let mut offset = 0;
        while offset < self.len {
            let len = CHUNK_LEN.min(self.len - offset);
            run_chunk(
                &Chunk {
                    plan: self.plan,
                    selection: self.selection,
                    columns: self.columns,
                    restore: self.restore,
                    sinks: self.sinks,
                    start: self.start + offset,
                    len,
                    offset,
                },
                self.scratch,
                self.chunk_columns,
                self.outputs,
            );
            offset += len;
        }
    }
}

/// One chunk of a task: cells `start..start + len`, written at `offset..offset + len` of the outputs.
struct Chunk<'c> {
    plan: &'c Plan,
    selection: &'c Selection,
    columns: &'c [&'c [f64]],
    restore: &'c [(u32, &'c [f64])],
    sinks: &'c [Sink],
    start: usize,
    len: usize,
    offset: usize,
}

/// A value of a chunk: a constant or one value per cell.
#[derive(Clone, Copy)]
enum Values<'a> {
    Const(f64),
    Cells(&'a [f64]),
    OneMinusCells(&'a [f64]),
}

#[inline(always)]
fn values_of<'a>(
    operand: Operand,
    columns: &[&'a [f64]],
    scratch: &'a [f64],
    start: usize,
    len: usize,
) -> Values<'a> {
    let column = |k: u32| {
        columns
            .get(k as usize)
            .and_then(|column| column.get(start..start + len))
    };
    match operand {
        Operand::Const(value) => Values::Const(value),
        Operand::Column(k) => column(k).map_or(Values::Const(f64::NAN), Values::Cells),
        Operand::OneMinusColumn(k) => {
            column(k).map_or(Values::Const(f64::NAN), Values::OneMinusCells)
        }
        Operand::Slot(slot) => scratch
            .get(slot as usize * CHUNK_LEN..slot as usize * CHUNK_LEN + len)
            .map_or(Values::Const(f64::NAN), Values::Cells),
    }
}

#[inline(always)]
fn run_chunk<'c>(
    chunk: &Chunk<'c>,
    scratch: &mut [f64],
    chunk_columns: &mut Vec<&'c [f64]>,
    outputs: &mut [&mut [f64]],
) {
    let &Chunk {
        plan,
        selection,
        columns,
        restore,
        sinks,
        start,
        len,
        offset,
    } = chunk;
    let slot_range = |slot: u32| slot as usize * CHUNK_LEN..slot as usize * CHUNK_LEN + len;
    for (slot, column) in restore {
        if let (Some(target), Some(source)) = (
            scratch.get_mut(slot_range(*slot)),
            column.get(start..start + len),
        ) {
            target.copy_from_slice(source);
        }
    }
    for (group_idx, group) in plan.groups.iter().enumerate() {
        if !selection.groups.get(group_idx).copied().unwrap_or(false) {
            continue;
        }
        for ((threshold, z_slot), tail_slot) in group
            .thresholds
            .iter()
            .zip(&group.z_slots)
            .zip(&group.tail_slots)
        {
            // z and the tail are written to slots above every operand slot, so split there.
            let z_start = slot_range(*z_slot).start;
            let (below, above) = scratch.split_at_mut(z_start);
            let mu = values_of(group.mu, columns, below, start, len);
            let sigma = values_of(group.sigma, columns, below, start, len);
            let Some(z) = above.get_mut(..len) else {
                continue;
            };
            if threshold.is_infinite() {
                standardise_infinite(*threshold, mu, sigma, z);
            } else {
                standardise(*threshold, mu, sigma, z);
            }
            let tail_start = slot_range(*tail_slot).start - z_start;
            let (z_part, tail_part) = above.split_at_mut(tail_start.min(above.len()));
            let (Some(z), Some(tail)) = (z_part.get(..len), tail_part.get_mut(..len)) else {
                continue;
            };
            if threshold.is_infinite() {
                // |z| is infinite (erfc 0) unless it is NaN (an infinite or missing parameter).
                for (tail, z) in tail.iter_mut().zip(z) {
                    *tail = if z.is_nan() { f64::NAN } else { 0.0 };
                }
                continue;
            }
            erfc::normal_tail_slice(z, tail);
        }
    }
    for (leaf_idx, leaf) in plan.normal_leaves.iter().enumerate() {
        if !selection
            .normal_leaves
            .get(leaf_idx)
            .copied()
            .unwrap_or(false)
        {
            continue;
        }
        let Some(group) = plan.groups.get(leaf.group as usize) else {
            continue;
        };
        let slots = |k: u32| {
            (
                group.z_slots.get(k as usize).copied().unwrap_or(0),
                group.tail_slots.get(k as usize).copied().unwrap_or(0),
            )
        };
        let ((z_lo, tail_lo), (z_hi, tail_hi)) = (slots(leaf.lo), slots(leaf.hi));
        // The leaf's slot lies below the group's slots (leaves are numbered first): split there.
        let leaf_range = slot_range(leaf.slot);
        let (below, above) = scratch.split_at_mut(leaf_range.end);
        let Some(target) = below.get_mut(leaf_range.clone()) else {
            continue;
        };
        let read = |slot: u32| {
            above
                .get(slot as usize * CHUNK_LEN - leaf_range.end..)
                .and_then(|values| values.get(..len))
                .unwrap_or(&[])
        };
        let (z_lo, tail_lo, z_hi, tail_hi) = (read(z_lo), read(tail_lo), read(z_hi), read(tail_hi));
        let mu = values_of(group.mu, columns, &[], start, len);
        let sigma = values_of(group.sigma, columns, &[], start, len);
        normal_leaf(
            (leaf.lo_value, leaf.hi_value),
            (mu, sigma),
            (z_lo, tail_lo, z_hi, tail_hi),
            target,
        );
    }
    if !plan.generic_leaves.is_empty() {
        chunk_columns.clear();
        chunk_columns.extend(
            columns
                .iter()
                .map(|column| column.get(start..start + len).unwrap_or(&[])),
        );
        for (leaf_idx, leaf) in plan.generic_leaves.iter().enumerate() {
            if !selection
                .generic_leaves
                .get(leaf_idx)
                .copied()
                .unwrap_or(false)
            {
                continue;
            }
            if let Some(target) = scratch.get_mut(slot_range(leaf.slot)) {
                leaf.weight.fill(chunk_columns, target);
            }
        }
    }
    for (op_idx, op) in plan.ops.iter().enumerate() {
        if !selection.ops.get(op_idx).copied().unwrap_or(false) {
            continue;
        }
        let target_range = slot_range(op.slot);
        let (below, above) = scratch.split_at_mut(target_range.start);
        let Some(target) = above.get_mut(..len) else {
            continue;
        };
        let operands = plan
            .operands
            .get(op.start as usize..op.end as usize)
            .unwrap_or(&[]);
        for (position, operand) in operands.iter().enumerate() {
            let values = values_of(*operand, columns, below, start, len);
            combine(target, values, position == 0, op.is_product);
        }
    }
    let scratch: &[f64] = scratch;
    for (sink, output) in sinks.iter().zip(outputs.iter_mut()) {
        let Some(output) = output.get_mut(offset..offset + len) else {
            continue;
        };
        let root = |r: usize| {
            plan.roots
                .get(r)
                .map_or(Values::Const(f64::NAN), |operand| {
                    values_of(*operand, columns, scratch, start, len)
                })
        };
        match *sink {
            Sink::Root(r) => write_clamped(root(r), output),
            Sink::Probability {
                query_root,
                evidence_root: None,
            } => write_clamped(root(query_root), output),
            Sink::Probability {
                query_root,
                evidence_root: Some(evidence_root),
            } => {
                write_clamped(root(query_root), output);
                divide_by_evidence(root(evidence_root), output);
            }
            Sink::Slot(slot) => {
                if let Some(values) = scratch.get(slot_range(slot)) {
                    output.copy_from_slice(values);
                }
            }
        }
    }
}

#[inline(always)]
fn at(values: Values<'_>, cell: usize) -> f64 {
    match values {
        Values::Const(value) => value,
        Values::Cells(cells) => cells.get(cell).copied().unwrap_or(f64::NAN),
        Values::OneMinusCells(cells) => 1.0 - cells.get(cell).copied().unwrap_or(f64::NAN),
    }
}

/// `z = (threshold - mu) / sigma` per cell.
#[inline(always)]
fn standardise(threshold: f64, mu: Values<'_>, sigma: Values<'_>, z: &mut [f64]) {
    match (mu, sigma) {
        (Values::Cells(mu), Values::Cells(sigma))
            if mu.len() >= z.len() && sigma.len() >= z.len() =>
        {
            for ((z, mu), sigma) in z.iter_mut().zip(mu).zip(sigma) {
                *z = (threshold - mu) / sigma;
            }
        }
        _ => {
            for (cell, z) in z.iter_mut().enumerate() {
                *z = (threshold - at(mu, cell)) / at(sigma, cell);
            }
        }
    }
}

/// `z = (threshold - mu) / sigma` per cell for an infinite threshold, without the division: such a `z` is
/// `+-inf` or NaN, and `d * copysign(1, sigma) + sigma * 0` with `d = threshold - mu` is the same value
/// in every case (sign from `d` and `sigma`, `-0` included, as `+-0` added to an infinity leaves it; NaN
/// for a NaN `d` or `sigma` and for an infinite `sigma`, where `inf / inf` is NaN and `inf * 0` is too). Only the sign and NaN-ness of
/// these `z` are ever read, but they are equal as values, so a kept `z` column means the same.
#[inline(always)]
fn standardise_infinite(threshold: f64, mu: Values<'_>, sigma: Values<'_>, z: &mut [f64]) {
    let quotient = |mu: f64, sigma: f64| (threshold - mu) * 1.0f64.copysign(sigma) + sigma * 0.0;
    match (mu, sigma) {
        (Values::Cells(mu), Values::Cells(sigma))
            if mu.len() >= z.len() && sigma.len() >= z.len() =>
        {
            for ((z, mu), sigma) in z.iter_mut().zip(mu).zip(sigma) {
                *z = quotient(*mu, *sigma);
            }
        }
        _ => {
            for (cell, z) in z.iter_mut().enumerate() {
                *z = quotient(at(mu, cell), at(sigma, cell));
            }
        }
    }
}

/// `P(lo < X <= hi)` per cell from the tails at both ends, with the scalar path's case analysis
/// (`normal_interval` in the compiler): NaN for invalid parameters, a point mass for `sigma = 0`.
#[inline(always)]
fn normal_leaf(
    (lo, hi): (f64, f64),
    (mu, sigma): (Values<'_>, Values<'_>),
    (z_lo, tail_lo, z_hi, tail_hi): (&[f64], &[f64], &[f64], &[f64]),
    target: &mut [f64],
) {
    let cell_value = |mu: f64, sigma: f64, z_lo: f64, tail_lo: f64, z_hi: f64, tail_hi: f64| {
        let interval = if z_lo >= 0.0 {
            tail_lo - tail_hi
        } else if z_hi <= 0.0 {
            tail_hi - tail_lo
        } else {
            1.0 - tail_lo - tail_hi
        };
        let point = if lo < mu && mu <= hi { 1.0 } else { 0.0 };
        let value = if sigma == 0.0 { point } else { interval };
        let invalid = mu.is_nan() || sigma.is_nan() || sigma < 0.0;
        (if invalid { f64::NAN } else { value }).clamp(0.0, 1.0)
    };
    let n = target.len();
    match (mu, sigma) {
        (Values::Cells(mu), Values::Cells(sigma))
            if [
                mu.len(),
                sigma.len(),
                z_lo.len(),
                tail_lo.len(),
                z_hi.len(),
                tail_hi.len(),
            ]
            .iter()
            .all(|len| *len >= n) =>
        {
            for cell in 0..n {
                target[cell] = cell_value(
                    mu[cell],
                    sigma[cell],
                    z_lo[cell],
                    tail_lo[cell],
                    z_hi[cell],
                    tail_hi[cell],
                );
            }
        }
        _ => {
            for (cell, value) in target.iter_mut().enumerate() {
                let get = |values: &[f64]| values.get(cell).copied().unwrap_or(f64::NAN);
                *value = cell_value(
                    at(mu, cell),
                    at(sigma, cell),
                    get(z_lo),
                    get(tail_lo),
                    get(z_hi),
                    get(tail_hi),
                );
            }
        }
    }
}

/// `target = values` (first operand) or `target op= values`.
#[inline(always)]
fn combine(target: &mut [f64], values: Values<'_>, first: bool, is_product: bool) {
    match (values, first) {
        (Values::Const(value), true) => target.fill(value),
        (Values::Cells(cells), true) if cells.len() >= target.len() => {
            target.copy_from_slice(&cells[..target.len()])
        }
        (Values::OneMinusCells(cells), true) if cells.len() >= target.len() => {
            for (t, v) in target.iter_mut().zip(cells) {
                *t = 1.0 - v;
            }
        }
        (Values::Const(value), false) => {
            if is_product {
                target.iter_mut().for_each(|t| *t *= value);
            } else {
                target.iter_mut().for_each(|t| *t += value);
            }
        }
        (Values::Cells(cells), false) if cells.len() >= target.len() => {
            if is_product {
                target.iter_mut().zip(cells).for_each(|(t, v)| *t *= v);
            } else {
                target.iter_mut().zip(cells).for_each(|(t, v)| *t += v);
            }
        }
        (Values::OneMinusCells(cells), false) if cells.len() >= target.len() => {
            if is_product {
                target
                    .iter_mut()
                    .zip(cells)
                    .for_each(|(t, v)| *t *= 1.0 - v);
            } else {
                target
                    .iter_mut()
                    .zip(cells)
                    .for_each(|(t, v)| *t += 1.0 - v);
            }
        }
        // A short column (never, after the input checks): read cell by cell as NaN past its end.
        (values, first) => {
            for (cell, t) in target.iter_mut().enumerate() {
                let value = at(values, cell);
                *t = if first {
                    value
                } else if is_product {
                    *t * value
                } else {
                    *t + value
                };
            }
        }
    }
}

#[inline(always)]
fn write_clamped(values: Values<'_>, output: &mut [f64]) {
    match values {
        Values::Cells(cells) if cells.len() >= output.len() => {
            for (out, value) in output.iter_mut().zip(cells) {
                *out = value.clamp(0.0, 1.0);
            }
        }
        _ => {
            for (cell, out) in output.iter_mut().enumerate() {
                *out = at(values, cell).clamp(0.0, 1.0);
            }
        }
    }
}

/// `output = (output / clamp(evidence)).clamp(0, 1)`, NaN where the evidence is not positive.
#[inline(always)]
fn divide_by_evidence(evidence: Values<'_>, output: &mut [f64]) {
    for (cell, out) in output.iter_mut().enumerate() {
        let evidence = at(evidence, cell).clamp(0.0, 1.0);
        *out = if evidence > 0.0 {
            (*out / evidence).clamp(0.0, 1.0)
        } else {
            f64::NAN
        };
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn infinite_thresholds_standardise_as_the_division_does() {
        let specials = [
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            0.0,
            -0.0,
            1.0,
            -1.0,
            1.0e-310,
            -1.0e-310,
            1.0e308,
            -1.0e308,
            f64::MAX,
            f64::MIN_POSITIVE,
        ];
        let mut mu = Vec::new();
        let mut sigma = Vec::new();
        for m in specials {
            for s in specials {
                mu.push(m);
                sigma.push(s);
            }
        }
        for threshold in [f64::INFINITY, f64::NEG_INFINITY] {
            let mut fast = vec![0.0; mu.len()];
            standardise_infinite(
                threshold,
                Values::Cells(&mu),
                Values::Cells(&sigma),
                &mut fast,
            );
            let mut constant = vec![0.0; mu.len()];
            standardise_infinite(
                threshold,
                Values::Const(2.0),
                Values::Cells(&sigma),
                &mut constant,
            );
            for cell in 0..mu.len() {
                let divided = (threshold - mu[cell]) / sigma[cell];
                let (m, s) = (mu[cell], sigma[cell]);
                if divided.is_nan() {
                    assert!(fast[cell].is_nan(), "({threshold} - {m}) / {s}");
                } else {
                    assert_eq!(
                        fast[cell].to_bits(),
                        divided.to_bits(),
                        "({threshold} - {m}) / {s}"
                    );
                }
                let divided = (threshold - 2.0) / sigma[cell];
                assert_eq!(constant[cell].is_nan(), divided.is_nan());
                if !divided.is_nan() {
                    assert_eq!(constant[cell].to_bits(), divided.to_bits());
                }
            }
        }
    }
}
