//! Batch evaluation of a compiled circuit over a grid of cells.
//!
//! The inputs are a structure-of-arrays [`InputTable`]: one column of `n_cells` numbers per circuit input
//! (an over-probability, a distance mean, a distance sigma, ...). A circuit is planned once ([`Plan`],
//! `batch/plan.rs`: constants folded, input leaves fused into the ops that read them, the normal interval
//! leaves of one distribution sharing one vectorised `erfc` per threshold, `batch/erfc.rs`), then the cells
//! are cut into chunks of [`CHUNK_LEN`] whose scratch stays in cache and the chunk kernel
//! (`batch/kernel.rs`) runs over them. The chunks are split between the threads in contiguous blocks, one
//! block per thread and a few more for balance, so that each thread streams through its own part of the
//! columns. Every output column is preallocated and each chunk writes its slice in place.
//!
//! The per-cell arithmetic does not depend on the chunking or the thread count, so batch and single-point
//! results ([`eval_one`]) are equal bit for bit, and both equal the scalar path (`Circuit::evaluate` with
//! libm's `erfc`) to 1e-15. Results are clamped into `[0, 1]`; a NaN input (missing map data) gives NaN.
//! [`evaluate_selection`] evaluates only part of a plan, reading the rest from kept slot columns: the
//! incremental re-evaluation of `landscape::Landscape::update`.

mod erfc;
mod kernel;
mod plan;

pub use erfc::erfc;
pub use kernel::{Sink, CHUNK_LEN};
pub use plan::{Change, Operand, Plan, Selection};

use kernel::TaskJob;
use std::fmt;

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
    /// A selection was asked for a different number of outputs (each `n_cells` long) than sinks.
    Outputs { sinks: usize, outputs: usize },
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
            BatchError::Outputs { sinks, outputs } => {
                write!(
                    f,
                    "{sinks} outputs were asked for but {outputs} full-length columns were given"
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
pub fn evaluate_batch(plan: &Plan, inputs: &InputTable) -> Result<Vec<Vec<f64>>, BatchError> {
    let columns: Vec<&[f64]> = inputs.columns.iter().map(Vec::as_slice).collect();
    evaluate_roots(plan, &columns, inputs.n_cells)
}

/// [`evaluate_batch`] over borrowed columns (each at least `n_cells` long).
pub fn evaluate_roots(
    plan: &Plan,
    columns: &[&[f64]],
    n_cells: usize,
) -> Result<Vec<Vec<f64>>, BatchError> {
    let sinks: Vec<Sink> = (0..plan.n_roots()).map(Sink::Root).collect();
    let mut results: Vec<Vec<f64>> = sinks.iter().map(|_| vec![0.0; n_cells]).collect();
    let mut outputs: Vec<&mut [f64]> = results.iter_mut().map(Vec::as_mut_slice).collect();
    evaluate_selection(
        plan,
        &plan.full(),
        columns,
        n_cells,
        &[],
        &sinks,
        &mut outputs,
    )?;
    Ok(results)
}

/// Every root's value at one point (`inputs[k]` = input `k`), through the batch kernel.
pub fn eval_one(plan: &Plan, inputs: &[f64]) -> Result<Vec<f64>, BatchError> {
    let columns: Vec<&[f64]> = inputs.iter().map(std::slice::from_ref).collect();
    Ok(evaluate_roots(plan, &columns, 1)?
        .into_iter()
        .map(|values| values.first().copied().unwrap_or(f64::NAN))
        .collect())
}

/// Evaluates the `selection` of `plan` over `n_cells` cells: `columns` are the input columns, `restore`
/// the kept columns of the slots the selection reads but does not compute, and `outputs[i]` (each
/// `n_cells` long) receives `sinks[i]`.
pub fn evaluate_selection(
    plan: &Plan,
    selection: &Selection,
    columns: &[&[f64]],
    n_cells: usize,
    restore: &[(u32, &[f64])],
    sinks: &[Sink],
    outputs: &mut [&mut [f64]],
) -> Result<(), BatchError> {
    check_inputs(plan, columns.len())?;
    if let Some((column, values)) = columns
        .iter()
        .enumerate()
        .find(|(_, values)| values.len() < n_cells)
    {
        return Err(BatchError::ColumnLength {
            column,
            len: values.len(),
            n_cells,
        });
    }
    if outputs.len() != sinks.len() || outputs.iter().any(|output| output.len() < n_cells) {
        return Err(BatchError::Outputs {
            sinks: sinks.len(),
            outputs: outputs
                .iter()
                .filter(|output| output.len() >= n_cells)
                .count(),
        });
    }
    // Contiguous tasks of whole chunks, a few per thread: each thread streams through its own cells, and
    // a thread that finishes early (another process took its core for a while) steals a remaining task.
    let n_chunks = n_cells.div_ceil(CHUNK_LEN);
    let n_tasks = n_chunks.min(TASKS_PER_THREAD * rayon::current_num_threads().max(1));
    let task_len = n_chunks.div_ceil(n_tasks.max(1)).max(1) * CHUNK_LEN;
    // Task `i`'s slice of every output.
    let mut targets: Vec<Vec<&mut [f64]>> = (0..n_tasks)
        .map(|_| Vec::with_capacity(outputs.len()))
        .collect();
    for output in outputs.iter_mut() {
        let output = &mut output[..n_cells];
        for (target, values) in targets.iter_mut().zip(output.chunks_mut(task_len)) {
            target.push(values);
        }
    }
    let arch = pulp::Arch::new();
    targets
        .into_par_iter()
        .enumerate()
        .with_max_len(1)
        .for_each(|(task_idx, mut task_outputs)| {
            let start = task_idx * task_len;
            if start >= n_cells {
                return;
            }
            let mut scratch = Vec::new();
            let mut chunk_columns = Vec::new();
            arch.dispatch(TaskJob {
                plan,
                selection,
                columns,
                restore,
                sinks,
                start,
                len: task_len.min(n_cells - start),
                scratch: &mut scratch,
                chunk_columns: &mut chunk_columns,
                outputs: &mut task_outputs,
            });
        });
    Ok(())
}

/// Tasks per thread of the pool: enough for balance when a core is busy with another process, few enough
/// that each is a long contiguous stream of cells.
const TASKS_PER_THREAD: usize = 8;

fn check_inputs(plan: &Plan, given: usize) -> Result<(), BatchError> {
    if given < plan.n_inputs() {
        return Err(BatchError::MissingInputs {
            needed: plan.n_inputs(),
            given,
        });
    }
    Ok(())
}

/// The differential tests against the scalar path and of re-evaluated selections.
#[cfg(test)]
mod tests;

#[cfg(test)]
mod single_point_tests {
    use super::*;
    use coco_compiler::testing::to_ddnnf;
    use coco_compiler::testing::{Distribution, FormulaArena, InputId, RandomVar, Scalar, Weight};

    /// `over & dist < 2` and `over | dist > 5` with per-cell over-probability, mean and sigma.
    fn tape() -> Plan {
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
        Plan::new(&to_ddnnf(&arena, &[near_over, far_or_over]))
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
        // An output too short for the cells is refused, not written past its end.
        let column = [0.5, 0.5];
        let mut short = [0.0];
        assert_eq!(
            evaluate_selection(
                &tape,
                &tape.full(),
                &[&column, &column, &column],
                2,
                &[],
                &[Sink::Root(0)],
                &mut [&mut short],
            ),
            Err(BatchError::Outputs {
                sinks: 1,
                outputs: 0
            })
        );
        Ok(())
    }
}
