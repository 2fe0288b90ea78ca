//! Flight logs: the CSV files of the testbed (`README.md` of the testbed data) read into a training set of
//! (position error, context) pairs.
//!
//! The error of a row is target - estimate in x and y: the columns `errorX`/`errorY` when the file has them,
//! otherwise `posCtltargetX - stateEstimateX` and the same for y. The heading of a row is the direction of the
//! commanded motion, `atan2(posCtltargetVY, posCtltargetVX)`.
//!
//! How a row becomes the program's doubt features is a mapping (a small TOML file, or defaults):
//!
//! ```toml
//! [features]
//! velocity = "commanded"          # the commanded speed: a number at the end of the folder name (promis-0.5)
//! heading = "heading"             # atan2 of the target velocity vector
//! controller = "tuning_0"         # a constant category
//! # wind = { column = "windSpeed" } reads a column; a number is a constant
//!
//! [folders."promis-1.0"]          # per-folder overrides, by the name of the folder holding the file
//! controller = "tuning_1"
//! ```
//!
//! A string is a source keyword for a continuous feature (`commanded`, `heading`) and a category for a
//! categorical one. Without a mapping file, continuous features named `velocity` or `speed` are the commanded
//! speed and one named `heading` is the heading; any feature that nothing maps is an error naming it.
//!
//! A bad row (missing field, a value that is not a finite number) is an error with file:line, or, when the
//! caller asks, skipped and counted. A continuous value outside its declared range by more than 1 % of the
//! range is an error at its row; inside that margin it is clamped and counted (atan2 returns up to pi, the
//! testbed declares 3.14).

use crate::error::DoubtError;
use crate::schema::{encode_feature, DoubtSchema, FeatureDomain, FeatureValue, OutOfDomain};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// A mapping entry as written, before it is matched with the feature's domain.
#[derive(Clone, Debug, PartialEq)]
pub enum MappingValue {
    Text(String),
    Number(f64),
    Column(String),
}

/// How features are read from logs: global entries and per-folder overrides.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct LogMapping {
    pub features: BTreeMap<String, MappingValue>,
    pub folders: BTreeMap<String, BTreeMap<String, MappingValue>>,
}

#[derive(Clone, Copy, Debug, Default)]
pub struct LogOptions {
    /// Skip bad rows (and count them) instead of failing at the first.
    pub skip_bad_rows: bool,
    /// A log ends at its first error longer than this (metres): the drone lost its track, e.g. after a
    /// collision, and what it records afterwards is no tracking error.
    pub max_error: Option<f64>,
}

/// The training set read from flight logs.
#[derive(Clone, Debug)]
pub struct LogDataset {
    pub schema: DoubtSchema,
    pub errors: Vec<[f64; 2]>,
    /// Row-major, `errors.len() * schema.context_width()`.
    pub contexts: Vec<f64>,
    /// The commanded speed of each row (NaN when no feature is mapped to it), for per-speed scores.
    pub speeds: Vec<f64>,
    pub file_of_row: Vec<usize>,
    pub files: Vec<PathBuf>,
    pub skipped_rows: usize,
    pub clamped_values: usize,
    /// Rows whose set point was not cruising (its speed under half the commanded one: take-off, hover,
    /// landing), left out: their heading is the direction of a standing set point's noise.
    pub standing_rows: usize,
    /// Rows after a log's first error longer than `LogOptions::max_error`, left out.
    pub lost_rows: usize,
}

impl LogDataset {
    pub fn len(&self) -> usize {
        self.errors.len()
    }

    pub fn is_empty(&self) -> bool {
        self.errors.is_empty()
    }

    pub fn context_of(&self, row: usize) -> &[f64] {
        let width = self.schema.context_width();
        &self.contexts[row * width..(row + 1) * width]
    }

    /// The rows whose file satisfies `keep`, as a new dataset (a split by flight, never inside one).
    pub fn select_files(&self, keep: impl Fn(usize, &Path) -> bool) -> LogDataset {
        let width = self.schema.context_width();
        let mut selected = LogDataset {
            schema: self.schema.clone(),
            errors: Vec::new(),
            contexts: Vec::new(),
            speeds: Vec::new(),
            file_of_row: Vec::new(),
            files: self.files.clone(),
            skipped_rows: 0,
            standing_rows: 0,
            lost_rows: 0,
            clamped_values: 0,
        };
        for row in 0..self.len() {
            let file = self.file_of_row[row];
            if keep(file, &self.files[file]) {
                selected.errors.push(self.errors[row]);
                selected
                    .contexts
                    .extend_from_slice(&self.contexts[row * width..(row + 1) * width]);
                selected.speeds.push(self.speeds[row]);
                selected.file_of_row.push(file);
            }
        }
        selected
    }
}

