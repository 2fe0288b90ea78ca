//! The planner against independent answers: petgraph's Dijkstra on the explicitly built graph (random
//! small grids, random landscapes, random weights), the heuristic against true costs, alpha = 0 against
//! the known shortest time on an open grid, and forbidden cells against the path.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use coco_eval::grid::Grid;
use coco_plan::astar::{astar, search, Guidance};
use coco_plan::error::{Endpoint, PlanError};
use coco_plan::explicit_graph;
use coco_plan::graph::{Landscapes, PlanConfig, PlanGraph, N_HEADINGS};
use coco_plan::path::Path;
use proptest::prelude::*;

/// A landscape from a seed: a mix of safe cells, risky cells and walls.
fn landscape(n_cells: usize, seed: u64) -> Vec<f64> {
    let mut state = seed
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    (0..n_cells)
        .map(|_| {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            let unit = (state >> 11) as f64 / (1u64 << 53) as f64;
            if unit < 0.15 {
                0.0
            } else {
                unit
            }
        })
        .collect()
}

fn graph_for(
    n_x: usize,
    n_y: usize,
    speeds: Vec<f64>,
    per_heading: bool,
    seed: u64,
    config: PlanConfig,
) -> PlanGraph {
    let grid = Grid::new([0.0, 0.0, n_x as f64 * 0.1, n_y as f64 * 0.07], n_x, n_y).unwrap();
    let n_cells = grid.n_cells();
    let landscapes = if per_heading {
        Landscapes::per_speed_and_heading(
            (0..speeds.len())
                .map(|speed_idx| {
                    (0..N_HEADINGS)
                        .map(|heading| {
                            landscape(n_cells, seed + 31 * speed_idx as u64 + heading as u64)
                        })
                        .collect()
                })
                .collect(),
        )
        .unwrap()
    } else {
        Landscapes::per_speed(
            (0..speeds.len())
                .map(|speed_idx| landscape(n_cells, seed + 7 * speed_idx as u64))
                .collect(),
        )
    };
    PlanGraph::new(grid, speeds, landscapes, config).unwrap()
}

fn corner_points(graph: &PlanGraph) -> ([f64; 2], [f64; 2]) {
    (graph.grid.centre(0), graph.grid.centre(graph.n_cells() - 1))
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    /// A* finds exactly the cost petgraph's Dijkstra finds, and the path's own cost adds up to it.
    #[test]
    fn astar_cost_equals_dijkstra(
        n_x in 2usize..9, n_y in 2usize..9, seed in 0u64..10_000, per_heading in any::<bool>(),
        alpha in 0.0f64..4.0, beta in 0.0f64..3.0, energy in 0.0f64..1.0,
        min_compliance in 0.0f64..0.3, n_speeds in 1usize..4,
    ) {
        let speeds = [0.2, 0.5, 1.0][..n_speeds].to_vec();
        let config = PlanConfig { alpha, beta, energy_weight: energy, speed_change_time: 0.1, min_compliance };
        let graph = graph_for(n_x, n_y, speeds, per_heading, seed, config);
        let (start, goal) = corner_points(&graph);
        let explicit = explicit_graph::build(&graph, start, goal);
        let found = astar(&graph, start, goal);
        match (explicit, found) {
            (Ok(explicit), Ok(plan)) => {
                let reference = explicit_graph::dijkstra_cost(&explicit).unwrap();
                prop_assert!((plan.cost - reference).abs() <= 1e-9 * (1.0 + reference), "{} vs {}", plan.cost, reference);
                let path = Path::from_plan(&graph, &plan);
                let last = path.waypoints.last().unwrap().cumulative_cost;
                prop_assert!((last - plan.cost).abs() <= 1e-9 * (1.0 + plan.cost));
                let dijkstra = search(&graph, start, goal, Guidance::Dijkstra).unwrap();
                prop_assert!((dijkstra.cost - reference).abs() <= 1e-9 * (1.0 + reference));
            }
            (Ok(explicit), Err(PlanError::NoPath { .. })) => {
                prop_assert_eq!(explicit_graph::dijkstra_cost(&explicit), None);
            }
            (Err(a), Err(b)) => prop_assert_eq!(a, b),
            (a, b) => prop_assert!(false, "explicit {:?} vs implicit {:?}", a.err(), b.err()),
        }
    }

    /// From every allowed cell, the heuristic is at most the true cost to the goal.
    #[test]
    fn heuristic_never_overestimates(n_x in 2usize..7, n_y in 2usize..7, seed in 0u64..10_000) {
        let config = PlanConfig { min_compliance: 0.1, ..PlanConfig::default() };
        let graph = graph_for(n_x, n_y, vec![0.2, 0.5, 1.0], false, seed, config);
        let goal_cell = graph.n_cells() - 1;
        let goal = graph.grid.centre(goal_cell);
        for cell in 0..graph.n_cells() {
            let start = graph.grid.centre(cell);
            if let Ok(plan) = search(&graph, start, goal, Guidance::Dijkstra) {
                prop_assert!(graph.heuristic(cell, goal_cell) <= plan.cost + 1e-12);
            }
        }
    }

    /// Every state of a found path is allowed, so its compliance is at least the minimum.
    #[test]
    fn forbidden_cells_are_never_crossed(n_x in 3usize..12, n_y in 3usize..12, seed in 0u64..10_000) {
        let config = PlanConfig { min_compliance: 0.3, ..PlanConfig::default() };
        let graph = graph_for(n_x, n_y, vec![0.5, 1.0], false, seed, config);
        let (start, goal) = corner_points(&graph);
        if let Ok(plan) = astar(&graph, start, goal) {
            for state in &plan.states {
                prop_assert!(!graph.is_forbidden(*state));
                let (speed_idx, cell) = graph.split(*state);
                prop_assert!(graph.landscapes.probability(speed_idx, 0, cell) >= 0.3);
            }
        }
    }
}

