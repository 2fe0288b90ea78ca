//! Differential tests of the batch kernel: against the scalar path (`Circuit::evaluate`, libm's `erfc`)
//! on random circuits with every kind of leaf and hostile inputs, and the re-evaluation of a selection
//! against a full evaluation.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use super::*;
use coco_compiler::testing::to_ddnnf;
use coco_compiler::testing::{FormulaArena, FormulaId};
use coco_compiler::{Circuit, Distribution, InputId, RandomVar, Scalar, Weight};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// A random circuit over: two per-cell normals (mean, sigma columns 1-2 and 3-4), one normal with
/// constant parameters, a per-cell uniform (columns 5-6), two per-cell Boolean inputs (0 and 7) and a
/// constant fact; `n_roots` random formulas of conjunctions, disjunctions and negations.
fn random_circuit(rng: &mut ChaCha8Rng, n_roots: usize) -> Circuit {
    let mut arena = FormulaArena::new();
    let normal = |mu: Scalar, sigma: Scalar, bounds: &[f64]| {
        bounds
            .windows(2)
            .map(|pair| Weight::Interval {
                dist: Distribution::Normal { mu, sigma },
                lo: pair[0],
                hi: pair[1],
            })
            .collect::<Vec<_>>()
    };
    let inf = f64::INFINITY;
    let input = |k: u32| Scalar::Input(InputId(k));
    let vars = [
        arena.add_var(RandomVar::boolean_input("over", InputId(0))),
        arena.add_var(RandomVar {
            weights: normal(input(1), input(2), &[-inf, 0.1, 1.5, 4.0, inf]),
            name: "d1".into(),
        }),
        arena.add_var(RandomVar {
            weights: normal(input(3), input(4), &[-inf, -2.0, 2.0, inf]),
            name: "d2".into(),
        }),
        arena.add_var(RandomVar {
            weights: normal(Scalar::Const(0.3), Scalar::Const(0.1), &[-inf, 0.8, inf]),
            name: "velocity".into(),
        }),
        arena.add_var(RandomVar {
            weights: [(-inf, 0.5), (0.5, inf)]
                .iter()
                .map(|(lo, hi)| Weight::Interval {
                    dist: Distribution::Uniform {
                        lo: input(5),
                        hi: input(6),
                    },
                    lo: *lo,
                    hi: *hi,
                })
                .collect(),
            name: "u".into(),
        }),
        arena.add_var(RandomVar::boolean_input("green", InputId(7))),
        arena.add_var(RandomVar::boolean("fact", 0.35)),
    ];
    let mut atoms: Vec<FormulaId> = Vec::new();
    for var in vars {
        let n_values = arena.var(var).map_or(2, RandomVar::n_values);
        for value in 0..n_values {
            atoms.push(arena.value(var, value));
        }
    }
    let pick = |rng: &mut ChaCha8Rng, arena: &mut FormulaArena, depth: usize| {
        fn build(
            rng: &mut ChaCha8Rng,
            arena: &mut FormulaArena,
            atoms: &[FormulaId],
            depth: usize,
        ) -> FormulaId {
            if depth == 0 || rng.random_bool(0.3) {
                let atom = atoms[rng.random_range(0..atoms.len())];
                return if rng.random_bool(0.3) {
                    arena.not(atom)
                } else {
                    atom
                };
            }
            let children: Vec<FormulaId> = (0..rng.random_range(2..4))
                .map(|_| build(rng, arena, atoms, depth - 1))
                .collect();
            match rng.random_range(0..3) {
                0 => arena.and(children),
                1 => arena.or(children),
                _ => {
                    let inner = arena.or(children);
                    arena.not(inner)
                }
            }
        }
        build(rng, arena, &atoms, depth)
    };
    let roots: Vec<FormulaId> = (0..n_roots).map(|_| pick(rng, &mut arena, 4)).collect();
    to_ddnnf(&arena, &roots)
}

/// Inputs with the hard cases mixed in: NaN, infinities, sigma +-0 and negative, means at +-1e12, tails far out
/// (probabilities stay probabilities: out of [0, 1] the circuit's cancellations are ill-conditioned).
fn random_columns(rng: &mut ChaCha8Rng, n_cells: usize) -> Vec<Vec<f64>> {
    let special = [
        f64::NAN,
        0.0,
        -0.0,
        -1.0,
        1.0e12,
        -1.0e12,
        1.0e-300,
        40.0,
        f64::INFINITY,
        f64::NEG_INFINITY,
    ];
    let probability_special = [f64::NAN, 0.0, 1.0, 1.0e-300];
    (0..8)
        .map(|column| {
            (0..n_cells)
                .map(|_| {
                    if rng.random_bool(0.03) {
                        return match column {
                            0 | 7 => probability_special[rng.random_range(0..4)],
                            _ => special[rng.random_range(0..special.len())],
                        };
                    }
                    match column {
                        0 | 7 => rng.random::<f64>(),
                        2 | 4 => 10f64.powf(rng.random_range(-3.0..1.0)),
                        6 => rng.random_range(0.5..3.0),
                        _ => rng.random_range(-6.0..8.0),
                    }
                })
                .collect()
        })
        .collect()
}

