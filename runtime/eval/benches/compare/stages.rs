//! Where the time of one landscape goes (`compare -- stages`): the testbed circuit over 1.44 M cells cut
//! into the kernel's stages by evaluating growing selections of its plan, beside the cost of only reading
//! the inputs and only writing the output (warm, and fresh memory whose pages fault on first touch).
//!
//! Each line is `stage  threads  wall  fastest  on_core  waiting` (seconds, medians of repeated runs in a pool of
//! that many threads; on_core and waiting summed over the threads, see `scheduler_times`). The
//! selections are cumulative: the normal groups alone (`z` and `erfc`), then their interval leaves, then
//! every sum and product, then the probability written to a warm output, then `evaluate_columns` as a
//! caller uses it (a fresh output each call).

use super::{pool, prepare, testbed_star_map, tiled, timing, Timing};
use coco_compiler::InputStat;
use coco_eval::batch::{self, Plan, Selection, Sink};
use coco_eval::landscape;
use coco_eval::starmap;
use coco_grammar::SourceMap;
use rayon::prelude::*;

fn stage(name: &str, threads: usize, timing: Timing) {
    println!(
        "{name}\t{threads}\t{:.6}\t{:.6}\t{:.6}\t{:.6}",
        timing.wall, timing.fastest, timing.on_core, timing.waiting
    );
}

pub fn stages(text: &str) {
    let prepared = prepare(&SourceMap::single("testbed.coco", text));
    let star_map = testbed_star_map(&prepared, 300);
    let columns = landscape::input_columns(&prepared, &star_map, starmap::DEFAULT_MIN_SIGMA)
        .unwrap_or_else(|e| super::fail(e));
    let big = tiled(&columns, 300, 4);
    let n_cells = big[0].len();
    let plan = Plan::new(&prepared.compiled.circuit);
    eprintln!(
        "stages: {n_cells} cells, {} input columns, {} slots, {} ops",
        big.len(),
        plan.n_slots(),
        plan.n_ops()
    );
    // How much of the erfc work the tail shortcut can skip: cells of `distance(X, yellow)` within 28
    // of the threshold 0.1 in units of sqrt(2) sigma (the rest have erfc 0), alone and per 16-lane block.
    let stat_column = |stat: InputStat| {
        prepared
            .compiled
            .inputs
            .iter()
            .position(|spec| spec.stat == stat)
            .and_then(|k| big.get(k))
    };
    if let (Some(mean), Some(sigma)) = (stat_column(InputStat::Mean), stat_column(InputStat::Sigma))
    {
        let needs: Vec<bool> = mean
            .iter()
            .zip(sigma)
            .map(|(mu, sigma)| ((0.1 - mu) / sigma).abs() / std::f64::consts::SQRT_2 < 28.0)
            .collect();
        let cells = needs.iter().filter(|n| **n).count();
        let blocks = needs.chunks(16).filter(|b| b.iter().any(|n| *n)).count();
        eprintln!(
            "stages: erfc series needed in {:.1}% of the cells, {:.1}% of the 16-lane blocks",
            100.0 * cells as f64 / n_cells as f64,
            100.0 * blocks as f64 / n_cells.div_ceil(16) as f64
        );
    }
    let column_refs: Vec<&[f64]> = big.iter().map(Vec::as_slice).collect();
    let sink = Sink::Probability {
        query_root: prepared
            .compiled
            .queries
            .first()
            .map_or(usize::MAX, |q| q.root),
        evidence_root: prepared.compiled.evidence_root,
    };
    let full = plan.full();
    let none = |selection: &Selection| Selection {
        groups: vec![false; selection.groups.len()],
        normal_leaves: vec![false; selection.normal_leaves.len()],
        generic_leaves: vec![false; selection.generic_leaves.len()],
        ops: vec![false; selection.ops.len()],
    };
    let groups = Selection {
        groups: full.groups.clone(),
        ..none(&full)
    };
    let leaves = Selection {
        normal_leaves: full.normal_leaves.clone(),
        generic_leaves: full.generic_leaves.clone(),
        ..groups.clone()
    };
    let mut warm = vec![0.0; n_cells];
    // The cells in slices of 16,384 timed one by one, 15 rounds, the fastest time of each slice summed:
    // a slice takes a fraction of a millisecond, so its fastest run is one that no other process
    // interrupted, and the sum estimates one idle core's time for all the cells, memory traffic included
    // (each round streams through all 46 MB of columns). Per cumulative selection, so that the
    // differences are the stages' times.
    let slice_len = 16 * 1024;
    let no_sinks: (&[Sink], bool) = (&[], false);
    for (name, selection, (sinks, with_output)) in [
        ("idle_core_groups_z_erfc", &groups, no_sinks),
        ("idle_core_plus_interval_leaves", &leaves, no_sinks),
        ("idle_core_plus_ops", &full, no_sinks),
        ("idle_core_plus_sink", &full, (&[sink][..], true)),
    ] {
        let mut fastest = vec![f64::INFINITY; n_cells.div_ceil(slice_len)];
        pool(1).install(|| {
            for _ in 0..15 {
                for (slice_idx, best) in fastest.iter_mut().enumerate() {
                    let start = slice_idx * slice_len;
                    let end = (start + slice_len).min(n_cells);
                    let slice_columns: Vec<&[f64]> = column_refs
                        .iter()
                        .map(|column| &column[start..end])
                        .collect();
                    let mut output = [&mut warm[start..end]];
                    let outputs: &mut [&mut [f64]] =
                        if with_output { &mut output } else { &mut [] };
                    let started = std::time::Instant::now();
                    let _ = batch::evaluate_selection(
                        &plan,
                        selection,
                        &slice_columns,
                        end - start,
                        &[],
                        sinks,
                        outputs,
                    );
                    *best = best.min(started.elapsed().as_secs_f64());
                }
            }
        });
        let sum: f64 = fastest.iter().sum();
        println!("{name}\t1\t{sum:.6}\t{sum:.6}\t{sum:.6}\t0");
    }
    for threads in [1, 2] {
        let pool = pool(threads);
        pool.install(|| {
            let read = timing(21, || {
                // Eight running maxima per chunk, so the loop is not one chain of dependent adds.
                let sum: f64 = column_refs
                    .iter()
                    .map(|column| {
                        column
                            .par_chunks(batch::CHUNK_LEN)
                            .map(|chunk| {
                                let mut lanes = [0.0f64; 8];
                                for block in chunk.chunks_exact(8) {
                                    for (lane, value) in lanes.iter_mut().zip(block) {
                                        *lane = lane.max(*value);
                                    }
                                }
                                lanes.iter().sum::<f64>()
                            })
                            .sum::<f64>()
                    })
                    .sum();
                std::hint::black_box(sum);
            });
            stage("read_inputs", threads, read);
            let write = timing(21, || {
                warm.par_chunks_mut(batch::CHUNK_LEN)
                    .for_each(|chunk| chunk.fill(0.5));
            });
            stage("write_warm_output", threads, write);
            let fresh = timing(21, || {
                let mut fresh = vec![0.0; n_cells];
                fresh
                    .par_chunks_mut(batch::CHUNK_LEN)
                    .for_each(|chunk| chunk.fill(0.5));
                std::hint::black_box(&fresh);
            });
            stage("write_fresh_output", threads, fresh);
            for (name, selection) in [
                ("groups_z_erfc", &groups),
                ("plus_interval_leaves", &leaves),
                ("plus_ops", &full),
            ] {
                let seconds = timing(21, || {
                    let _ = batch::evaluate_selection(
                        &plan,
                        selection,
                        &column_refs,
                        n_cells,
                        &[],
                        &[],
                        &mut [],
                    );
                });
                stage(name, threads, seconds);
            }
            let seconds = timing(21, || {
                let _ = batch::evaluate_selection(
                    &plan,
                    &full,
                    &column_refs,
                    n_cells,
                    &[],
                    &[sink],
                    &mut [warm.as_mut_slice()],
                );
            });
            stage("plus_sink_warm_output", threads, seconds);
            let seconds = timing(21, || {
                let _ = landscape::evaluate_columns(&prepared, &plan, &big, n_cells);
            });
            stage("evaluate_columns_fresh_output", threads, seconds);
        });
    }
}

