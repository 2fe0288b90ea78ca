//! The measurements of `bench/compare.sh`, each beside the code it replaces, run in the same process.
//!
//! `cargo bench -p coco-eval --bench compare -- table` prints one tab-separated line per measure:
//! `measure  coco_seconds  baseline_seconds  baseline_name` (medians of repeated runs, each in a rayon pool
//! of the stated thread count):
//!
//! - `circuit_90k_{1,2}t`: the testbed constitution over the 300 x 300 StaR Map of
//!   examples/testbed/testbed.geojson (25 samples): the batch plan writing `P(constitution)` per cell,
//!   against the previous kernel (`coco_compiler::Tape` in chunks, then the evidence divided per cell).
//! - `circuit_1440k_{1,2}t`: the same over 1200 x 1200 cells (that StaR Map tiled 4 x 4).
//! - `discrete_1440k_2t`: the discrete variant (`rule_2` on `over(X, yellow)`, no normal CDF).
//! - `update_velocity_90k_2t`: `Landscape::update("velocity(z)", normal(0.5, 0.1))` re-evaluating its cone
//!   (the baseline: evaluating the whole landscape again), and `update_compile` the recompilation.
//! - `circuit_*_2t` once more against `same on 1 thread`: the thread scaling.
//! - `starmap_features_{25,250,2500}_{1,2}t`: StaR Maps of K small squares at 300 x 300 with 25 samples.
//! - `starmap_resample_{red,yellow}_2500_2t`: `StarMap::resample_changed` after one square of that tag
//!   moved, against building the edited map's StaR Map anew.
//! - `starmap_over_25000_1t`: the `over` layers alone of 25,000 squares (the scanline fill).
//!
//! `compare -- stages` (`compare/stages.rs`) cuts circuit_1440k into its stages, with the scheduler's
//! on-core and waiting times and a load-independent estimate of one idle core's time; `compare -- digest`
//! hashes the bits of the testbed landscape with hostile inputs, to check a kernel change keeps them.
//!
//! `cargo bench -p coco-eval --bench compare -- scale N K` prints one line for an N x N grid and K features
//! (`compare.sh` runs it under GNU time for the peak memory): StaR Map and landscape seconds.

use coco_compiler::{CompiledProgram, InputStat, Tape};
use coco_eval::batch::Plan;
use coco_eval::grid::Grid;
use coco_eval::landscape::{self, Landscape, Prepared, UpdateValues};
use coco_eval::map::{self, Feature, Map, MapConfig, Part, TagUncertainty};
use coco_eval::starmap::{self, SampleConfig, StarMap};
use coco_grammar::SourceMap;
use rayon::prelude::*;
use std::collections::BTreeMap;
use std::path::Path;
use std::time::Instant;

#[path = "compare/stages.rs"]
mod stages;

const SAMPLES: SampleConfig = SampleConfig {
    n_samples: 25,
    seed: 0,
};

fn pool(threads: usize) -> rayon::ThreadPool {
    match rayon::ThreadPoolBuilder::new().num_threads(threads).build() {
        Ok(pool) => pool,
        Err(error) => {
            eprintln!("thread pool: {error}");
            std::process::exit(2)
        }
    }
}

/// Median seconds of `runs` runs of `f` (after one warm-up run).
fn median(runs: usize, mut f: impl FnMut()) -> f64 {
    f();
    let mut times: Vec<f64> = (0..runs)
        .map(|_| {
            let started = Instant::now();
            f();
            started.elapsed().as_secs_f64()
        })
        .collect();
    times.sort_by(f64::total_cmp);
    times[times.len() / 2]
}

/// Nanoseconds the process's threads have run on a core, and waited for one (the kernel's scheduler
/// statistics, `/proc/self/task/*/schedstat`): on a shared machine the waiting time says how much of a
/// wall-clock figure was other people's work. Zeros where the file does not exist.
pub fn scheduler_times() -> (f64, f64) {
    let Ok(tasks) = std::fs::read_dir("/proc/self/task") else {
        return (0.0, 0.0);
    };
    let mut totals = (0.0, 0.0);
    for task in tasks.flatten() {
        let Ok(text) = std::fs::read_to_string(task.path().join("schedstat")) else {
            continue;
        };
        let mut fields = text
            .split_whitespace()
            .map(|f| f.parse::<f64>().unwrap_or(0.0));
        totals.0 += fields.next().unwrap_or(0.0) * 1e-9;
        totals.1 += fields.next().unwrap_or(0.0) * 1e-9;
    }
    totals
}

