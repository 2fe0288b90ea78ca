//! Online validation against the landscape it must agree with: at a grid cell centre and a speed of the
//! set, both the exact per-point evaluation and the interpolation give the landscape's value there; the
//! summary (min, mean, time below) is checked on a track with known values.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use coco_eval::grid::Grid;
use coco_eval::map::{self, MapConfig};
use coco_eval::starmap::{SampleConfig, DEFAULT_MIN_SIGMA};
use coco_plan::landscapes::{speed_landscapes, Constitution, LandscapeSource, DEFAULT_PERCEPTION};
use coco_plan::validate::{read_track, summarise, validate, Evaluation, TrackRow, ValidatedRow};
use std::path::Path;

fn example(name: &str) -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../examples/testbed")
        .join(name)
}

#[test]
fn compliance_at_cell_centres_equals_the_landscape() {
    let constitution = Constitution {
        file_name: "testbed.coco".into(),
        text: std::fs::read_to_string(example("testbed.coco")).unwrap(),
    };
    let (map, map_config) = map::load(&example("testbed.geojson"), &MapConfig::default()).unwrap();
    let grid = Grid::new(map.bbox().unwrap(), 36, 28).unwrap();
    let source = LandscapeSource {
        map: &map,
        map_config: &map_config,
        grid: &grid,
        sample_config: SampleConfig {
            n_samples: 10,
            seed: 3,
        },
        min_sigma: DEFAULT_MIN_SIGMA,
    };
    let speeds = [0.5, 1.0];
    let landscapes =
        speed_landscapes(&constitution, DEFAULT_PERCEPTION, &speeds, None, &source).unwrap();
    // Cells near the yellow gap, a red wall, the green zone and open space, at both speeds.
    let cells: Vec<usize> = [[1.8, 1.4], [1.1, 0.95], [1.2, 2.3], [0.3, 0.3], [1.62, 1.3]]
        .iter()
        .map(|point| grid.cell_of(*point).unwrap())
        .collect();
    let mut rows = Vec::new();
    for (speed_idx, speed) in speeds.iter().enumerate() {
        for cell in &cells {
            let [x, y] = grid.centre(*cell);
            rows.push((
                TrackRow {
                    time: rows.len() as f64 * 0.1,
                    x,
                    y,
                    speed: *speed,
                },
                landscapes.values[speed_idx][*cell],
            ));
        }
    }
    let track: Vec<TrackRow> = rows.iter().map(|(row, _)| *row).collect();
    let exact = Evaluation::Exact {
        constitution: &constitution,
        template: DEFAULT_PERCEPTION,
        query: None,
        source: source.clone(),
    };
    let interpolated = Evaluation::Interpolated {
        grid: &grid,
        speeds: &speeds,
        landscapes: &landscapes.values,
    };
    for evaluation in [exact, interpolated] {
        let report = validate(&track, &evaluation, 0.5).unwrap();
        for (validated, (_, expected)) in report.rows.iter().zip(&rows) {
            assert!(
                (validated.compliance - expected).abs() < 1e-9,
                "{:?}: {} vs landscape {}",
                validated.row,
                validated.compliance,
                expected
            );
        }
    }
    // The values are not all alike, so the comparison means something.
    let values: Vec<f64> = rows.iter().map(|(_, p)| *p).collect();
    assert!(values.iter().any(|p| *p > 0.9) && values.iter().any(|p| *p < 0.1));
}

#[test]
fn summary_counts_the_time_below_the_threshold() {
    let compliances = [1.0, 0.4, 0.3, 0.9, 0.2, 1.0];
    let rows: Vec<ValidatedRow> = compliances
        .iter()
        .enumerate()
        .map(|(idx, p)| ValidatedRow {
            row: TrackRow {
                time: idx as f64 * 0.5,
                x: 0.0,
                y: 0.0,
                speed: 0.2,
            },
            compliance: *p,
        })
        .collect();
    let report = summarise(rows, 0.5);
    assert_eq!(report.min, 0.2);
    assert!((report.mean - 3.8 / 6.0).abs() < 1e-12);
    // Rows 1, 2 and 4 are below 0.5, each until the next row half a second later.
    assert!((report.time_below - 1.5).abs() < 1e-12);
    assert_eq!(report.first_below, Some(0.5));
    assert!(report.to_csv().lines().nth(2).unwrap().ends_with(",1"));
}

#[test]
fn tracks_are_read_from_both_layouts_and_bad_rows_are_named() {
    let planner = "x,y,v,heading,p,cost,time\n0.1,0.2,0.5,0,1,0,0\n0.2,0.2,0.5,0,1,0.2,0.2\n";
    let rows = read_track(planner, "path.csv").unwrap();
    assert_eq!(
        rows[1],
        TrackRow {
            time: 0.2,
            x: 0.2,
            y: 0.2,
            speed: 0.5
        }
    );
    let log = ",timestamp,stateEstimateX,stateEstimateY,velocity\n0,1000000000,1.0,2.0,0.3\n1,1500000000,1.1,2.0,0.4\n";
    let rows = read_track(log, "flight.csv").unwrap();
    assert_eq!(
        rows[1],
        TrackRow {
            time: 0.5,
            x: 1.1,
            y: 2.0,
            speed: 0.4
        }
    );
    let error = read_track("time,x,y,v\n0,0,0,0\n0.1,0,nan,0\n", "t.csv").unwrap_err();
    assert_eq!(
        error.to_string(),
        "t.csv:3: `y` is not a finite number: `nan`"
    );
    let error = read_track("time,x,v\n0,0,0\n", "t.csv").unwrap_err();
    assert!(
        error
            .to_string()
            .starts_with("t.csv:1: the track has no `y` column"),
        "{error}"
    );
    let error = read_track("time,x,y,v\n1,0,0,0\n0.5,0,0,0\n", "t.csv").unwrap_err();
    assert_eq!(error.to_string(), "t.csv:3: time 0.5 goes back from 1");
}