/// With alpha = 0 on an open grid the cost is the octile distance at the top speed.
#[test]
fn alpha_zero_gives_the_shortest_time() {
    let grid = Grid::new([0.0, 0.0, 2.0, 1.0], 20, 10).unwrap();
    let risky: Vec<f64> = (0..grid.n_cells())
        .map(|cell| 0.2 + 0.7 * ((cell * 7) % 11) as f64 / 10.0)
        .collect();
    let landscapes = Landscapes::per_speed(vec![risky.clone(), risky.clone(), risky]);
    let config = PlanConfig {
        alpha: 0.0,
        beta: 1.0,
        ..PlanConfig::default()
    };
    let graph = PlanGraph::new(grid.clone(), vec![0.2, 0.5, 1.0], landscapes, config).unwrap();
    let start = grid.centre(grid.cell_of([0.05, 0.05]).unwrap());
    let goal = grid.centre(grid.cell_of([1.75, 0.85]).unwrap());
    let plan = astar(&graph, start, goal).unwrap();
    // 17 columns and 8 rows apart: 8 diagonal and 9 straight moves of 0.1 m, at 1 m/s.
    let expected = 8.0 * 0.1 * 2f64.sqrt() + 9.0 * 0.1;
    assert!(
        (plan.cost - expected).abs() < 1e-9,
        "{} vs {expected}",
        plan.cost
    );
    let path = Path::from_plan(&graph, &plan);
    assert!(path.waypoints.iter().all(|waypoint| waypoint.speed == 1.0));
}

/// A wall with one gap: the path goes through the gap; closing it gives a typed "no path" error.
#[test]
fn walls_are_respected_and_no_path_is_reported() {
    let grid = Grid::new([0.0, 0.0, 1.0, 1.0], 10, 10).unwrap();
    let wall = |gap: bool| -> Vec<f64> {
        (0..100)
            .map(|cell| {
                let (ix, iy) = (cell % 10, cell / 10);
                if ix == 5 && !(gap && iy == 8) {
                    0.0
                } else {
                    1.0
                }
            })
            .collect()
    };
    let config = PlanConfig {
        min_compliance: 0.5,
        ..PlanConfig::default()
    };
    let open = PlanGraph::new(
        grid.clone(),
        vec![1.0],
        Landscapes::per_speed(vec![wall(true)]),
        config.clone(),
    )
    .unwrap();
    let plan = astar(&open, [0.05, 0.05], [0.95, 0.05]).unwrap();
    assert!(plan.states.contains(&(8 * 10 + 5)));
    let closed = PlanGraph::new(
        grid,
        vec![1.0],
        Landscapes::per_speed(vec![wall(false)]),
        config,
    )
    .unwrap();
    assert!(matches!(
        astar(&closed, [0.05, 0.05], [0.95, 0.05]),
        Err(PlanError::NoPath { .. })
    ));
    let outside = astar(&closed, [-0.5, 0.05], [0.95, 0.05]).unwrap_err();
    assert!(matches!(
        outside,
        PlanError::OutsideGrid {
            endpoint: Endpoint::Start,
            ..
        }
    ));
    assert_eq!(
        outside.to_string(),
        "the start (-0.5, 0.05) lies outside the grid x 0..1, y 0..1"
    );
    let forbidden = astar(&closed, [0.05, 0.05], [0.55, 0.05]).unwrap_err();
    assert!(
        matches!(
            forbidden,
            PlanError::Forbidden {
                endpoint: Endpoint::Goal,
                ..
            }
        ),
        "{forbidden}"
    );
}

/// Slow is cheap where compliance depends on speed: the dynamic planner slows down over a zone that is
/// only compliant at low speed and flies fast elsewhere.
#[test]
fn dynamic_speed_slows_over_a_slow_zone() {
    let grid = Grid::new([0.0, 0.0, 3.0, 0.3], 30, 3).unwrap();
    let slow_zone = |cell: usize| (10..20).contains(&(cell % 30));
    let fast: Vec<f64> = (0..90)
        .map(|cell| if slow_zone(cell) { 0.01 } else { 1.0 })
        .collect();
    let slow = vec![1.0; 90];
    let graph = PlanGraph::new(
        grid,
        vec![0.2, 1.0],
        Landscapes::per_speed(vec![slow, fast]),
        PlanConfig::default(),
    )
    .unwrap();
    let path = Path::from_plan(&graph, &astar(&graph, [0.05, 0.15], [2.95, 0.15]).unwrap());
    let speed_at = |x: f64| {
        path.waypoints
            .iter()
            .filter(|waypoint| (waypoint.x - x).abs() < 0.01)
            .map(|waypoint| waypoint.speed)
            .fold(f64::NAN, f64::min)
    };
    assert_eq!(speed_at(0.45), 1.0);
    assert_eq!(speed_at(1.55), 0.2);
    assert_eq!(speed_at(2.55), 1.0);
}