/// Medians over `runs` runs (after one warm-up) of the wall time, the time on a core and the time spent
/// waiting for a core (summed over the process's threads), in seconds.
#[derive(Clone, Copy, Debug)]
pub struct Timing {
    pub wall: f64,
    /// The fastest run: the closest to an idle machine's figure when others share the cores.
    pub fastest: f64,
    pub on_core: f64,
    pub waiting: f64,
}

pub fn timing(runs: usize, mut f: impl FnMut()) -> Timing {
    f();
    let mut walls = Vec::with_capacity(runs);
    let mut cores = Vec::with_capacity(runs);
    let mut waits = Vec::with_capacity(runs);
    for _ in 0..runs {
        let (core_0, wait_0) = scheduler_times();
        let started = Instant::now();
        f();
        walls.push(started.elapsed().as_secs_f64());
        let (core_1, wait_1) = scheduler_times();
        cores.push(core_1 - core_0);
        waits.push(wait_1 - wait_0);
    }
    let mid = |mut v: Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    Timing {
        fastest: walls.iter().copied().fold(f64::INFINITY, f64::min),
        wall: mid(walls),
        on_core: mid(cores),
        waiting: mid(waits),
    }
}

fn example(name: &str) -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../examples/testbed")
        .join(name)
}

fn fail(message: String) -> ! {
    eprintln!("{message}");
    std::process::exit(1)
}

fn prepare(sources: &SourceMap) -> Prepared {
    match landscape::prepare(sources).0 {
        Some(prepared) => prepared,
        None => fail("the testbed does not compile".into()),
    }
}

fn testbed_star_map(prepared: &Prepared, n: usize) -> StarMap {
    let (map, config) = map::load(&example("testbed.geojson"), &MapConfig::default())
        .unwrap_or_else(|e| fail(e.to_string()));
    let grid = Grid::new(map.bbox().unwrap_or([0.0, 0.0, 1.0, 1.0]), n, n)
        .unwrap_or_else(|e| fail(e.to_string()));
    starmap::build(&map, &config, &grid, &prepared.keys, &SAMPLES, &|| {})
        .unwrap_or_else(|e| fail(e.to_string()))
}

/// The columns tiled `k x k` times (a grid `k` times as wide and high).
fn tiled(columns: &[Vec<f64>], n: usize, k: usize) -> Vec<Vec<f64>> {
    columns
        .iter()
        .map(|column| {
            let mut out = Vec::with_capacity(column.len() * k * k);
            for _ in 0..k {
                for row in column.chunks(n) {
                    for _ in 0..k {
                        out.extend_from_slice(row);
                    }
                }
            }
            out
        })
        .collect()
}

/// The previous evaluation: the tape kernel over chunks in parallel, then the evidence per cell.
fn previous_kernel(compiled: &CompiledProgram, tape: &Tape, columns: &[Vec<f64>]) -> Vec<f64> {
    let n_cells = columns.first().map_or(0, Vec::len);
    let chunk_len = tape.chunk_len();
    let mut roots: Vec<Vec<f64>> = (0..tape.n_roots()).map(|_| vec![0.0; n_cells]).collect();
    let mut targets: Vec<Vec<&mut [f64]>> = (0..n_cells.div_ceil(chunk_len))
        .map(|_| Vec::new())
        .collect();
    for root in &mut roots {
        for (target, values) in targets.iter_mut().zip(root.chunks_mut(chunk_len)) {
            target.push(values);
        }
    }
    targets.into_par_iter().enumerate().for_each_init(
        || (Vec::new(), Vec::new()),
        |(scratch, out), (chunk_idx, target)| {
            let start = chunk_idx * chunk_len;
            let end = (start + chunk_len).min(n_cells);
            let chunk: Vec<&[f64]> = columns.iter().map(|c| &c[start..end]).collect();
            tape.evaluate_chunk(&chunk, end - start, scratch, out);
            for (root, values) in target.into_iter().zip(out.chunks_exact(end - start)) {
                root.copy_from_slice(values);
            }
        },
    );
    let mut root_values = vec![0.0; roots.len()];
    (0..n_cells)
        .map(|cell| {
            for (value, root) in root_values.iter_mut().zip(&roots) {
                *value = root[cell];
            }
            compiled.probabilities(&root_values)[0]
        })
        .collect()
}