#[test]
fn batch_equals_the_scalar_path_to_1e_15_on_random_circuits() {
    let mut rng = ChaCha8Rng::seed_from_u64(13);
    let mut worst: f64 = 0.0;
    for _ in 0..40 {
        let circuit = random_circuit(&mut rng, 3);
        let plan = Plan::new(&circuit);
        let n_cells = rng.random_range(1..3000);
        let columns = random_columns(&mut rng, n_cells);
        let table = InputTable::new(n_cells, columns.clone()).unwrap();
        let batch = evaluate_batch(&plan, &table).unwrap();
        for cell in 0..n_cells {
            let row: Vec<f64> = columns.iter().map(|column| column[cell]).collect();
            let scalar = circuit.evaluate(&row);
            for (root, expected) in scalar.iter().enumerate() {
                let expected = expected.clamp(0.0, 1.0);
                let actual = batch[root][cell];
                if expected.is_nan() {
                    assert!(actual.is_nan(), "cell {cell} root {root}: {actual} vs NaN");
                    continue;
                }
                let difference = (actual - expected).abs();
                worst = worst.max(difference);
                assert!(
                    difference <= 1.0e-15,
                    "cell {cell} root {root}: {actual:e} vs {expected:e} ({row:?})"
                );
            }
        }
    }
    println!("worst difference from the scalar path: {worst:e}");
}

#[test]
fn re_evaluating_a_selection_equals_a_full_evaluation() {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    for round in 0..20 {
        let circuit = random_circuit(&mut rng, 2);
        let plan = Plan::new(&circuit);
        let n_cells = rng.random_range(1..2500);
        let mut columns = random_columns(&mut rng, n_cells);
        let change = Change {
            columns: vec![[0, 1, 2, 5, 7][round % 5]],
            nodes: Vec::new(),
        };
        let selection = plan.dirty(&change);
        let frontier = plan.frontier(&selection);
        // A full pass that keeps the frontier slots.
        let sinks: Vec<Sink> = frontier.iter().map(|slot| Sink::Slot(*slot)).collect();
        let mut kept: Vec<Vec<f64>> = sinks.iter().map(|_| vec![0.0; n_cells]).collect();
        {
            let borrowed: Vec<&[f64]> = columns.iter().map(Vec::as_slice).collect();
            let mut outputs: Vec<&mut [f64]> = kept.iter_mut().map(Vec::as_mut_slice).collect();
            evaluate_selection(
                &plan,
                &plan.full(),
                &borrowed,
                n_cells,
                &[],
                &sinks,
                &mut outputs,
            )
            .unwrap();
        }
        // Change the column, re-evaluate only the selection.
        let changed = change.columns[0] as usize;
        columns[changed] = random_columns(&mut rng, n_cells).swap_remove(changed);
        let borrowed: Vec<&[f64]> = columns.iter().map(Vec::as_slice).collect();
        let restore: Vec<(u32, &[f64])> = frontier
            .iter()
            .zip(&kept)
            .map(|(slot, values)| (*slot, values.as_slice()))
            .collect();
        let roots: Vec<Sink> = (0..plan.n_roots()).map(Sink::Root).collect();
        let mut partial: Vec<Vec<f64>> = roots.iter().map(|_| vec![0.0; n_cells]).collect();
        let mut outputs: Vec<&mut [f64]> = partial.iter_mut().map(Vec::as_mut_slice).collect();
        evaluate_selection(
            &plan,
            &selection,
            &borrowed,
            n_cells,
            &restore,
            &roots,
            &mut outputs,
        )
        .unwrap();
        let full = evaluate_roots(&plan, &borrowed, n_cells).unwrap();
        for (root, (partial, full)) in partial.iter().zip(&full).enumerate() {
            for (cell, (p, f)) in partial.iter().zip(full).enumerate() {
                assert_eq!(
                    p.to_bits(),
                    f.to_bits(),
                    "round {round} root {root} cell {cell}"
                );
            }
        }
        // Nothing that does not depend on the change is recomputed.
        let untouched = plan.dirty(&Change::default());
        assert!(untouched.ops.iter().all(|dirty| !dirty));
    }
}
