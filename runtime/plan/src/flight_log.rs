//! Tracking errors from recorded flights, per commanded speed, in the frame of the commanded heading.
//!
//! A log is a CSV in the testbed layout (shared/data/coco-testbed/README.md): per row the set point
//! `posCtltarget{X,Y,Z,VX,VY}`, the estimate `stateEstimate{Z}`, and `error{X,Y}` = target - estimate.
//! A row counts as cruising when the drone is airborne (target and estimated height at least
//! `min_height`) and the target moves at at least half the commanded speed; its error is turned into the
//! commanded heading's frame: `along` (positive when the drone trails behind the target) and `cross`
//! (positive to the left of the heading). Consecutive cruising rows of one flight form one
//! [`ErrorSequence`], kept with the time step between them. A folder of logs is read as the testbed's
//! `flights/`: one sub-folder per planner and speed named `<anything>-<speed>` (`promis-1.0`,
//! `coco-fixed-0.2`), every `*.csv` in it; the errors of all folders with the same speed are pooled (the
//! controller is the same, only the planner differs). Folders and files are read in sorted order.
//! Where a log also has the world-frame set points and estimates (`posCtltarget{X,Y}`,
//! `stateEstimate{X,Y,VX,VY}`), each sequence keeps them, and the folder reader fits the second-order
//! tracking model of each speed on them (`tracking::fit_second_order`) and its residuals per sequence.

use crate::error::PlanError;
use crate::tracking::{fit_second_order, residuals, RecordedStretch, TrackingDynamics};
use std::collections::BTreeMap;
use std::path::Path;

/// One cruising stretch of one flight.
#[derive(Clone, Debug, PartialEq)]
pub struct ErrorSequence {
    /// `[along, cross]` per row, metres.
    pub errors: Vec<[f64; 2]>,
    /// Seconds between the rows.
    pub time_step: f64,
    /// The same rows' set points, velocities and positions in the world frame, when the log has the
    /// columns (`posCtltarget{X,Y}`, `stateEstimate{X,Y,VX,VY}`): what the tracking model is fitted on.
    pub recorded: Option<RecordedStretch>,
    /// What the fitted tracking model leaves unexplained on these rows (`tracking::residuals`), set
    /// when the library fits one; the simulation replays these instead of `errors` minus the mean lag.
    pub residuals: Option<Vec<[f64; 2]>>,
}

/// All sequences recorded at one commanded speed.
#[derive(Clone, Debug, PartialEq)]
pub struct SpeedErrors {
    pub speed: f64,
    pub sequences: Vec<ErrorSequence>,
    /// The second-order tracking model fitted on the recorded stretches (`tracking::fit_second_order`),
    /// when the logs have the columns.
    pub fitted: Option<TrackingDynamics>,
}

impl SpeedErrors {
    /// Every error of every sequence, in order.
    pub fn all_errors(&self) -> Vec<[f64; 2]> {
        self.sequences
            .iter()
            .flat_map(|sequence| sequence.errors.iter().copied())
            .collect()
    }

    /// The mean along-track error: the controller's mean lag behind its set point (None without errors).
    pub fn mean_along(&self) -> Option<f64> {
        let n = self.n_errors();
        (n > 0).then(|| {
            self.sequences
                .iter()
                .flat_map(|sequence| sequence.errors.iter())
                .map(|error| error[0])
                .sum::<f64>()
                / n as f64
        })
    }

    /// The time constant of first-order tracking with that lag: the mean lag (at least 0) divided by
    /// the speed, in seconds (None without errors or speed).
    pub fn time_constant(&self) -> Option<f64> {
        let lag = self.mean_along()?;
        (self.speed > 0.0).then(|| lag.max(0.0) / self.speed)
    }

    /// The tracking dynamics at this speed: the fitted second-order model, else first-order tracking
    /// with the mean lag's time constant.
    pub fn dynamics(&self) -> Option<TrackingDynamics> {
        self.fitted.or_else(|| {
            self.time_constant()
                .map(|time_constant| TrackingDynamics::FirstOrder { time_constant })
        })
    }

    /// The recorded stretches of every sequence that has them.
    pub fn recorded(&self) -> Vec<RecordedStretch> {
        self.sequences
            .iter()
            .filter_map(|sequence| sequence.recorded.clone())
            .collect()
    }