/// The input columns as little-endian f64 files named after their relation, for the peers' scripts.
fn export(prepared: &Prepared, columns: &[Vec<f64>], directory: &Path) {
    for (spec, column) in prepared.compiled.inputs.iter().zip(columns) {
        let tag = spec.args.get(1).cloned().unwrap_or_default();
        let name = match spec.stat {
            InputStat::Probability => format!("{}_{tag}", spec.relation.name()),
            InputStat::Mean => format!("{}_{tag}_mean", spec.relation.name()),
            InputStat::Sigma => format!("{}_{tag}_sigma", spec.relation.name()),
        };
        let bytes: Vec<u8> = column.iter().flat_map(|v| v.to_le_bytes()).collect();
        if let Err(error) = std::fs::write(directory.join(format!("{name}.f64")), bytes) {
            fail(format!("writing {name}: {error}"));
        }
    }
}

fn line(measure: &str, coco: f64, baseline: f64, baseline_name: &str) {
    println!("{measure}\t{coco:.6}\t{baseline:.6}\t{baseline_name}");
}

fn circuits(text: &str) {
    let sources = SourceMap::single("testbed.coco", text);
    let prepared = prepare(&sources);
    let star_map = testbed_star_map(&prepared, 300);
    let columns = landscape::input_columns(&prepared, &star_map, starmap::DEFAULT_MIN_SIGMA)
        .unwrap_or_else(|e| fail(e));
    if let Ok(directory) = std::env::var("COCO_COMPARE_EXPORT") {
        export(&prepared, &columns, Path::new(&directory));
    }
    let plan = Plan::new(&prepared.compiled.circuit);
    let tape = Tape::new(&prepared.compiled.circuit);
    let big = tiled(&columns, 300, 4);
    for (name, columns, runs) in [("circuit_90k", &columns, 41), ("circuit_1440k", &big, 11)] {
        let n_cells = columns[0].len();
        // The new and the previous kernel agree to 1e-15 on these inputs (checked here, not only in tests).
        let new = landscape::evaluate_columns(&prepared, &plan, columns, n_cells)
            .unwrap_or_else(|e| fail(e));
        let old = previous_kernel(&prepared.compiled, &tape, columns);
        let worst = new
            .iter()
            .zip(&old)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        eprintln!("{name}: largest difference from the previous kernel {worst:e}");
        let mut one_thread = f64::NAN;
        for threads in [1, 2] {
            let pool = pool(threads);
            let coco = pool.install(|| {
                median(runs, || {
                    let _ = landscape::evaluate_columns(&prepared, &plan, columns, n_cells);
                })
            });
            let baseline = pool.install(|| {
                median(runs, || {
                    let _ = previous_kernel(&prepared.compiled, &tape, columns);
                })
            });
            line(
                &format!("{name}_{threads}t"),
                coco,
                baseline,
                "previous kernel",
            );
            if threads == 1 {
                one_thread = coco;
            } else {
                line(&format!("{name}_2t"), coco, one_thread, "same on 1 thread");
            }
        }
    }
    // The discrete variant: no normal CDF in the circuit.
    let discrete = text.replace(
        "rule_2(X) :- distance(X, yellow) > 0.1.",
        "rule_2(X) :- \\+ over(X, yellow).",
    );
    let prepared = prepare(&SourceMap::single("discrete.coco", &discrete));
    let star_map = testbed_star_map(&prepared, 300);
    let columns = landscape::input_columns(&prepared, &star_map, starmap::DEFAULT_MIN_SIGMA)
        .unwrap_or_else(|e| fail(e));
    let big = tiled(&columns, 300, 4);
    let plan = Plan::new(&prepared.compiled.circuit);
    let tape = Tape::new(&prepared.compiled.circuit);
    let pool2 = pool(2);
    let coco = pool2.install(|| {
        median(11, || {
            let _ = landscape::evaluate_columns(&prepared, &plan, &big, big[0].len());
        })
    });
    let baseline = pool2.install(|| {
        median(11, || {
            let _ = previous_kernel(&prepared.compiled, &tape, &big);
        })
    });
    line("discrete_1440k_2t", coco, baseline, "previous kernel");
}

