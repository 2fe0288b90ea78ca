//! StaR Maps and landscapes of the testbed, and how they scale.
//!
//! - `starmap/testbed_300x300`: the StaR Map of the three relations the testbed constitution reads
//!   (`over(X, red)`, `over(X, green)`, `distance(X, yellow)`) over 300 x 300 cells with 25 samples, from
//!   examples/testbed/testbed.geojson (ProMis needs about 65 s for this; target < 1 s on 2 cores).
//! - `eval/testbed_300x300`: what `coco eval` does end to end short of the PNG: compile the constitution,
//!   build the StaR Map, evaluate the circuit in every cell, write a `.npy` (target < 1.5 s).
//! - `cells/NxN`: the testbed StaR Map at 150^2, 300^2, 600^2 cells (1x, 4x, 16x).
//! - `features/K`: synthetic maps of K = 25, 250, 2500 small squares (a third each red, green, yellow),
//!   300 x 300 cells, 25 samples; from 64 primitives on, distances go through the bucket grid.

use coco_eval::grid::Grid;
use coco_eval::landscape::{self, Prepared};
use coco_eval::landscape_output::{write_landscape, LandscapeMeta, Overlay};
use coco_eval::map::{self, Feature, Map, MapConfig, Part, TagUncertainty};
use coco_eval::starmap::{self, SampleConfig};
use coco_grammar::SourceMap;
use criterion::{criterion_group, criterion_main, Criterion};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

const SAMPLES: SampleConfig = SampleConfig {
    n_samples: 25,
    seed: 0,
};

fn example(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../examples/testbed")
        .join(name)
}

fn testbed() -> Option<(Map, MapConfig, String)> {
    let (map, config) = map::load(&example("testbed.geojson"), &MapConfig::default()).ok()?;
    let text = std::fs::read_to_string(example("testbed.coco")).ok()?;
    Some((map, config, text))
}

fn prepare(text: &str) -> Option<Prepared> {
    landscape::prepare(&SourceMap::single("testbed.coco", text)).0
}

fn grid_over(map: &Map, n: usize) -> Option<Grid> {
    Grid::new(map.bbox()?, n, n).ok()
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

fn benches(c: &mut Criterion) {
    let Some((map, config, text)) = testbed() else {
        eprintln!("examples/testbed not found; nothing to measure");
        return;
    };
    let Some(prepared) = prepare(&text) else {
        eprintln!("the testbed constitution does not compile; nothing to measure");
        return;
    };
    let mut group = c.benchmark_group("starmap");
    group.sample_size(10);
    if let Some(grid) = grid_over(&map, 300) {
        group.bench_function("testbed_300x300", |b| {
            b.iter(|| starmap::build(&map, &config, &grid, &prepared.keys, &SAMPLES, &|| {}))
        });
    }
    group.finish();

    let mut group = c.benchmark_group("eval");
    group.sample_size(10);
    let out = std::env::temp_dir().join(format!("coco-bench-{}.npy", std::process::id()));
    group.bench_function("testbed_300x300", |b| {
        b.iter(|| -> Option<()> {
            let prepared = prepare(&text)?;
            let grid = grid_over(&map, 300)?;
            let star_map =
                starmap::build(&map, &config, &grid, &prepared.keys, &SAMPLES, &|| {}).ok()?;
            let values =
                landscape::evaluate(&prepared, &star_map, starmap::DEFAULT_MIN_SIGMA).ok()?;
            let meta = LandscapeMeta::default();
            write_landscape(&out, &grid, &values, &Overlay::default(), &meta).ok()
        })
    });
    let _ = std::fs::remove_file(&out);
    group.finish();

    let mut group = c.benchmark_group("cells");
    group.sample_size(10);
    for n in [150, 300, 600] {
        if let Some(grid) = grid_over(&map, n) {
            group.bench_function(format!("{n}x{n}"), |b| {
                b.iter(|| starmap::build(&map, &config, &grid, &prepared.keys, &SAMPLES, &|| {}))
            });
        }
    }
    group.finish();

    let mut group = c.benchmark_group("features");
    group.sample_size(10);
    for n_features in [25, 250, 2500] {
        let (map, config) = synthetic(n_features);
        if let Some(grid) = grid_over(&map, 300) {
            group.bench_function(format!("{n_features}"), |b| {
                b.iter(|| starmap::build(&map, &config, &grid, &prepared.keys, &SAMPLES, &|| {}))
            });
        }
    }
    group.finish();
}

criterion_group!(starmap_benches, benches);
criterion_main!(starmap_benches);