    pub fn n_errors(&self) -> usize {
        self.sequences
            .iter()
            .map(|sequence| sequence.errors.len())
            .sum()
    }
}

/// The recorded errors by speed (sorted by speed).
#[derive(Clone, Debug, PartialEq, Default)]
pub struct ErrorLibrary {
    pub speeds: Vec<SpeedErrors>,
}

impl ErrorLibrary {
    /// The errors recorded at the speed nearest to `speed` (within 1 mm/s), if any.
    pub fn at_speed(&self, speed: f64) -> Option<&SpeedErrors> {
        self.speeds
            .iter()
            .find(|errors| (errors.speed - speed).abs() < 1e-3)
    }
}

/// Heights below this (metres) count as not airborne.
pub const DEFAULT_MIN_HEIGHT: f64 = 0.25;

/// Which rows of a log are tracking errors.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LogFilter {
    /// Rows below this height (target or estimate) are on the ground.
    pub min_height: f64,
    /// A log ends at its first cruising error longer than this (metres): the drone lost its track, e.g.
    /// after a collision, and nothing it records afterwards is a tracking error.
    pub max_error: f64,
}

impl Default for LogFilter {
    fn default() -> LogFilter {
        LogFilter {
            min_height: DEFAULT_MIN_HEIGHT,
            max_error: f64::INFINITY,
        }
    }
}

/// The cruising error sequences of one log.
pub fn read_log(
    text: &str,
    file_name: &str,
    commanded_speed: f64,
    filter: &LogFilter,
) -> Result<Vec<ErrorSequence>, PlanError> {
    let min_height = filter.min_height;
    let mut reader = csv::ReaderBuilder::new().from_reader(text.as_bytes());
    let headers = reader
        .headers()
        .map_err(|error| PlanError::Input(format!("{file_name}: {error}")))?
        .clone();
    let names = [
        "timestamp",
        "posCtltargetZ",
        "stateEstimateZ",
        "posCtltargetVX",
        "posCtltargetVY",
        "errorX",
        "errorY",
    ];
    let mut columns = [0usize; 7];
    for (slot, name) in columns.iter_mut().zip(names) {
        *slot = headers
            .iter()
            .position(|header| header.trim() == name)
            .ok_or_else(|| {
                PlanError::Input(format!(
                    "{file_name}:1: the flight log has no `{name}` column"
                ))
            })?;
    }
    // The world-frame columns the tracking model is fitted on, when the log has all of them.
    let world_names = [
        "posCtltargetX",
        "posCtltargetY",
        "stateEstimateX",
        "stateEstimateY",
        "stateEstimateVX",
        "stateEstimateVY",
    ];
    let world_columns: Option<Vec<usize>> = world_names
        .iter()
        .map(|name| headers.iter().position(|header| header.trim() == *name))
        .collect();
    let mut sequences = Vec::new();
    let mut current: Vec<[f64; 2]> = Vec::new();
    let mut times: Vec<f64> = Vec::new();
    // Per row: set point, set velocity, position, velocity (world frame).
    let mut world: Vec<[[f64; 2]; 4]> = Vec::new();
    let mut finish = |current: &mut Vec<[f64; 2]>,
                      times: &mut Vec<f64>,
                      world: &mut Vec<[[f64; 2]; 4]>| {
        if current.len() >= 2 {
            let span = times.last().copied().unwrap_or(0.0) - times.first().copied().unwrap_or(0.0);
            let time_step = span / (times.len() - 1) as f64;
            if time_step > 0.0 && time_step.is_finite() {
                let recorded = (world.len() == current.len()).then(|| RecordedStretch {
                    time_step,
                    set_points: world.iter().map(|row| row[0]).collect(),
                    set_velocities: world.iter().map(|row| row[1]).collect(),
                    positions: world.iter().map(|row| row[2]).collect(),
                    velocities: world.iter().map(|row| row[3]).collect(),
                });
                sequences.push(ErrorSequence {
                    errors: std::mem::take(current),
                    time_step,
                    recorded,
                    residuals: None,
                });
            }
        }
        current.clear();
        times.clear();
        world.clear();
    };
    for (record_idx, record) in reader.records().enumerate() {
        let line = record_idx + 2;
        let record =
            record.map_err(|error| PlanError::Input(format!("{file_name}:{line}: {error}")))?;
        let mut values = [0.0f64; 7];
        for ((value, &column), name) in values.iter_mut().zip(&columns).zip(names) {
            let field = record.get(column).unwrap_or("").trim();
            *value = field.parse::<f64>().map_err(|_| {
                PlanError::Input(format!(
                    "{file_name}:{line}: `{name}` is not a number: `{field}`"
                ))
            })?;
        }
        let [timestamp, target_z, estimate_z, vx, vy, error_x, error_y] = values;
        let target_speed = vx.hypot(vy);
        let cruising = target_z >= min_height
            && estimate_z >= min_height
            && target_speed >= 0.5 * commanded_speed
            && error_x.is_finite()
            && error_y.is_finite();
        if !cruising {
            finish(&mut current, &mut times, &mut world);
            continue;
        }
        if error_x.hypot(error_y) > filter.max_error {
            break;
        }
        let (ux, uy) = (vx / target_speed, vy / target_speed);
        current.push([error_x * ux + error_y * uy, -error_x * uy + error_y * ux]);
        times.push(timestamp * 1e-9);
        if let Some(columns) = &world_columns {
            let value = |idx: usize| {
                record
                    .get(columns[idx])
                    .and_then(|field| field.trim().parse::<f64>().ok())
                    .filter(|value| value.is_finite())
            };
            match (value(0), value(1), value(2), value(3), value(4), value(5)) {
                (Some(sx), Some(sy), Some(px), Some(py), Some(pvx), Some(pvy)) => {
                    world.push([[sx, sy], [vx, vy], [px, py], [pvx, pvy]])
                }
                // A row without them: this stretch is not used for the fit.
                _ => world.clear(),
            }
        }
    }
    finish(&mut current, &mut times, &mut world);
    Ok(sequences)
}