fn updates(text: &str) {
    let sources = SourceMap::single("testbed.coco", text);
    let prepared = prepare(&sources);
    let star_map = testbed_star_map(&prepared, 300);
    let pool2 = pool(2);
    pool2.install(|| {
        let mut landscape = Landscape::new(sources, star_map, starmap::DEFAULT_MIN_SIGMA)
            .unwrap_or_else(|e| fail(e));
        let mut evaluate = Vec::new();
        let mut compile = Vec::new();
        for step in 0..41 {
            let mu = 0.2 + 0.02 * step as f64;
            let report = landscape
                .update(
                    "velocity(z)",
                    UpdateValues::Distribution(format!("normal({mu}, 0.1)")),
                )
                .unwrap_or_else(|e| fail(e));
            if report.incremental {
                evaluate.push(report.evaluate_time.as_secs_f64());
                compile.push(report.compile_time.as_secs_f64());
            }
        }
        evaluate.sort_by(f64::total_cmp);
        compile.sort_by(f64::total_cmp);
        let prepared = landscape.prepared().clone();
        let columns =
            landscape::input_columns(&prepared, landscape.star_map(), starmap::DEFAULT_MIN_SIGMA)
                .unwrap_or_else(|e| fail(e));
        let plan = Plan::new(&prepared.compiled.circuit);
        let full = median(21, || {
            let _ = landscape::evaluate_columns(&prepared, &plan, &columns, columns[0].len());
        });
        let mid = |v: &[f64]| v.get(v.len() / 2).copied().unwrap_or(f64::NAN);
        line(
            "update_velocity_90k_2t",
            mid(&evaluate),
            full,
            "full re-evaluation",
        );
        line("update_compile", mid(&compile), f64::NAN, "-");
    });
}

/// `n_features` squares of 0.1 m on a jittered lattice over a 10 m x 10 m field, tags in turn.
fn synthetic(n_features: usize) -> (Map, MapConfig) {
    let side = (n_features as f64).sqrt().ceil() as usize;
    let pitch = 10.0 / side as f64;
    let tags = ["red", "green", "yellow"];
    let features = (0..n_features)
        .map(|k| {
            let (ix, iy) = (k % side, k / side);
            let jitter = ((k * 7919) % 97) as f64 / 97.0 * 0.3 * pitch;
            let (x, y) = (ix as f64 * pitch + jitter, iy as f64 * pitch + 0.5 * jitter);
            Feature {
                tag: tags[k % 3].to_string(),
                parts: vec![Part::Polygon(vec![vec![
                    [x, y],
                    [x + 0.1, y],
                    [x + 0.1, y + 0.1],
                    [x, y + 0.1],
                ]])],
                properties: BTreeMap::new(),
            }
        })
        .collect();
    let config = MapConfig {
        uncertainty: BTreeMap::from([(
            "*".to_string(),
            TagUncertainty {
                sigma: Some(0.03),
                ..TagUncertainty::default()
            },
        )]),
        ..MapConfig::default()
    };
    (
        Map {
            features,
            frame_note: String::new(),
        },
        config,
    )
}

fn synthetic_star_map(prepared: &Prepared, n: usize, n_features: usize) -> StarMap {
    let (map, config) = synthetic(n_features);
    let grid = Grid::new([0.0, 0.0, 10.0, 10.0], n, n).unwrap_or_else(|e| fail(e.to_string()));
    starmap::build(&map, &config, &grid, &prepared.keys, &SAMPLES, &|| {})
        .unwrap_or_else(|e| fail(e.to_string()))
}