impl LogMapping {
    /// Parses the TOML mapping file format described in the module documentation.
    pub fn parse_toml(path: &Path, text: &str) -> Result<LogMapping, DoubtError> {
        let table: toml::Table = text
            .parse()
            .map_err(|error: toml::de::Error| DoubtError::log_file(path, format!("{error}")))?;
        let mut mapping = LogMapping::default();
        for (key, value) in &table {
            match (key.as_str(), value) {
                ("features", toml::Value::Table(entries)) => {
                    mapping.features = parse_entries(path, "features", entries)?;
                }
                ("folders", toml::Value::Table(folders)) => {
                    for (folder, entries) in folders {
                        let toml::Value::Table(entries) = entries else {
                            return Err(DoubtError::log_file(
                                path,
                                format!(
                                    "[folders.\"{folder}\"] must be a table of feature = value"
                                ),
                            ));
                        };
                        let section = format!("folders.\"{folder}\"");
                        mapping
                            .folders
                            .insert(folder.clone(), parse_entries(path, &section, entries)?);
                    }
                }
                _ => {
                    return Err(DoubtError::log_file(
                        path,
                        format!(
                        "unknown key `{key}` (expected the tables [features] and [folders.NAME])"
                    ),
                    ))
                }
            }
        }
        Ok(mapping)
    }

    pub fn read(path: &Path) -> Result<LogMapping, DoubtError> {
        let text = std::fs::read_to_string(path).map_err(|source| DoubtError::io(path, source))?;
        LogMapping::parse_toml(path, &text)
    }

    /// The entry for a feature in a folder: the folder's override, the global entry, or the default.
    fn entry(&self, folder: &str, feature_name: &str) -> Option<MappingValue> {
        if let Some(value) = self
            .folders
            .get(folder)
            .and_then(|entries| entries.get(feature_name))
        {
            return Some(value.clone());
        }
        if let Some(value) = self.features.get(feature_name) {
            return Some(value.clone());
        }
        match feature_name {
            "velocity" | "speed" => Some(MappingValue::Text("commanded".to_string())),
            "heading" => Some(MappingValue::Text("heading".to_string())),
            _ => None,
        }
    }
}

fn parse_entries(
    path: &Path,
    section: &str,
    entries: &toml::Table,
) -> Result<BTreeMap<String, MappingValue>, DoubtError> {
    let mut parsed = BTreeMap::new();
    for (name, value) in entries {
        let value = match value {
            toml::Value::String(text) => MappingValue::Text(text.clone()),
            toml::Value::Float(number) => MappingValue::Number(*number),
            toml::Value::Integer(number) => MappingValue::Number(*number as f64),
            toml::Value::Table(inner) => match inner.get("column") {
                Some(toml::Value::String(column)) if inner.len() == 1 => {
                    MappingValue::Column(column.clone())
                }
                _ => {
                    return Err(DoubtError::log_file(
                        path,
                        format!("[{section}] {name}: a table must be {{ column = \"NAME\" }}"),
                    ))
                }
            },
            _ => {
                return Err(DoubtError::log_file(
                    path,
                    format!(
                    "[{section}] {name}: expected a string, a number or {{ column = \"NAME\" }}"
                ),
                ))
            }
        };
        parsed.insert(name.clone(), value);
    }
    Ok(parsed)
}

/// How one feature is read from the rows of one file.
#[derive(Clone, Debug)]
enum Source {
    Constant(FeatureValue),
    Heading,
    Column(usize),
}

/// The `.csv` files under `paths` (folders recursively), sorted within each folder for determinism.
pub fn collect_log_files(paths: &[PathBuf]) -> Result<Vec<PathBuf>, DoubtError> {
    let mut files = Vec::new();
    for path in paths {
        collect_into(path, &mut files)?;
    }
    if files.is_empty() {
        return Err(DoubtError::Usage(
            "no flight logs: the given paths hold no .csv files".to_string(),
        ));
    }
    Ok(files)
}

fn collect_into(path: &Path, files: &mut Vec<PathBuf>) -> Result<(), DoubtError> {
    let metadata = std::fs::metadata(path).map_err(|source| DoubtError::io(path, source))?;
    if !metadata.is_dir() {
        files.push(path.to_path_buf());
        return Ok(());
    }
    let mut entries: Vec<PathBuf> = std::fs::read_dir(path)
        .map_err(|source| DoubtError::io(path, source))?
        .filter_map(|entry| entry.ok().map(|entry| entry.path()))
        .collect();
    entries.sort();
    for entry in entries {
        if entry.is_dir()
            || entry
                .extension()
                .is_some_and(|extension| extension == "csv")
        {
            collect_into(&entry, files)?;
        }
    }
    Ok(())
}