/// A digest of the bits of the testbed landscape (90,000 cells, with hostile values written into some
/// cells' columns: NaN, infinities, zero and negative sigmas), to check that a kernel change keeps every
/// number: `compare -- digest` before and after must print the same line.
pub fn digest(text: &str) {
    let prepared = prepare(&SourceMap::single("testbed.coco", text));
    let star_map = testbed_star_map(&prepared, 300);
    let mut columns = landscape::input_columns(&prepared, &star_map, starmap::DEFAULT_MIN_SIGMA)
        .unwrap_or_else(|e| super::fail(e));
    let hostile = [
        f64::NAN,
        f64::INFINITY,
        f64::NEG_INFINITY,
        0.0,
        -0.0,
        -1.0,
        1.0e-310,
        1.0e300,
        0.1,
    ];
    for (k, column) in columns.iter_mut().enumerate() {
        for (idx, value) in column.iter_mut().enumerate().skip(k).step_by(97) {
            *value = hostile[(idx / 97) % hostile.len()];
        }
    }
    let n_cells = columns[0].len();
    let plan = Plan::new(&prepared.compiled.circuit);
    let values = landscape::evaluate_columns(&prepared, &plan, &columns, n_cells)
        .unwrap_or_else(|e| super::fail(e));
    let roots = batch::evaluate_roots(
        &plan,
        &columns.iter().map(Vec::as_slice).collect::<Vec<_>>(),
        n_cells,
    )
    .unwrap_or_else(|e| super::fail(e.to_string()));
    let mut hash: u64 = 0xcbf2_9ce4_8422_2325;
    for value in values.iter().chain(roots.iter().flatten()) {
        for byte in value.to_bits().to_le_bytes() {
            hash = (hash ^ u64::from(byte)).wrapping_mul(0x0100_0000_01b3);
        }
    }
    let nan = values.iter().filter(|v| v.is_nan()).count();
    println!("digest\t{n_cells} cells\t{nan} NaN\t{hash:016x}");
}
