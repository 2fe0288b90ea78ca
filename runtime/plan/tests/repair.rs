//! The corner repair against the tracking it plans for: around a non-compliant block whose corner the
//! shortest path hugs, the first plan's nominal track (first-order lag, 0.47 m at 1 m/s) cuts into
//! the block; the repaired plan's nominal track, read on the original landscape, stays compliant, its
//! set-point path never enters a forbidden cell, and where no corner is cut the first plan stands.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use coco_eval::grid::Grid;
use coco_plan::graph::{PlanConfig, N_HEADINGS};
use coco_plan::path::Path;
use coco_plan::repair::{plan_clear_of_cut_corners, RepairOutcome, TrackingCheck};
use coco_plan::simulate::nominal_track;
use coco_plan::tracking::TrackingDynamics;

const TIME_CONSTANT: f64 = 0.47;
const THRESHOLD: f64 = 0.5;

/// A 2 m x 2 m grid of 4 cm cells, compliance 0 inside `block` and 1 elsewhere.
fn field(block: [f64; 4]) -> (Grid, Vec<f64>) {
    let grid = Grid::new([0.0, 0.0, 2.0, 2.0], 50, 50).unwrap();
    let values = grid
        .centres()
        .iter()
        .map(|&[x, y]| {
            let inside = x > block[0] && x < block[2] && y > block[1] && y < block[3];
            if inside {
                0.0
            } else {
                1.0
            }
        })
        .collect();
    (grid, values)
}

fn first_order(_speed: f64) -> Option<TrackingDynamics> {
    Some(TrackingDynamics::FirstOrder {
        time_constant: TIME_CONSTANT,
    })
}

fn config() -> PlanConfig {
    PlanConfig {
        alpha: 2.0,
        beta: 1.0,
        min_compliance: THRESHOLD,
        ..PlanConfig::default()
    }
}

/// The lowest compliance of `path`'s nominal track on `values` (the cell under the drone).
fn lowest_on_track(grid: &Grid, values: &[f64], path: &Path) -> f64 {
    nominal_track(path, &first_order, 0.05)
        .iter()
        .filter_map(|sample| grid.cell_of(sample.position))
        .map(|cell| values[cell])
        .fold(1.0, f64::min)
}

fn plan(
    grid: &Grid,
    values: &[f64],
    max_rounds: usize,
    start: [f64; 2],
    goal: [f64; 2],
) -> (Path, RepairOutcome, usize) {
    let check = TrackingCheck {
        dynamics_of: &first_order,
        time_step: 0.05,
        max_rounds,
        threshold: THRESHOLD,
    };
    let layers = vec![vec![values.to_vec(); N_HEADINGS]];
    let repaired =
        plan_clear_of_cut_corners(grid, &[1.0], layers, &config(), start, goal, &check).unwrap();
    let path = Path::from_plan(&repaired.graph, &repaired.plan);
    (path, repaired.report.outcome, repaired.report.rounds)
}

#[test]
fn the_repaired_track_no_longer_cuts_the_corner_of_the_block() {
    // A block from x = 0.5 to the east edge and from the south edge to y = 1.3; the vertiports sit
    // south-west and north-east of it, so the way round turns at its corner (0.5, 1.3).
    let (grid, values) = field([0.5, -1.0, 3.0, 1.3]);
    let (start, goal) = ([0.2, 0.2], [1.8, 1.8]);

    let (first, outcome, _) = plan(&grid, &values, 1, start, goal);
    assert_eq!(outcome, RepairOutcome::OutOfRounds);
    let cut = lowest_on_track(&grid, &values, &first);
    assert!(
        cut < THRESHOLD,
        "the first plan's track should cut the corner, lowest {cut}"
    );

    let (repaired, outcome, rounds) = plan(&grid, &values, 30, start, goal);
    assert_eq!(outcome, RepairOutcome::Clear, "after {rounds} rounds");
    assert!(rounds > 1);
    assert!(lowest_on_track(&grid, &values, &repaired) >= THRESHOLD);
    // The set points never enter the block, and the repaired path goes round the corner further out.
    for waypoint in &repaired.waypoints {
        let cell = grid.cell_of([waypoint.x, waypoint.y]).unwrap();
        assert!(
            values[cell] >= THRESHOLD,
            "waypoint {waypoint:?} in the block"
        );
    }
    let clearance = |path: &Path| {
        path.waypoints
            .iter()
            .map(|w| (w.x - 0.5).hypot(w.y - 1.3))
            .fold(f64::INFINITY, f64::min)
    };
    assert!(clearance(&repaired) > clearance(&first) + 0.05);
    // Ends where it should.
    let last = repaired.waypoints.last().unwrap();
    assert_eq!(grid.cell_of([last.x, last.y]), grid.cell_of(goal));
}

#[test]
fn a_path_with_no_corner_near_the_block_is_planned_once() {
    let (grid, values) = field([0.8, 0.8, 1.2, 1.2]);
    let (path, outcome, rounds) = plan(&grid, &values, 30, [0.2, 0.2], [1.8, 0.2]);
    assert_eq!((outcome, rounds), (RepairOutcome::Clear, 1));
    assert!(lowest_on_track(&grid, &values, &path) >= THRESHOLD);
}