/// The name of the folder holding a file (`promis-0.5` for `.../promis-0.5/3.csv`).
pub fn folder_name(path: &Path) -> String {
    path.parent()
        .and_then(Path::file_name)
        .map(|name| name.to_string_lossy().into_owned())
        .unwrap_or_default()
}

/// The number after the last `-` of a folder name: `promis-0.5` -> 0.5.
pub fn speed_from_folder_name(folder: &str) -> Option<f64> {
    let (_, suffix) = folder.rsplit_once('-')?;
    suffix.parse::<f64>().ok().filter(|speed| speed.is_finite())
}

/// Reads every log under `paths` into one dataset for `schema`.
pub fn read_logs(
    paths: &[PathBuf],
    schema: &DoubtSchema,
    mapping: &LogMapping,
    options: LogOptions,
) -> Result<LogDataset, DoubtError> {
    let files = collect_log_files(paths)?;
    let mut dataset = LogDataset {
        schema: schema.clone(),
        errors: Vec::new(),
        contexts: Vec::new(),
        speeds: Vec::new(),
        file_of_row: Vec::new(),
        files: files.clone(),
        skipped_rows: 0,
        standing_rows: 0,
        lost_rows: 0,
        clamped_values: 0,
    };
    for (file_idx, file) in files.iter().enumerate() {
        read_one_log(file, file_idx, mapping, options, &mut dataset)?;
    }
    if dataset.is_empty() {
        return Err(DoubtError::Usage(
            "the flight logs hold no usable rows".to_string(),
        ));
    }
    Ok(dataset)
}

fn column_index(headers: &csv::StringRecord, name: &str) -> Option<usize> {
    headers.iter().position(|header| header.trim() == name)
}

