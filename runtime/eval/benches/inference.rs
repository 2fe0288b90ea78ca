//! Exact inference benchmarks, from program text to per-cell answers.
//!
//! - `noisy_or/k`: a noisy-OR of k = 20, 40, 100 probabilistic facts written as a ProbLog program
//!   (`0.1::f1. ... q :- f1. q :- f2. ...`), timed from text through parsing, checking, grounding and
//!   knowledge compilation (`query::compile`).
//! - `graph_20_17`: `bench/programs/graph_20_17.pl` (20 probabilistic edges, 17 rules over a cyclic
//!   graph, 7 queries): compile time, and batch evaluation of its circuit over 90,000 cells (no per-cell
//!   inputs, so every cell computes the same answers; this is the kernel's cost per cell for that circuit).
//! - `testbed`: `examples/testbed/testbed.coco` for `constitution(x, z)`: compile time, and batch
//!   evaluation over 90,000 synthetic cells whose map inputs are realistic (over-probabilities in [0, 1],
//!   distance means in [0, 5] m, sigmas in [0.05, 0.5] m), the evaluation `coco eval` does per map.
//!
//! The circuit sizes are printed before the timings. Run with `cargo bench -p coco-eval --bench
//! inference`; `bench/run.sh` compares the same programs with ProbLog.

use coco_compiler::CompiledProgram;
use coco_compiler::InputStat;
use coco_eval::batch::{evaluate_batch, InputTable, Plan};
use coco_eval::query::{self, QueryRequest};
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use std::hint::black_box;

const N_CELLS: usize = 300 * 300;

const GRAPH: &str = include_str!("../../../bench/programs/graph_20_17.pl");
const TESTBED: &str = include_str!("../../../examples/testbed/testbed.coco");

/// The noisy-OR program with `k` facts, the same text `bench/run.sh` writes.
fn noisy_or(k: usize) -> String {
    let mut text = String::new();
    for idx in 1..=k {
        text.push_str(&format!("0.1::f{idx}.\n"));
    }
    for idx in 1..=k {
        text.push_str(&format!("q :- f{idx}.\n"));
    }
    text.push_str("query(q).\n");
    text
}

fn compile(text: &str, queries: &[&str]) -> Option<CompiledProgram> {
    let flags = coco_compiler::Flags {
        queries: queries.iter().map(|q| q.to_string()).collect(),
        ..coco_compiler::Flags::default()
    };
    let sources = coco_compiler::flag_sources("bench.coco", text, &flags);
    match query::compile(&sources, &QueryRequest::default()) {
        (Some(compiled), _) => Some(compiled),
        (None, diagnostics) => {
            for diagnostic in diagnostics {
                eprintln!("{}: {}", diagnostic.code.as_str(), diagnostic.message);
            }
            None
        }
    }
}

fn report(name: &str, compiled: &CompiledProgram) {
    println!(
        "{name}: {} nodes, {} edges, {} vars, {} roots, {} inputs",
        compiled.circuit.n_nodes(),
        compiled.circuit.n_edges(),
        compiled.circuit.vars().len(),
        compiled.circuit.roots().len(),
        compiled.inputs.len()
    );
}

fn bench_noisy_or(c: &mut Criterion) {
    let mut group = c.benchmark_group("noisy_or_compile");
    for k in [20, 40, 100] {
        let text = noisy_or(k);
        let Some(compiled) = compile(&text, &[]) else {
            return;
        };
        report(&format!("noisy_or k={k}"), &compiled);
        group.bench_with_input(BenchmarkId::from_parameter(k), &text, |b, text| {
            b.iter(|| compile(black_box(text), &[]))
        });
    }
    group.finish();
}

fn bench_graph(c: &mut Criterion) {
    let Some(compiled) = compile(GRAPH, &[]) else {
        return;
    };
    report("graph_20_17", &compiled);
    c.bench_function("graph_20_17_compile", |b| {
        b.iter(|| compile(black_box(GRAPH), &[]))
    });
    let tape = Plan::new(&compiled.circuit);
    let Ok(inputs) = InputTable::new(N_CELLS, Vec::new()) else {
        return;
    };
    c.bench_function("graph_20_17_eval_90000_cells", |b| {
        b.iter(|| evaluate_batch(&tape, black_box(&inputs)))
    });
}

/// A deterministic pseudo-random number in [0, 1) for cell `cell` of column `column` (a hash, so the
/// columns are uncorrelated and the benchmark needs no random-number crate).
fn unit(cell: usize, column: usize) -> f64 {
    let mut x = (cell as u64) ^ ((column as u64) << 32) ^ 0x9e37_79b9_7f4a_7c15;
    x = (x ^ (x >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    x = (x ^ (x >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    x ^= x >> 31;
    (x >> 11) as f64 / (1u64 << 53) as f64
}

/// Synthetic map inputs for every input the compiled program reads.
fn testbed_inputs(compiled: &CompiledProgram) -> Option<InputTable> {
    let columns = compiled
        .inputs
        .iter()
        .enumerate()
        .map(|(column, input)| {
            let (lo, hi) = match input.stat {
                InputStat::Probability => (0.0, 1.0),
                InputStat::Mean => (0.0, 5.0),
                InputStat::Sigma => (0.05, 0.5),
            };
            (0..N_CELLS)
                .map(|cell| lo + (hi - lo) * unit(cell, column))
                .collect()
        })
        .collect();
    InputTable::new(N_CELLS, columns).ok()
}

fn bench_testbed(c: &mut Criterion) {
    let queries = ["constitution(x, z)"];
    let Some(compiled) = compile(TESTBED, &queries) else {
        return;
    };
    report("testbed", &compiled);
    c.bench_function("testbed_compile", |b| {
        b.iter(|| compile(black_box(TESTBED), &queries))
    });
    let tape = Plan::new(&compiled.circuit);
    let Some(inputs) = testbed_inputs(&compiled) else {
        return;
    };
    c.bench_function("testbed_eval_90000_cells", |b| {
        b.iter(|| evaluate_batch(&tape, black_box(&inputs)))
    });
}

criterion_group!(benches, bench_noisy_or, bench_graph, bench_testbed);
criterion_main!(benches);