/// The speed in a folder name `<anything>-<speed>`.
fn folder_speed(name: &str) -> Option<f64> {
    let (_, speed) = name.rsplit_once('-')?;
    speed.parse::<f64>().ok().filter(|speed| *speed > 0.0)
}

/// Reads every `<name>-<speed>/*.csv` under `folder`, pooled by speed.
pub fn read_folder(folder: &Path, filter: &LogFilter) -> Result<ErrorLibrary, PlanError> {
    let list = |path: &Path| -> Result<Vec<std::path::PathBuf>, PlanError> {
        let mut entries: Vec<_> = std::fs::read_dir(path)
            .map_err(|error| PlanError::Io(format!("cannot read '{}': {error}", path.display())))?
            .filter_map(|entry| entry.ok().map(|entry| entry.path()))
            .collect();
        entries.sort();
        Ok(entries)
    };
    let mut by_speed: BTreeMap<i64, SpeedErrors> = BTreeMap::new();
    for sub_folder in list(folder)? {
        let Some(speed) = sub_folder
            .file_name()
            .and_then(|name| name.to_str())
            .and_then(folder_speed)
        else {
            continue;
        };
        if !sub_folder.is_dir() {
            continue;
        }
        for file in list(&sub_folder)? {
            if file.extension().and_then(|e| e.to_str()) != Some("csv") {
                continue;
            }
            let name = file.display().to_string();
            let text = std::fs::read_to_string(&file)
                .map_err(|error| PlanError::Io(format!("cannot read '{name}': {error}")))?;
            let sequences = read_log(&text, &name, speed, filter)?;
            by_speed
                .entry((speed * 1000.0).round() as i64)
                .or_insert_with(|| SpeedErrors {
                    speed,
                    sequences: Vec::new(),
                    fitted: None,
                })
                .sequences
                .extend(sequences);
        }
    }
    if by_speed.is_empty() {
        return Err(PlanError::Input(format!(
            "'{}' has no flight logs in folders named <planner>-<speed>",
            folder.display()
        )));
    }
    let mut speeds: Vec<SpeedErrors> = by_speed.into_values().collect();
    for errors in &mut speeds {
        errors.fitted = fit_second_order(&errors.recorded());
        if let Some(dynamics) = errors.fitted {
            for sequence in &mut errors.sequences {
                sequence.residuals = sequence
                    .recorded
                    .as_ref()
                    .and_then(|stretch| residuals(&dynamics, stretch))
                    .filter(|rows| rows.len() == sequence.errors.len());
            }
        }
    }
    Ok(ErrorLibrary { speeds })
}
