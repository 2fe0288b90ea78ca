//! Planning on the testbed, and what the implicit A* was measured against.
//!
//! - `plan/implicit_astar_300x300x3`: graph construction (costs, forbidden mask) plus A* over 300 x 300
//!   cells x 3 speeds on the testbed's three landscapes, west to east vertiport (issue target < 0.3 s;
//!   the Python reference needs about 20 s).
//! - `plan/petgraph_astar_300x300x3`: the same search with the graph built explicitly as a petgraph
//!   `DiGraph` and petgraph's `astar` (the alternative docs/notes/planner.md compares).
//! - `plan/implicit_dijkstra_300x300x3`: the implicit search without the heuristic.
//! - `chain/testbed_300x300`: map -> StaR Map (25 samples) -> 3 landscapes -> calibration per heading
//!   (empirical blur, 64 offsets, synthetic errors of the recorded size) -> plan over all speeds
//!   (issue target < 3 s on 2 cores).

use coco_eval::grid::Grid;
use coco_eval::map::{self, MapConfig};
use coco_eval::starmap::{SampleConfig, DEFAULT_MIN_SIGMA};
use coco_plan::astar::{astar, search, Guidance};
use coco_plan::calibrate::{Calibrator, EmpiricalErrorBlur};
use coco_plan::explicit_graph;
use coco_plan::flight_log::{ErrorLibrary, ErrorSequence, SpeedErrors};
use coco_plan::graph::{Landscapes, PlanConfig, PlanGraph};
use coco_plan::landscapes::{speed_landscapes, Constitution, LandscapeSource, DEFAULT_PERCEPTION};
use criterion::{criterion_group, criterion_main, Criterion};
use std::path::Path;

const SPEEDS: [f64; 3] = [0.2, 0.5, 1.0];
const START: [f64; 2] = [0.3, 1.4];
const GOAL: [f64; 2] = [3.3, 1.4];

fn example(name: &str) -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../examples/testbed")
        .join(name)
}

fn constitution() -> Option<Constitution> {
    Some(Constitution {
        file_name: "testbed.coco".into(),
        text: std::fs::read_to_string(example("testbed.coco")).ok()?,
    })
}

/// Errors of the recorded size (lag about 0.45 v / 1 m/s, a few cm cross-track), 200 per speed.
fn synthetic_library() -> ErrorLibrary {
    ErrorLibrary {
        speeds: SPEEDS
            .iter()
            .map(|&speed| SpeedErrors {
                speed,
                sequences: vec![ErrorSequence {
                    errors: (0..200)
                        .map(|k| {
                            let phase = k as f64 * 0.37;
                            [
                                0.45 * speed + 0.05 * phase.sin(),
                                0.03 * (phase * 1.7).cos(),
                            ]
                        })
                        .collect(),
                    time_step: 0.1,
                    recorded: None,
                    residuals: None,
                }],
                fitted: None,
            })
            .collect(),
    }
}

fn bench_plan(c: &mut Criterion) {
    let Some(constitution) = constitution() else {
        return;
    };
    let Ok((map, map_config)) = map::load(&example("testbed.geojson"), &MapConfig::default())
    else {
        return;
    };
    let Some(Ok(grid)) = map.bbox().map(|bbox| Grid::new(bbox, 300, 300)) else {
        return;
    };
    let source = LandscapeSource {
        map: &map,
        map_config: &map_config,
        grid: &grid,
        sample_config: SampleConfig {
            n_samples: 25,
            seed: 0,
        },
        min_sigma: DEFAULT_MIN_SIGMA,
    };
    let Ok(landscapes) =
        speed_landscapes(&constitution, DEFAULT_PERCEPTION, &SPEEDS, None, &source)
    else {
        return;
    };
    let config = PlanConfig {
        min_compliance: 0.5,
        ..PlanConfig::default()
    };
    let build = || {
        PlanGraph::new(
            grid.clone(),
            SPEEDS.to_vec(),
            Landscapes::per_speed(landscapes.values.clone()),
            config.clone(),
        )
    };
    let mut group = c.benchmark_group("plan");
    group.sample_size(10);
    group.bench_function("implicit_astar_300x300x3", |b| {
        b.iter(|| {
            build()
                .and_then(|graph| astar(&graph, START, GOAL))
                .map(|plan| plan.cost)
        })
    });
    group.bench_function("implicit_dijkstra_300x300x3", |b| {
        b.iter(|| {
            build()
                .and_then(|graph| search(&graph, START, GOAL, Guidance::Dijkstra))
                .map(|plan| plan.cost)
        })
    });
    group.bench_function("petgraph_astar_300x300x3", |b| {
        b.iter(|| {
            let graph = build().ok()?;
            let explicit = explicit_graph::build(&graph, START, GOAL).ok()?;
            explicit_graph::astar(&graph, &explicit).map(|(cost, _)| cost)
        })
    });
    group.finish();

    let library = synthetic_library();
    let mut group = c.benchmark_group("chain");
    group.sample_size(10);
    group.bench_function("testbed_300x300", |b| {
        b.iter(|| {
            let landscapes =
                speed_landscapes(&constitution, DEFAULT_PERCEPTION, &SPEEDS, None, &source).ok()?;
            let calibrator = EmpiricalErrorBlur {
                library: &library,
                n_offsets: 64,
                seed: 0,
            };
            let calibrated: Vec<Vec<Vec<f64>>> = SPEEDS
                .iter()
                .zip(&landscapes.values)
                .map(|(&speed, values)| calibrator.calibrate(&grid, values, speed))
                .collect::<Result<_, _>>()
                .ok()?;
            let graph = PlanGraph::new(
                grid.clone(),
                SPEEDS.to_vec(),
                Landscapes::per_speed_and_heading(calibrated).ok()?,
                config.clone(),
            )
            .ok()?;
            astar(&graph, START, GOAL).ok().map(|plan| plan.cost)
        })
    });
    group.finish();
}

criterion_group!(benches, bench_plan);
criterion_main!(benches);
