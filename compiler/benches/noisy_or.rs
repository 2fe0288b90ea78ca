//! Compile time and circuit size of noisy-or formulas `or_i (cause_i & fact_i)` for k = 20 .. 10000.
//!
//! The formulas are built once per k; the measured routine is `knowledge::compile` alone. Circuit sizes are
//! printed before the timings (they are deterministic, so a size change shows up as a diff in the output).
//! Both should grow linearly in k. Measurement times are short (ten samples), so the whole run takes well
//! under a minute: `cargo bench -p coco-compiler --bench noisy_or`.

// Benchmarks and tests may do IO; the crate itself may not (compiler/clippy.toml).
#![allow(clippy::disallowed_methods, clippy::disallowed_macros)]

use coco_compiler::testing::to_ddnnf;
use coco_compiler::testing::{FormulaArena, FormulaId, RandomVar};
use std::time::Duration;

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};

fn noisy_or(k: usize) -> (FormulaArena, FormulaId) {
    let mut arena = FormulaArena::new();
    let causes: Vec<FormulaId> = (0..k)
        .map(|idx| {
            let cause = arena.add_var(RandomVar::boolean(format!("cause{idx}"), 0.5));
            let fact = arena.add_var(RandomVar::boolean(format!("fact{idx}"), 0.01));
            let cause = arena.boolean(cause);
            let fact = arena.boolean(fact);
            arena.and([cause, fact])
        })
        .collect();
    let root = arena.or(causes);
    (arena, root)
}

fn bench_noisy_or(c: &mut Criterion) {
    let mut group = c.benchmark_group("noisy_or_compile");
    group
        .sample_size(10)
        .warm_up_time(Duration::from_millis(300))
        .measurement_time(Duration::from_secs(1));
    for k in [20usize, 40, 100, 400, 1000, 10000] {
        let (arena, root) = noisy_or(k);
        let circuit = to_ddnnf(&arena, &[root]);
        println!(
            "noisy_or k = {k}: {} nodes, {} edges",
            circuit.n_nodes(),
            circuit.n_edges()
        );
        group.bench_with_input(BenchmarkId::from_parameter(k), &k, |b, _| {
            b.iter(|| to_ddnnf(&arena, &[root]))
        });
    }
    group.finish();
}

criterion_group!(benches, bench_noisy_or);
criterion_main!(benches);