fn read_one_log(
    path: &Path,
    file_idx: usize,
    mapping: &LogMapping,
    options: LogOptions,
    dataset: &mut LogDataset,
) -> Result<(), DoubtError> {
    let mut reader = csv::ReaderBuilder::new()
        .flexible(true)
        .from_path(path)
        .map_err(|error| DoubtError::log_file(path, error.to_string()))?;
    let headers = reader
        .headers()
        .map_err(|error| DoubtError::log_file(path, error.to_string()))?
        .clone();
    let need = |name: &str| {
        column_index(&headers, name).ok_or_else(|| {
            DoubtError::log_row(path, 1, format!("the header has no column `{name}`"))
        })
    };
    // Error columns: errorX/errorY, or target - estimate.
    let error_columns = match (
        column_index(&headers, "errorX"),
        column_index(&headers, "errorY"),
    ) {
        (Some(x), Some(y)) => ErrorColumns::Direct([x, y]),
        _ => ErrorColumns::Difference {
            target: [need("posCtltargetX")?, need("posCtltargetY")?],
            estimate: [need("stateEstimateX")?, need("stateEstimateY")?],
        },
    };
    let folder = folder_name(path);
    let mut sources: Vec<Source> = Vec::new();
    let mut speed_feature: Option<usize> = None;
    let mut commanded_feature: Option<usize> = None;
    for (feature_idx, feature) in dataset.schema.features.iter().enumerate() {
        let Some(entry) = mapping.entry(&folder, &feature.name) else {
            return Err(DoubtError::log_file(
                path,
                format!(
                    "doubt feature `{}` {} is not mapped: give it in the mapping file, e.g. [features] {} = ...",
                    feature.name,
                    feature.domain_text(),
                    feature.name
                ),
            ));
        };
        let source = match (&feature.domain, entry) {
            (_, MappingValue::Column(column)) => Source::Column(need(&column)?),
            (_, MappingValue::Number(number)) => Source::Constant(FeatureValue::Number(number)),
            (FeatureDomain::Categorical(_), MappingValue::Text(category)) => {
                Source::Constant(FeatureValue::Category(category))
            }
            (FeatureDomain::Continuous { .. }, MappingValue::Text(keyword)) => match keyword.as_str() {
                "commanded" => {
                    speed_feature = Some(feature_idx);
                    commanded_feature = Some(feature_idx);
                    let Some(speed) = speed_from_folder_name(&folder) else {
                        return Err(DoubtError::log_file(
                            path,
                            format!(
                                "doubt feature `{}`: cannot read the commanded speed from the folder name `{folder}` \
                                 (expected a name like promis-0.5); give it as [folders.\"{folder}\"] {} = 0.5",
                                feature.name, feature.name
                            ),
                        ));
                    };
                    Source::Constant(FeatureValue::Number(speed))
                }
                "heading" => Source::Heading,
                other => {
                    return Err(DoubtError::log_file(
                        path,
                        format!(
                            "doubt feature `{}`: unknown source `{other}` (expected \"commanded\", \"heading\", a number or {{ column = \"NAME\" }})",
                            feature.name
                        ),
                    ))
                }
            },
        };
        if let (Source::Column(_), Some("velocity" | "speed")) =
            (&source, Some(feature.name.as_str()))
        {
            speed_feature = Some(feature_idx);
        }
        sources.push(source);
    }
    let heading_columns = if sources
        .iter()
        .any(|source| matches!(source, Source::Heading))
    {
        Some([need("posCtltargetVX")?, need("posCtltargetVY")?])
    } else {
        None
    };

    let mut row_context = Vec::new();
    let mut lost = false;
    for record in reader.records() {
        let record = record.map_err(|error| {
            let line = error
                .position()
                .map(|position| position.line())
                .unwrap_or(0);
            DoubtError::log_row(path, line, error.to_string())
        })?;
        let line = record
            .position()
            .map(|position| position.line())
            .unwrap_or(0);
        let field = |idx: usize| -> Result<f64, String> {
            let text = record
                .get(idx)
                .ok_or_else(|| format!("the row has no field for column `{}`", &headers[idx]))?;
            let value: f64 = text
                .trim()
                .parse()
                .map_err(|_| format!("column `{}`: `{text}` is not a number", &headers[idx]))?;
            if value.is_finite() {
                Ok(value)
            } else {
                Err(format!(
                    "column `{}`: `{text}` is not a finite number",
                    &headers[idx]
                ))
            }
        };
        let row = (|| -> Result<([f64; 2], Vec<FeatureValue>), String> {
            let error = match &error_columns {
                ErrorColumns::Direct([x, y]) => [field(*x)?, field(*y)?],
                ErrorColumns::Difference { target, estimate } => [
                    field(target[0])? - field(estimate[0])?,
                    field(target[1])? - field(estimate[1])?,
                ],
            };
            let mut values = Vec::with_capacity(sources.len());
            for source in &sources {
                values.push(match source {
                    Source::Constant(value) => value.clone(),
                    Source::Column(idx) => FeatureValue::Number(field(*idx)?),
                    Source::Heading => {
                        let [vx, vy] = heading_columns.unwrap_or([0, 0]);
                        FeatureValue::Number(field(vy)?.atan2(field(vx)?))
                    }
                });
            }
            Ok((error, values))
        })();
        let (error, values) = match row {
            Ok(row) => row,
            Err(message) if options.skip_bad_rows => {
                let _ = message;
                dataset.skipped_rows += 1;
                continue;
            }
            Err(message) => return Err(DoubtError::log_row(path, line, message)),
        };
        if lost {
            dataset.lost_rows += 1;
            continue;
        }
        if options
            .max_error
            .is_some_and(|max_error| error[0].hypot(error[1]) > max_error)
        {
            lost = true;
            dataset.lost_rows += 1;
            continue;
        }
        if let (Some([vx, vy]), Some(FeatureValue::Number(commanded))) = (
            heading_columns,
            commanded_feature.and_then(|idx| values.get(idx)),
        ) {
            let target_speed = field(vx)
                .and_then(|vx| field(vy).map(|vy| vx.hypot(vy)))
                .unwrap_or(0.0);
            if target_speed < 0.5 * commanded {
                dataset.standing_rows += 1;
                continue;
            }
        }
        row_context.clear();
        let mut speed = f64::NAN;
        for (feature_idx, (feature, value)) in
            dataset.schema.features.iter().zip(&values).enumerate()
        {
            let value = match (&feature.domain, value) {
                (FeatureDomain::Continuous { lo, hi }, FeatureValue::Number(number)) => {
                    let margin = 0.01 * (hi - lo);
                    if *number < lo - margin || *number > hi + margin {
                        return Err(DoubtError::log_row(
                            path,
                            line,
                            format!(
                                "doubt feature `{}`: {number} is outside its declared range {}",
                                feature.name,
                                feature.domain_text()
                            ),
                        ));
                    }
                    if *number < *lo || *number > *hi {
                        dataset.clamped_values += 1;
                    }
                    FeatureValue::Number(number.clamp(*lo, *hi))
                }
                _ => value.clone(),
            };
            if Some(feature_idx) == speed_feature {
                if let FeatureValue::Number(number) = value {
                    speed = number;
                }
            }
            encode_feature(feature, &value, OutOfDomain::Error, &mut row_context)
                .map_err(|error| DoubtError::log_row(path, line, error.to_string()))?;
        }
        dataset.errors.push(error);
        dataset.contexts.extend_from_slice(&row_context);
        dataset.speeds.push(speed);
        dataset.file_of_row.push(file_idx);
    }
    Ok(())
}

enum ErrorColumns {
    Direct([usize; 2]),
    Difference {
        target: [usize; 2],
        estimate: [usize; 2],
    },
}