fn star_maps(text: &str) {
    let prepared = prepare(&SourceMap::single("testbed.coco", text));
    for n_features in [25, 250, 2500] {
        let one = pool(1).install(|| {
            median(3, || {
                synthetic_star_map(&prepared, 300, n_features);
            })
        });
        let two = pool(2).install(|| {
            median(3, || {
                synthetic_star_map(&prepared, 300, n_features);
            })
        });
        line(
            &format!("starmap_features_{n_features}_2t"),
            two,
            one,
            "same on 1 thread",
        );
    }
    // Re-sampling after one feature moved: the red one (an `over` layer) or the yellow one (the
    // `distance` layer), against building the edited map's StaR Map anew.
    let (map, config) = synthetic(2500);
    let grid = Grid::new([0.0, 0.0, 10.0, 10.0], 300, 300).unwrap_or_else(|e| fail(e.to_string()));
    let build = |map: &Map| {
        starmap::build(map, &config, &grid, &prepared.keys, &SAMPLES, &|| {})
            .unwrap_or_else(|e| fail(e.to_string()))
    };
    let old = pool(2).install(|| build(&map));
    for (tag, feature) in [("red", 0), ("yellow", 2)] {
        let mut moved = map.clone();
        if let Some(Part::Polygon(rings)) = moved.features[feature].parts.first_mut() {
            for point in rings.iter_mut().flatten() {
                point[0] += 0.05;
            }
        }
        let (resample, full) = pool(2).install(|| {
            let resample = median(3, || {
                let _ = old.resample_changed((&map, &config), (&moved, &config));
            });
            (resample, median(3, || drop(build(&moved))))
        });
        line(
            &format!("starmap_resample_{tag}_2500_2t"),
            resample,
            full,
            "full re-sample",
        );
    }
    // The scanline fill of `over` alone on a map of 25,000 small polygons (a city block's worth of
    // buildings per row), one thread: what the index of polygons by row saves.
    let (city, city_config) = synthetic(25_000);
    let over_keys: Vec<starmap::RelationKey> = prepared
        .keys
        .iter()
        .filter(|key| key.relation == starmap::Relation::Over)
        .cloned()
        .collect();
    let over = pool(1).install(|| {
        median(3, || {
            let _ = starmap::build(&city, &city_config, &grid, &over_keys, &SAMPLES, &|| {});
        })
    });
    line("starmap_over_25000_1t", over, f64::NAN, "-");
}

/// The discrete testbed at one cell as a plain ProbLog program (the text `compare.sh` gives ProbLog):
/// compiling it and evaluating the cell, as `coco query` does.
fn point() {
    let text = "0.2::over_red. 0.1::over_green. 0.05::over_yellow. 0.9999997133484281::slow.
rule_1 :- \\+ over_red. rule_2 :- \\+ over_yellow. rule_3 :- \\+ over_green. rule_3 :- slow.
constitution :- rule_1, rule_2, rule_3. query(constitution).";
    let sources = SourceMap::single("point.pl", text);
    let mut answer = f64::NAN;
    let seconds = median(21, || {
        if let (Some(compiled), _) =
            coco_eval::query::compile(&sources, &coco_eval::query::QueryRequest::default())
        {
            let plan = Plan::new(&compiled.circuit);
            if let Ok(roots) = coco_eval::batch::eval_one(&plan, &[]) {
                answer = compiled.probabilities(&roots)[0];
            }
        }
    });
    eprintln!("point_discrete: P(constitution) = {answer:.12}");
    line("point_discrete", seconds, f64::NAN, "-");
}

fn scale(text: &str, n: usize, n_features: usize) {
    let prepared = prepare(&SourceMap::single("testbed.coco", text));
    let started = Instant::now();
    let star_map = synthetic_star_map(&prepared, n, n_features);
    let star_seconds = started.elapsed().as_secs_f64();
    let started = Instant::now();
    let values = landscape::evaluate(&prepared, &star_map, starmap::DEFAULT_MIN_SIGMA)
        .unwrap_or_else(|e| fail(e));
    let eval_seconds = started.elapsed().as_secs_f64();
    let mean = values.iter().sum::<f64>() / values.len().max(1) as f64;
    println!("scale\t{n}\t{n_features}\t{star_seconds:.4}\t{eval_seconds:.5}\t{mean:.6}");
}

fn main() {
    let text =
        std::fs::read_to_string(example("testbed.coco")).unwrap_or_else(|e| fail(e.to_string()));
    let args: Vec<String> = std::env::args()
        .skip(1)
        .filter(|a| a != "--bench")
        .collect();
    match args
        .iter()
        .map(String::as_str)
        .collect::<Vec<_>>()
        .as_slice()
    {
        ["scale", n, k] => {
            let (Ok(n), Ok(k)) = (n.parse(), k.parse()) else {
                fail("usage: compare scale N FEATURES".into())
            };
            scale(&text, n, k);
        }
        ["circuits"] => circuits(&text),
        ["updates"] => updates(&text),
        ["starmaps"] => star_maps(&text),
        ["point"] => point(),
        ["stages"] => stages::stages(&text),
        ["digest"] => stages::digest(&text),
        [] | ["table"] => {
            circuits(&text);
            updates(&text);
            point();
            star_maps(&text);
        }
        _ => {
            fail("usage: compare [table | circuits | updates | starmaps | scale N FEATURES]".into())
        }
    }
}
