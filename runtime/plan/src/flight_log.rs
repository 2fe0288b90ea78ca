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

use crate::error::PlanError;
use std::collections::BTreeMap;
use std::path::Path;

/// One cruising stretch of one flight.
#[derive(Clone, Debug, PartialEq)]
pub struct ErrorSequence {
    /// `[along, cross]` per row, metres.
    pub errors: Vec<[f64; 2]>,
    /// Seconds between the rows.
    pub time_step: f64,
}

/// All sequences recorded at one commanded speed.
#[derive(Clone, Debug, PartialEq)]
pub struct SpeedErrors {
    pub speed: f64,
    pub sequences: Vec<ErrorSequence>,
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
    let mut sequences = Vec::new();
    let mut current: Vec<[f64; 2]> = Vec::new();
    let mut times: Vec<f64> = Vec::new();
    let mut finish = |current: &mut Vec<[f64; 2]>, times: &mut Vec<f64>| {
        if current.len() >= 2 {
            let span = times.last().copied().unwrap_or(0.0) - times.first().copied().unwrap_or(0.0);
            let time_step = span / (times.len() - 1) as f64;
            if time_step > 0.0 && time_step.is_finite() {
                sequences.push(ErrorSequence {
                    errors: std::mem::take(current),
                    time_step,
                });
            }
        }
        current.clear();
        times.clear();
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
            finish(&mut current, &mut times);
            continue;
        }
        if error_x.hypot(error_y) > filter.max_error {
            break;
        }
        let (ux, uy) = (vx / target_speed, vy / target_speed);
        current.push([error_x * ux + error_y * uy, -error_x * uy + error_y * ux]);
        times.push(timestamp * 1e-9);
    }
    finish(&mut current, &mut times);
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
    Ok(ErrorLibrary {
        speeds: by_speed.into_values().collect(),
    })
}
