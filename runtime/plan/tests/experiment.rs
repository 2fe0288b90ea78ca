//! The flight experiment end to end on synthetic flight logs written here (known errors, known answers),
//! the crash test's shapes, the log reader's frame, and the real testbed's logs when they are present.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use coco_eval::map::{Feature, Map, Part};
use coco_plan::experiment::{run, ExperimentConfig};
use coco_plan::flight_log::{read_folder, read_log, LogFilter};
use coco_plan::simulate::Obstacles;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

fn testbed() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/testbed")
}

fn temporary_folder(name: &str) -> PathBuf {
    let folder = std::env::temp_dir().join(format!("coco-plan-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&folder);
    std::fs::create_dir_all(&folder).unwrap();
    folder
}

const HEADER: &str = "timestamp,posCtltargetX,posCtltargetY,posCtltargetZ,posCtltargetVX,posCtltargetVY,stateEstimateZ,errorX,errorY";

/// A log of a flight east at `speed`: `n` cruising rows at 10 Hz with the error `[along, cross(k)]`,
/// after two rows on the ground that the reader must skip.
fn log_text(speed: f64, along: f64, cross: impl Fn(usize) -> f64, n: usize) -> String {
    let mut text = format!("{HEADER}\n");
    for k in 0..2 {
        text.push_str(&format!("{},0,0,0.0,0,0,0.0,0,0\n", k * 100_000_000));
    }
    for k in 0..n {
        // Heading east: errorX is the along-track part, errorY the cross-track part (to the left).
        text.push_str(&format!(
            "{},{},1.0,0.35,{speed},0,0.35,{along},{}\n",
            (k + 2) * 100_000_000,
            k as f64 * speed * 0.1,
            cross(k)
        ));
    }
    text
}

fn write_logs(folder: &Path, cross: impl Fn(f64, usize) -> f64) {
    for (speed, along) in [(0.2, 0.09), (0.5, 0.22), (1.0, 0.45)] {
        for planner in ["promis", "coco-fixed"] {
            let sub = folder.join(format!("{planner}-{speed:.1}"));
            std::fs::create_dir_all(&sub).unwrap();
            for flight in 0..2 {
                let text = log_text(speed, along, |k| cross(speed, k + flight), 60);
                std::fs::write(sub.join(format!("{flight}.csv")), text).unwrap();
            }
        }
    }
}

fn config(logs: &Path, output: &Path) -> ExperimentConfig {
    let text = std::fs::read_to_string(testbed().join("experiment.toml")).unwrap();
    let mut config = ExperimentConfig::from_toml(&text, "experiment.toml").unwrap();
    config.resolve(&testbed());
    config.logs = logs.to_path_buf();
    config.output = output.to_path_buf();
    config.grid = [72, 56];
    config.samples = 8;
    config.flights = 4;
    config
}

#[test]
fn the_log_reader_turns_errors_into_the_heading_frame() {
    // Heading north (VY > 0): an error of +0.1 in y is along-track, +0.05 in x is to the right (-cross).
    let text = format!("{HEADER}\n0,0,0,0.35,0,0.5,0.35,0.05,0.1\n100000000,0,0.05,0.35,0,0.5,0.35,0.05,0.1\n200000000,0,0.1,0.35,0,0.1,0.35,0.05,0.1\n");
    let sequences = read_log(&text, "north.csv", 0.5, &LogFilter::default()).unwrap();
    // The third row is slower than half the commanded speed: not cruising.
    assert_eq!(sequences.len(), 1);
    let errors = &sequences[0].errors;
    assert_eq!(errors.len(), 2);
    assert!((errors[0][0] - 0.1).abs() < 1e-12 && (errors[0][1] + 0.05).abs() < 1e-12);
    assert!((sequences[0].time_step - 0.1).abs() < 1e-9);
    let bad = read_log(
        &format!("{HEADER}\n0,0,0,x,0,0,0,0,0\n"),
        "bad.csv",
        0.5,
        &LogFilter::default(),
    )
    .unwrap_err();
    assert_eq!(
        bad.to_string(),
        "bad.csv:2: `posCtltargetZ` is not a number: `x`"
    );
}

#[test]
fn footprints_touch_polygons_at_the_radius() {
    let square = |tag: &str| Feature {
        tag: tag.into(),
        parts: vec![Part::Polygon(vec![vec![
            [0.0, 0.0],
            [1.0, 0.0],
            [1.0, 1.0],
            [0.0, 1.0],
        ]])],
        properties: BTreeMap::new(),
    };
    let map = Map {
        features: vec![square("yellow"), {
            let mut red = square("red");
            red.parts = vec![Part::Polygon(vec![vec![
                [2.0, 0.0],
                [3.0, 0.0],
                [3.0, 1.0],
                [2.0, 1.0],
            ]])];
            red
        }],
        frame_note: String::new(),
    };
    let obstacles = Obstacles::from_map(&map, &["yellow".into()], &["red".into()]);
    assert_eq!(obstacles.len(), 2);
    // Yellow: the disc touches within its radius of the boundary, and inside.
    assert_eq!(obstacles.hit([1.05, 0.5], 0.06), Some("yellow"));
    assert_eq!(obstacles.hit([1.07, 0.5], 0.06), None);
    assert_eq!(obstacles.hit([0.5, 0.5], 0.06), Some("yellow"));
    assert_eq!(obstacles.hit([1.04, 1.04], 0.06), Some("yellow"));
    assert_eq!(obstacles.hit([1.05, 1.05], 0.06), None);
    // Red: only the centre entering counts.
    assert_eq!(obstacles.hit([1.97, 0.5], 0.06), None);
    assert_eq!(obstacles.hit([2.01, 0.5], 0.06), Some("red"));
}

#[test]
fn the_experiment_runs_end_to_end_on_synthetic_logs() {
    let logs = temporary_folder("logs-calm");
    write_logs(&logs, |_, _| 0.0);
    let output = temporary_folder("out-calm");
    let report = run(&config(&logs, &output), None, &mut |_| {}).unwrap();
    // Three speeds for each planner, and the dynamic mode.
    assert_eq!(report.rows.len(), 7);
    // Without cross-track errors the straight baseline through the gap (0.15 m from the yellow
    // obstacles, footprint 0.06 m) never touches them.
    for row in report.rows.iter().filter(|row| row.planner == "baseline") {
        assert_eq!(row.crashes, 0, "{row:?}");
        assert!((row.route_y.unwrap() - 1.4).abs() < 0.05, "{row:?}");
        assert!(row.picture.is_file());
    }
    assert!(output.join("table.txt").is_file() && output.join("table.csv").is_file());
    assert!(report.table().contains("baseline"));
    assert_eq!(
        report.n_recorded_errors,
        vec![(0.2, 240), (0.5, 240), (1.0, 240)]
    );
    for folder in [logs, output] {
        std::fs::remove_dir_all(folder).unwrap();
    }

    // A steady 0.12 m cross-track error at 1 m/s pushes the footprint into a yellow obstacle in the
    // gap on every flight; at the slower speeds the errors stay zero.
    let logs = temporary_folder("logs-drift");
    write_logs(&logs, |speed, _| if speed > 0.9 { 0.12 } else { 0.0 });
    let output = temporary_folder("out-drift");
    let config = config(&logs, &output);
    let report = run(&config, None, &mut |_| {}).unwrap();
    let row = |planner: &str, speed: f64| {
        report
            .rows
            .iter()
            .find(|row| row.planner == planner && row.speed == Some(speed))
            .unwrap()
            .clone()
    };
    assert_eq!(row("baseline", 1.0).crashes, 4);
    assert_eq!(row("baseline", 1.0).crashes_by_tag.get("yellow"), Some(&4));
    assert_eq!(row("baseline", 0.2).crashes, 0);
    // CoCo knows the drift from the same logs: at 1 m/s it leaves the gap.
    assert!(
        (row("coco", 1.0).route_y.unwrap() - 1.4).abs() > 0.3,
        "{:?}",
        row("coco", 1.0)
    );
    // Seeded: the same config gives the same table.
    let again = run(&config, None, &mut |_| {}).unwrap();
    assert_eq!(again.table(), report.table());
    for folder in [logs, output] {
        std::fs::remove_dir_all(folder).unwrap();
    }
}

#[test]
fn the_experiment_runs_on_the_real_testbed_logs_when_present() {
    let real =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/data/coco-testbed/flights");
    if !real.is_dir() {
        eprintln!("skipped: no real flight logs at {}", real.display());
        return;
    }
    let library = read_folder(&real, &LogFilter::default()).unwrap();
    let speeds: Vec<f64> = library.speeds.iter().map(|errors| errors.speed).collect();
    assert_eq!(speeds, vec![0.2, 0.5, 1.0]);
    // The README's figures: the lag grows with the speed (about 0.09, 0.19 to 0.24, 0.45 m).
    let median_along: Vec<f64> = library
        .speeds
        .iter()
        .map(|errors| {
            let mut along: Vec<f64> = errors.all_errors().iter().map(|e| e[0]).collect();
            along.sort_by(f64::total_cmp);
            along[along.len() / 2]
        })
        .collect();
    assert!(
        median_along[0] < median_along[1] && median_along[1] < median_along[2],
        "{median_along:?}"
    );
    assert!((0.05..0.15).contains(&median_along[0]) && (0.3..0.6).contains(&median_along[2]));
    let output = temporary_folder("out-real");
    let mut config = config(&real, &output);
    config.flights = 15;
    let report = run(&config, Some(library), &mut |_| {}).unwrap();
    eprintln!("{}", report.table());
    assert_eq!(report.rows.len(), 7);
    assert!(report.rows.iter().all(|row| row.crashes <= row.flights));
    std::fs::remove_dir_all(output).unwrap();
}

#[test]
fn on_the_real_map_and_flights_coco_avoids_the_crashes_of_the_baseline() {
    let shared = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/data/coco-testbed");
    if !shared.join("flights").is_dir() {
        eprintln!("skipped: no real testbed data at {}", shared.display());
        return;
    }
    // examples/testbed/experiment-real.toml as it is, with the recorded errors as the calibration (the
    // learned flow takes a minute to train; the README's table uses it).
    let text = std::fs::read_to_string(testbed().join("experiment-real.toml")).unwrap();
    let mut config = ExperimentConfig::from_toml(&text, "experiment-real.toml").unwrap();
    config.resolve(&testbed());
    config.output = temporary_folder("out-real-map");
    let report = run(&config, None, &mut |_| {}).unwrap();
    eprintln!("{}", report.table());
    let crashes = |planner: &str, speed: Option<f64>| {
        report
            .rows
            .iter()
            .find(|row| row.planner == planner && row.speed == speed)
            .map(|row| row.crashes)
            .unwrap()
    };
    let fixed = |planner: &str| -> usize {
        [0.2, 0.5, 1.0]
            .iter()
            .map(|&speed| crashes(planner, Some(speed)))
            .sum()
    };
    // The baseline takes the middle gap and crashes at speed, as the real promis flights did; CoCo
    // takes the routes round (the real coco-fixed flights) and keeps clear of the blocks it cuts.
    assert_eq!(crashes("baseline", Some(1.0)), 15);
    assert!(fixed("baseline") >= 30, "{}", report.table());
    assert!(fixed("coco") <= 1, "{}", report.table());
    assert!(crashes("coco", None) <= 2, "{}", report.table());
    // The simulated drone follows the second-order controller fitted on the real flights.
    assert!(
        report
            .tracking
            .iter()
            .all(|(_, t)| t.starts_with("second-order")),
        "{:?}",
        report.tracking
    );
    std::fs::remove_dir_all(&config.output).unwrap();
}

/// The set-point path of a real flight log (airborne rows; times from the first of them), shifted from
/// the flights' frame into the box map's, and the real drone's positions likewise.
fn real_flight(file: &Path, speed: f64) -> (coco_plan::path::Path, Vec<[f64; 2]>) {
    let mut reader = csv::Reader::from_path(file).unwrap();
    let headers = reader.headers().unwrap().clone();
    let column = |name: &str| headers.iter().position(|h| h == name).unwrap();
    let [t, tx, ty, ex, ey, ez] = [
        "timestamp",
        "posCtltargetX",
        "posCtltargetY",
        "stateEstimateX",
        "stateEstimateY",
        "stateEstimateZ",
    ]
    .map(column);
    let (mut waypoints, mut estimates) = (Vec::new(), Vec::new());
    let mut first_time = None;
    for record in reader.records() {
        let record = record.unwrap();
        let value = |idx: usize| record[idx].parse::<f64>().unwrap();
        if value(ez) < 0.25 {
            continue;
        }
        let time = value(t) * 1e-9;
        let start = *first_time.get_or_insert(time);
        waypoints.push(coco_plan::path::Waypoint {
            x: value(tx) + 1.835,
            y: value(ty) + 1.47,
            speed,
            heading: 0.0,
            compliance: 1.0,
            cumulative_cost: 0.0,
            time: time - start,
        });
        estimates.push([value(ex) + 1.835, value(ey) + 1.47]);
    }
    (
        coco_plan::path::Path {
            waypoints,
            cost: 0.0,
        },
        estimates,
    )
}

#[test]
fn the_simulation_flown_on_the_real_set_points_crashes_where_the_real_flights_did() {
    let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/data/coco-testbed");
    if !data.is_dir() {
        eprintln!("skipped: no real testbed data at {}", data.display());
        return;
    }
    let (map, _) = coco_eval::map::load(
        &data.join("bounding_boxes.csv"),
        &coco_eval::map::MapConfig::from_file(&testbed().join("boxes.toml")).unwrap(),
    )
    .unwrap();
    let obstacles = Obstacles::from_map(&map, &["yellow".to_string()], &["red".to_string()]);
    let library = read_folder(
        &data.join("flights"),
        &LogFilter {
            max_error: 0.8,
            ..LogFilter::default()
        },
    )
    .unwrap();
    let simulation = coco_plan::simulate::SimulationConfig {
        radius: 0.06,
        time_step: 0.1,
    };
    let mut table = BTreeMap::new();
    for folder in [
        "promis-1.0",
        "coco-fixed-1.0",
        "promis-0.5",
        "coco-fixed-0.5",
    ] {
        let speed: f64 = folder.rsplit('-').next().unwrap().parse().unwrap();
        let mut files: Vec<_> = std::fs::read_dir(data.join("flights").join(folder))
            .unwrap()
            .map(|entry| entry.unwrap().path())
            .collect();
        files.sort();
        let (mut real_hits, mut simulated_crashes, mut simulated) = (0, 0, 0);
        for (idx, file) in files.iter().enumerate() {
            let (path, estimates) = real_flight(file, speed);
            if path.waypoints.len() < 2 {
                continue;
            }
            // The real drone: its centre over red or its footprint on yellow at any recorded position.
            real_hits += usize::from(
                estimates
                    .iter()
                    .any(|point| obstacles.hit(*point, 0.06).is_some()),
            );
            let outcomes = coco_plan::simulate::fly_many(
                &path,
                &library,
                &obstacles,
                &simulation,
                5,
                idx as u64,
            )
            .unwrap();
            simulated += outcomes.len();
            simulated_crashes += outcomes.iter().filter(|o| o.crash.is_some()).count();
        }
        let real_share = real_hits as f64 / files.len() as f64;
        let simulated_share = simulated_crashes as f64 / simulated as f64;
        eprintln!(
            "{folder}: real {real_hits}/{} ({real_share:.2}), simulated {simulated_crashes}/{simulated} ({simulated_share:.2})",
            files.len()
        );
        table.insert(folder, (real_share, simulated_share));
    }
    // The real baseline at 1 m/s hit something on most flights, CoCo's real flights never did; the
    // simulation flown on the same set points must rank them the same way.
    let (promis_real, promis_simulated) = table["promis-1.0"];
    let (coco_real, coco_simulated) = table["coco-fixed-1.0"];
    assert!(promis_real > 0.5 && coco_real == 0.0, "{table:?}");
    assert!(promis_simulated > coco_simulated, "{table:?}");
}
