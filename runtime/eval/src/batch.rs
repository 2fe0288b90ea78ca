//! Batch evaluation of a compiled circuit over a grid of cells.
//!
//! The inputs are a structure-of-arrays [`InputTable`]: one column of `n_cells` numbers per circuit input
//! (an over-probability, a distance mean, a distance sigma, ...). The cells are cut into chunks of
//! `Tape::chunk_len` cells (sized so one chunk's scratch stays in cache), rayon evaluates the chunks in
//! parallel with one reused scratch buffer per worker, and each chunk's results are written in place into
//! its slice of the preallocated output column of each root. `eval_one` evaluates a single point through the same kernel, and since
//! the kernel's per-cell arithmetic does not depend on the chunking, batch and single-point results are
//! equal bit for bit. Results are clamped into `[0, 1]`; a NaN input (missing map data) gives NaN.

use std::fmt;

use coco_compiler::Tape;
use rayon::prelude::*;

/// The per-cell inputs: `columns[k][cell]` is input `k` of cell `cell`.
#[derive(Clone, Debug, PartialEq)]
pub struct InputTable {
    n_cells: usize,
    columns: Vec<Vec<f64>>,
}

/// Why a batch could not be evaluated.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum BatchError {
    /// An input column's length differs from the number of cells.
    ColumnLength {
        column: usize,
        len: usize,
        n_cells: usize,
    },
    /// The circuit reads more input columns than were given.
    MissingInputs { needed: usize, given: usize },
}

impl fmt::Display for BatchError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            BatchError::ColumnLength {
                column,
                len,
                n_cells,
            } => {
                write!(
                    f,
                    "input column {column} has {len} values for {n_cells} cells"
                )
            }
            BatchError::MissingInputs { needed, given } => {
                write!(
                    f,
                    "the circuit reads {needed} input columns but {given} were given"
                )
            }
        }
    }
}

impl std::error::Error for BatchError {}

impl InputTable {
    /// A table of `n_cells` cells; every column must have `n_cells` values.
    pub fn new(n_cells: usize, columns: Vec<Vec<f64>>) -> Result<InputTable, BatchError> {
        if let Some((column, values)) = columns
            .iter()
            .enumerate()
            .find(|(_, values)| values.len() != n_cells)
        {
            return Err(BatchError::ColumnLength {
                column,
                len: values.len(),
                n_cells,
            });
        }
        Ok(InputTable { n_cells, columns })
    }

    pub fn n_cells(&self) -> usize {
        self.n_cells
    }

    pub fn n_inputs(&self) -> usize {
        self.columns.len()
    }

    pub fn columns(&self) -> &[Vec<f64>] {
        &self.columns
    }
}

/// Every root's value in every cell: `result[root][cell]`.
pub fn evaluate_batch(tape: &Tape, inputs: &InputTable) -> Result<Vec<Vec<f64>>, BatchError> {
    check_inputs(tape, inputs.n_inputs())?;
    let n_cells = inputs.n_cells;
    let chunk_len = tape.chunk_len();
    let n_chunks = n_cells.div_ceil(chunk_len);
    let mut results: Vec<Vec<f64>> = (0..tape.n_roots()).map(|_| vec![0.0; n_cells]).collect();
    // Chunk `i`'s output slices, one per root, so every worker writes its cells in place.
    let mut targets: Vec<Vec<&mut [f64]>> = (0..n_chunks)
        .map(|_| Vec::with_capacity(results.len()))
        .collect();
    for root_values in &mut results {
        for (target, values) in targets.iter_mut().zip(root_values.chunks_mut(chunk_len)) {
            target.push(values);
        }
    }
    targets.into_par_iter().enumerate().for_each_init(
        || (Vec::new(), Vec::new(), Vec::new()),
        |(scratch, columns, out): &mut (Vec<f64>, Vec<&[f64]>, Vec<f64>), (chunk_idx, target)| {
            let start = chunk_idx * chunk_len;
            let end = (start + chunk_len).min(n_cells);
            columns.clear();
            columns.extend(
                inputs
                    .columns
                    .iter()
                    .map(|column| column.get(start..end).unwrap_or(&[])),
            );
            tape.evaluate_chunk(columns, end - start, scratch, out);
            for (root_values, values) in target
                .into_iter()
                .zip(out.chunks_exact((end - start).max(1)))
            {
                root_values
                    .iter_mut()
                    .zip(values)
                    .for_each(|(slot, value)| *slot = *value);
            }
        },
    );
    Ok(results)
}