/// The CSV and GeoJSON writers carry every waypoint with its speed, and are written atomically.
#[test]
fn paths_round_trip_through_csv_and_geojson() {
    let grid = Grid::new([0.0, 0.0, 1.0, 0.5], 10, 5).unwrap();
    let graph = PlanGraph::new(
        grid,
        vec![0.5, 1.0],
        Landscapes::per_speed(vec![vec![0.9; 50], vec![0.8; 50]]),
        PlanConfig::default(),
    )
    .unwrap();
    let path = Path::from_plan(&graph, &astar(&graph, [0.05, 0.05], [0.95, 0.45]).unwrap());
    let csv = path.to_csv();
    let mut lines = csv.lines();
    assert_eq!(lines.next(), Some("x,y,v,heading,p,cost,time"));
    assert_eq!(lines.count(), path.waypoints.len());
    let geojson: serde_json::Value = serde_json::from_str(&path.to_geojson()).unwrap();
    let feature = &geojson["features"][0];
    assert_eq!(feature["geometry"]["type"], "LineString");
    let coordinates = feature["geometry"]["coordinates"].as_array().unwrap();
    assert_eq!(coordinates.len(), path.waypoints.len());
    let speeds = feature["properties"]["speeds"].as_array().unwrap();
    assert_eq!(speeds.len(), path.waypoints.len());
    assert_eq!(speeds[0].as_f64(), Some(path.waypoints[0].speed));
    let folder = std::env::temp_dir().join(format!("coco-plan-writers-{}", std::process::id()));
    std::fs::create_dir_all(&folder).unwrap();
    path.write_csv(&folder.join("path.csv")).unwrap();
    path.write_geojson(&folder.join("path.geojson")).unwrap();
    assert_eq!(
        std::fs::read_to_string(folder.join("path.csv")).unwrap(),
        csv
    );
    assert_eq!(std::fs::read_dir(&folder).unwrap().count(), 2);
    let missing = path
        .write_csv(&folder.join("no-such-folder/path.csv"))
        .unwrap_err();
    assert!(missing.to_string().contains("does not exist"), "{missing}");
    std::fs::remove_dir_all(folder).unwrap();
}

#[test]
fn a_path_over_a_lon_lat_map_is_written_in_lon_lat() {
    // The planner's metres are the map's transverse Mercator around (8.65, 49.87): the CSV gains
    // lon,lat columns and the GeoJSON's coordinates are longitude and latitude.
    let projection = coco_eval::map::projection::LocalTransverseMercator::new(8.65, 49.87).unwrap();
    let frame = coco_eval::landscape_output::Frame::LonLat(projection);
    let grid = Grid::new([-100.0, -100.0, 100.0, 100.0], 20, 20).unwrap();
    let values = vec![1.0; grid.n_cells()];
    let graph = PlanGraph::new(
        grid,
        vec![1.0],
        Landscapes::per_speed(vec![values]),
        PlanConfig::default(),
    )
    .unwrap();
    let start = projection.forward([8.6495, 49.8695]);
    let goal = projection.forward([8.6505, 49.8705]);
    let path = Path::from_plan(&graph, &astar(&graph, start, goal).unwrap());
    let csv = path.to_csv_in(&frame);
    let mut lines = csv.lines();
    assert_eq!(lines.next(), Some("x,y,v,heading,p,cost,time,lon,lat"));
    for (line, waypoint) in lines.zip(&path.waypoints) {
        let fields: Vec<f64> = line.split(',').map(|f| f.parse().unwrap()).collect();
        let [lon, lat] = projection.inverse([waypoint.x, waypoint.y]);
        assert!((fields[7] - lon).abs() < 1e-8 && (fields[8] - lat).abs() < 1e-8);
    }
    let geojson: serde_json::Value = serde_json::from_str(&path.to_geojson_in(&frame)).unwrap();
    let coordinates = geojson["features"][0]["geometry"]["coordinates"]
        .as_array()
        .unwrap();
    let first = coordinates[0].as_array().unwrap();
    let last = coordinates[coordinates.len() - 1].as_array().unwrap();
    // The cells' centres lie within one 10 m cell of the requested points (1e-4 degrees is 7-11 m).
    assert!((first[0].as_f64().unwrap() - 8.6495).abs() < 2e-4);
    assert!((first[1].as_f64().unwrap() - 49.8695).abs() < 1e-4);
    assert!((last[0].as_f64().unwrap() - 8.6505).abs() < 2e-4);
    assert!((last[1].as_f64().unwrap() - 49.8705).abs() < 1e-4);
}
