//! Flight logs: the testbed layout reads, mappings map, and every kind of bad input is an error that
//! points at its place (or a counted skip when asked). The real testbed flights load and train when
//! `../shared/data/coco-testbed` exists beside the workspace.
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::cloned_ref_to_slice_refs,
    clippy::approx_constant,
    clippy::needless_range_loop
)]

use coco_doubt::flow::FlowShape;
use coco_doubt::logs::{read_logs, speed_from_folder_name, LogMapping, LogOptions};
use coco_doubt::model::ModelKind;
use coco_doubt::schema::DoubtSchema;
use coco_doubt::simulate::{write_flight, ErrorShape, FlightConfig};
use coco_doubt::train::{train, TrainConfig};
use std::path::{Path, PathBuf};

const TESTBED: &str = "doubt_feature(controller, {tuning_0, tuning_1, tuning_2}).\n\
    doubt_feature(velocity, [0, 1]).\ndoubt_feature(heading, [-3.14, 3.14]).\n";

fn temp_folder(name: &str) -> PathBuf {
    let folder =
        std::env::temp_dir().join(format!("coco-doubt-logs-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&folder);
    std::fs::create_dir_all(&folder).unwrap();
    folder
}

fn mapping(text: &str) -> LogMapping {
    LogMapping::parse_toml(Path::new("map.toml"), text).unwrap()
}

fn error_of(result: Result<coco_doubt::logs::LogDataset, coco_doubt::DoubtError>) -> String {
    result.expect_err("expected an error").to_string()
}

#[test]
fn simulated_logs_read_with_a_mapping() {
    let folder = temp_folder("read");
    let flight = folder.join("promis-0.5").join("0.csv");
    write_flight(
        &flight,
        &FlightConfig::new(0.5, 20.0, ErrorShape::TESTBED_LIKE, 1),
    )
    .unwrap();
    write_flight(
        &folder.join("other").join("1.csv"),
        &FlightConfig::new(1.0, 10.0, ErrorShape::TESTBED_LIKE, 2),
    )
    .unwrap();
    let schema = DoubtSchema::from_program_text(TESTBED).unwrap();
    let map = mapping(
        "[features]\ncontroller = \"tuning_0\"\n[folders.other]\nvelocity = 1.0\ncontroller = \"tuning_2\"\n",
    );
    let dataset = read_logs(&[folder.clone()], &schema, &map, LogOptions::default()).unwrap();
    assert_eq!(dataset.len(), 300);
    assert_eq!(dataset.files.len(), 2);
    // Folders are read in sorted order: other/ (constant 1.0, tuning_2) before promis-0.5/.
    assert_eq!(&dataset.context_of(0)[..4], &[0.0, 0.0, 1.0, 1.0]);
    assert_eq!(&dataset.context_of(100)[..4], &[1.0, 0.0, 0.0, 0.0]);
    assert_eq!(dataset.speeds[100], 0.5);
    // The heading of a row is atan2 of the target velocity (the figure-eight starts heading north-east).
    let heading = dataset.context_of(100)[4] * 3.14_f64.min(std::f64::consts::PI);
    assert!(
        (heading - std::f64::consts::FRAC_PI_4).abs() < 0.05,
        "heading {heading}"
    );
    std::fs::remove_dir_all(&folder).unwrap();
}

#[test]
fn bad_logs_are_errors_with_their_place() {
    let folder = temp_folder("bad");
    let schema = DoubtSchema::from_program_text(TESTBED).unwrap();
    let good_map = mapping("[features]\ncontroller = \"tuning_0\"\n");
    let flight = folder.join("promis-0.2").join("0.csv");
    write_flight(
        &flight,
        &FlightConfig::new(0.2, 1.0, ErrorShape::TESTBED_LIKE, 1),
    )
    .unwrap();
    let text = std::fs::read_to_string(&flight).unwrap();
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();

    // A feature nothing maps.
    let message = error_of(read_logs(
        &[folder.clone()],
        &schema,
        &LogMapping::default(),
        LogOptions::default(),
    ));
    assert!(
        message.contains("`controller`") && message.contains("0.csv"),
        "{message}"
    );
    // A category the program does not declare.
    let message = error_of(read_logs(
        &[folder.clone()],
        &schema,
        &mapping("[features]\ncontroller = \"fast\"\n"),
        LogOptions::default(),
    ));
    assert!(
        message.contains("fast") && message.contains("0.csv:2"),
        "{message}"
    );

    // A non-number and a NaN: file:line, or skipped and counted.
    lines[3] = lines[3]
        .replacen(",0.35,", ",abc,", 1)
        .replace(&lines[3].split(',').nth(21).unwrap().to_string(), "oops");
    lines[5] = {
        let mut fields: Vec<String> = lines[5].split(',').map(str::to_string).collect();
        fields[22] = "nan".to_string();
        fields.join(",")
    };
    std::fs::write(&flight, lines.join("\n") + "\n").unwrap();
    let message = error_of(read_logs(
        &[folder.clone()],
        &schema,
        &good_map,
        LogOptions::default(),
    ));
    assert!(
        message.contains("0.csv:4") && message.contains("errorX"),
        "{message}"
    );
    let dataset = read_logs(
        &[folder.clone()],
        &schema,
        &good_map,
        LogOptions {
            skip_bad_rows: true,
            ..LogOptions::default()
        },
    )
    .unwrap();
    assert_eq!(dataset.skipped_rows, 2);
    assert_eq!(dataset.len(), 8);

    // A missing column is an error at the header line.
    std::fs::write(&flight, "timestamp,errorX\n1,0.1\n").unwrap();
    let message = error_of(read_logs(
        &[folder.clone()],
        &schema,
        &good_map,
        LogOptions::default(),
    ));
    assert!(
        message.contains("0.csv:1") && message.contains("posCtltargetX"),
        "{message}"
    );

    // A folder name without a speed.
    let stray = folder.join("nospeed").join("0.csv");
    write_flight(
        &stray,
        &FlightConfig::new(0.2, 1.0, ErrorShape::TESTBED_LIKE, 1),
    )
    .unwrap();
    let message = error_of(read_logs(
        &[stray.clone()],
        &schema,
        &good_map,
        LogOptions::default(),
    ));
    assert!(
        message.contains("nospeed") && message.contains("velocity"),
        "{message}"
    );
    // A commanded speed outside the declared range.
    let fast = folder.join("run-3.0").join("0.csv");
    write_flight(
        &fast,
        &FlightConfig::new(3.0, 1.0, ErrorShape::TESTBED_LIKE, 1),
    )
    .unwrap();
    let message = error_of(read_logs(
        &[fast],
        &schema,
        &good_map,
        LogOptions::default(),
    ));
    assert!(
        message.contains("outside") && message.contains("[0, 1]"),
        "{message}"
    );

    // Bad mapping files.
    for (text, needle) in [
        ("[feature]\nx = 1\n", "unknown key `feature`"),
        ("[features]\nvelocity = { col = \"v\" }\n", "column"),
        ("[features\n", "map.toml"),
    ] {
        let message = LogMapping::parse_toml(Path::new("map.toml"), text)
            .unwrap_err()
            .to_string();
        assert!(message.contains(needle), "{text}: {message}");
    }
    assert_eq!(speed_from_folder_name("coco-fixed-0.5"), Some(0.5));
    assert_eq!(speed_from_folder_name("promis"), None);
    std::fs::remove_dir_all(&folder).unwrap();
}

/// `<workspace root>/../shared/data/coco-testbed/flights`, when it exists.
fn testbed_flights() -> Option<PathBuf> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let flights = root.join("../shared/data/coco-testbed/flights");
    flights.is_dir().then_some(flights)
}

#[test]
fn real_testbed_flights_load_and_train() {
    let Some(flights) = testbed_flights() else {
        println!(
            "skipped: ../shared/data/coco-testbed/flights does not exist beside the workspace"
        );
        return;
    };
    let schema = DoubtSchema::from_program_text(TESTBED).unwrap();
    let map = mapping("[features]\ncontroller = \"tuning_0\"\n");
    let dataset = read_logs(&[flights.clone()], &schema, &map, LogOptions::default()).unwrap();
    assert_eq!(dataset.files.len(), 84);
    // About 12,000 rows, of which the take-offs, hovers and landings (set point slower than half the
    // commanded speed) are left out.
    assert!(dataset.len() > 7_000, "{} rows", dataset.len());
    assert!(
        dataset.standing_rows > 3_000,
        "{} standing rows",
        dataset.standing_rows
    );
    // The error grows with the commanded speed. (The README's 0.09 / 0.19 / 0.39 m count the standing
    // rows too; cruising, the drone trails its set point by about 0.47 m at 1 m/s.)
    let median = |speed: f64| {
        let mut norms: Vec<f64> = (0..dataset.len())
            .filter(|row| (dataset.speeds[*row] - speed).abs() < 1e-9)
            .map(|row| dataset.errors[row][0].hypot(dataset.errors[row][1]))
            .collect();
        norms.sort_by(f64::total_cmp);
        norms[norms.len() / 2]
    };
    let (slow, medium, fast) = (median(0.2), median(0.5), median(1.0));
    assert!(
        slow < medium && medium < fast,
        "medians {slow} {medium} {fast}"
    );
    assert!((fast - 0.47).abs() < 0.06, "median at 1.0 m/s: {fast}");
    // A collision's aftermath (errors up to 2.8 m in the promis-1.0 logs) is cut by the error bound.
    let bounded = read_logs(
        &[flights.clone()],
        &schema,
        &map,
        LogOptions {
            max_error: Some(0.8),
            ..LogOptions::default()
        },
    )
    .unwrap();
    assert!(bounded.lost_rows > 0 && bounded.len() < dataset.len());
    assert!(bounded
        .errors
        .iter()
        .all(|error| error[0].hypot(error[1]) <= 0.8));
    let config = TrainConfig {
        kind: ModelKind::Flow,
        shape: FlowShape {
            n_layers: 2,
            hidden: 16,
            n_blocks: 1,
        },
        max_epochs: 2,
        ..TrainConfig::default()
    };
    let trained = train(&dataset, &config, &mut |_| {}).unwrap();
    let summary = trained.header.training.unwrap();
    assert_eq!(summary.epochs_run, 2);
    assert!(summary
        .validation_log_likelihood
        .iter()
        .all(|value| value.is_finite()));
    assert!(summary.n_validation > 0 && summary.n_train > summary.n_validation);
}