/// Every root's value at one point (`inputs[k]` = input `k`), through the batch kernel.
pub fn eval_one(tape: &Tape, inputs: &[f64]) -> Result<Vec<f64>, BatchError> {
    check_inputs(tape, inputs.len())?;
    let columns: Vec<&[f64]> = inputs.iter().map(std::slice::from_ref).collect();
    let mut out = Vec::new();
    tape.evaluate_chunk(&columns, 1, &mut Vec::new(), &mut out);
    Ok(out)
}

fn check_inputs(tape: &Tape, given: usize) -> Result<(), BatchError> {
    if given < tape.n_inputs() {
        return Err(BatchError::MissingInputs {
            needed: tape.n_inputs(),
            given,
        });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use coco_compiler::testing::to_ddnnf;
    use coco_compiler::testing::{Distribution, FormulaArena, InputId, RandomVar, Scalar, Weight};

    /// `over & dist < 2` and `over | dist > 5` with per-cell over-probability, mean and sigma.
    fn tape() -> Tape {
        let mut arena = FormulaArena::new();
        let over = arena.add_var(RandomVar::boolean_input("over", InputId(0)));
        let dist = Distribution::Normal {
            mu: Scalar::Input(InputId(1)),
            sigma: Scalar::Input(InputId(2)),
        };
        let bounds = [f64::NEG_INFINITY, 2.0, 5.0, f64::INFINITY];
        let weights = bounds
            .windows(2)
            .map(|pair| Weight::Interval {
                dist,
                lo: pair[0],
                hi: pair[1],
            })
            .collect();
        let distance = arena.add_var(RandomVar {
            weights,
            name: "distance".into(),
        });
        let over_true = arena.boolean(over);
        let near = arena.value(distance, 0);
        let far = arena.value(distance, 2);
        let near_over = arena.and([over_true, near]);
        let far_or_over = arena.or([over_true, far]);
        Tape::new(&to_ddnnf(&arena, &[near_over, far_or_over]))
    }

    fn table(n_cells: usize) -> Result<InputTable, BatchError> {
        let cell = |idx: usize| idx as f64 / n_cells as f64;
        let over = (0..n_cells).map(cell).collect();
        let mean = (0..n_cells).map(|idx| 10.0 * cell(idx) - 2.0).collect();
        let sigma = (0..n_cells)
            .map(|idx| 0.05 + 3.0 * cell((idx * 7) % n_cells))
            .collect();
        InputTable::new(n_cells, vec![over, mean, sigma])
    }

    #[test]
    fn batch_equals_per_cell_bit_for_bit() -> Result<(), BatchError> {
        let tape = tape();
        for n_cells in [0, 1, 17, 1000, 5003] {
            let inputs = table(n_cells)?;
            let batch = evaluate_batch(&tape, &inputs)?;
            assert_eq!(batch.len(), 2);
            for cell in 0..n_cells {
                let point: Vec<f64> = inputs.columns().iter().map(|column| column[cell]).collect();
                let one = eval_one(&tape, &point)?;
                for (root, value) in one.iter().enumerate() {
                    assert_eq!(
                        batch[root][cell].to_bits(),
                        value.to_bits(),
                        "cell {cell} root {root}"
                    );
                    assert!((0.0..=1.0).contains(value));
                }
            }
        }
        Ok(())
    }

    #[test]
    fn known_values_and_errors() -> Result<(), BatchError> {
        let tape = tape();
        // P(over) = 0.5, distance ~ N(2, 1): P(d <= 2) = 0.5, P(d > 5) = Q(3).
        let values = eval_one(&tape, &[0.5, 2.0, 1.0])?;
        assert!((values[0] - 0.25).abs() < 1e-15);
        let q3 = 0.001_349_898_031_630_094_6;
        assert!((values[1] - (0.5 + 0.5 * q3)).abs() < 1e-15);
        assert_eq!(
            eval_one(&tape, &[0.5]),
            Err(BatchError::MissingInputs {
                needed: 3,
                given: 1
            })
        );
        let ragged = InputTable::new(2, vec![vec![0.1, 0.2], vec![0.3]]);
        assert_eq!(
            ragged,
            Err(BatchError::ColumnLength {
                column: 1,
                len: 1,
                n_cells: 2
            })
        );
        assert!(eval_one(&tape, &[f64::NAN, 2.0, 1.0])?
            .iter()
            .all(|value| value.is_nan()));
        Ok(())
    }
}
