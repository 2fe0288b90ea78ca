//! Compile time and circuit size of noisy-or formulas `or_i (cause_i & fact_i)` for k = 20 .. 10000, and
//! of long connected disjunctions `or_i (x_i & x_i+1)` for k = 10^3 .. 10^5 (one variable shared by each
//! pair of neighbouring disjuncts: `knowledge/diagram.rs`, which must stay linear where branching was
//! quadratic; the time per disjunct is printed after the timings, so the growth is one column).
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

use criterion::{criterion_group, BenchmarkId, Criterion};

/// The circuit's size, printed before the timings.
fn print_size(name: &str, k: usize, circuit: &coco_compiler::Circuit) {
    println!(
        "{name} k = {k}: {} nodes, {} edges",
        circuit.n_nodes(),
        circuit.n_edges()
    );
}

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
        print_size("noisy_or", k, &to_ddnnf(&arena, &[root]));
        group.bench_with_input(BenchmarkId::from_parameter(k), &k, |b, _| {
            b.iter(|| to_ddnnf(&arena, &[root]))
        });
    }
    group.finish();
}

fn connected_disjunction(k: usize) -> (FormulaArena, FormulaId) {
    let mut arena = FormulaArena::new();
    let xs: Vec<FormulaId> = (0..=k)
        .map(|idx| {
            let var = arena.add_var(RandomVar::boolean(format!("x{idx}"), 0.5));
            arena.boolean(var)
        })
        .collect();
    let pairs: Vec<FormulaId> = xs
        .windows(2)
        .map(|pair| arena.and(pair.iter().copied()))
        .collect();
    let root = arena.or(pairs);
    (arena, root)
}

fn bench_connected_disjunction(c: &mut Criterion) {
    let mut group = c.benchmark_group("connected_disjunction_compile");
    group
        .sample_size(10)
        .warm_up_time(Duration::from_millis(300))
        .measurement_time(Duration::from_secs(2));
    let mut per_disjunct: Vec<(usize, f64)> = Vec::new();
    for k in [1000usize, 10_000, 100_000] {
        let (arena, root) = connected_disjunction(k);
        print_size("connected_disjunction", k, &to_ddnnf(&arena, &[root]));
        group.bench_with_input(BenchmarkId::from_parameter(k), &k, |b, _| {
            b.iter(|| to_ddnnf(&arena, &[root]))
        });
        // One timed run beside criterion's, for the per-disjunct column.
        let start = std::time::Instant::now();
        let circuit = to_ddnnf(&arena, &[root]);
        let seconds = start.elapsed().as_secs_f64();
        drop(circuit);
        per_disjunct.push((k, seconds * 1e9 / k as f64));
    }
    group.finish();
    for (k, ns) in per_disjunct {
        println!("connected_disjunction k = {k}: {ns:.0} ns per disjunct (one run)");
    }
}

criterion_group!(benches, bench_noisy_or, bench_connected_disjunction);

/// `COCO_DISJUNCTION_ONCE=k`: builds the connected disjunction of k and compiles it once, then exits, so a
/// tool that counts instructions (`valgrind --tool=callgrind --toggle-collect=coco_compiler::knowledge::to_ddnnf_solved`) sees one
/// compilation and no criterion loop; the load-independent figure beside the timings.
fn main() {
    if let Some(k) = std::env::var("COCO_DISJUNCTION_ONCE")
        .ok()
        .and_then(|k| k.parse::<usize>().ok())
    {
        let (arena, root) = connected_disjunction(k);
        print_size("connected_disjunction", k, &to_ddnnf(&arena, &[root]));
        return;
    }
    benches();
    Criterion::default().configure_from_args().final_summary();
}
