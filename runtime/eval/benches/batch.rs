//! Batch evaluation of a ~30-node circuit with normal-interval leaves over a 300 x 300 grid (90,000 cells).
//!
//! The program: per cell an over-probability `over` and two distances `d1 ~ N(mu1, s1)`, `d2 ~ N(mu2, s2)`
//! (six input columns), queries `over & d1 < 2 & !(d2 < 1)` and `over | d1 > 5 | d2 in (1, 3]`. The
//! circuit size is printed before the timings.

use coco_compiler::testing::to_ddnnf;
use coco_compiler::testing::{
    Distribution, FormulaArena, InputId, RandomVar, Scalar, VarId, Weight,
};
use coco_eval::batch::{evaluate_batch, InputTable, Plan};
use criterion::{criterion_group, criterion_main, Criterion};

const N_CELLS: usize = 300 * 300;

fn distance(arena: &mut FormulaArena, name: &str, mu: u32, sigma: u32, bounds: &[f64]) -> VarId {
    let dist = Distribution::Normal {
        mu: Scalar::Input(InputId(mu)),
        sigma: Scalar::Input(InputId(sigma)),
    };
    let weights = bounds.windows(2).filter_map(|pair| match pair {
        [lo, hi] => Some(Weight::Interval {
            dist,
            lo: *lo,
            hi: *hi,
        }),
        _ => None,
    });
    arena.add_var(RandomVar {
        weights: weights.collect(),
        name: name.into(),
    })
}

fn tape() -> Plan {
    let mut arena = FormulaArena::new();
    let inf = f64::INFINITY;
    let over = arena.add_var(RandomVar::boolean_input("over", InputId(0)));
    let d1 = distance(&mut arena, "d1", 1, 2, &[-inf, 2.0, 5.0, inf]);
    let d2 = distance(&mut arena, "d2", 3, 4, &[-inf, 1.0, 3.0, inf]);
    let extra = arena.add_var(RandomVar::boolean_input("extra", InputId(5)));
    let over = arena.boolean(over);
    let extra = arena.boolean(extra);
    let d1_near = arena.value(d1, 0);
    let d1_far = arena.value(d1, 2);
    let d2_near = arena.value(d2, 0);
    let d2_mid = arena.value(d2, 1);
    let not_d2_near = arena.not(d2_near);
    let first = arena.and([over, d1_near, not_d2_near]);
    let d2_mid_extra = arena.and([d2_mid, extra]);
    let second = arena.or([over, d1_far, d2_mid_extra]);
    let circuit = to_ddnnf(&arena, &[first, second]);
    println!(
        "batch circuit: {} nodes, {} edges",
        circuit.n_nodes(),
        circuit.n_edges()
    );
    Plan::new(&circuit)
}

fn inputs() -> Option<InputTable> {
    let column = |f: &dyn Fn(f64) -> f64| {
        (0..N_CELLS)
            .map(|idx| f(idx as f64 / N_CELLS as f64))
            .collect()
    };
    let columns = vec![
        column(&|t| t),
        column(&|t| 8.0 * t - 1.0),
        column(&|t| 0.1 + t),
        column(&|t| 4.0 - 3.0 * t),
        column(&|t| 0.5 + 0.5 * t),
        column(&|t| 1.0 - t),
    ];
    InputTable::new(N_CELLS, columns).ok()
}

fn bench_batch(c: &mut Criterion) {
    let tape = tape();
    let Some(inputs) = inputs() else { return };
    c.bench_function("batch_90000_cells", |b| {
        b.iter(|| evaluate_batch(&tape, &inputs))
    });
}

criterion_group!(benches, bench_batch);
criterion_main!(benches);
