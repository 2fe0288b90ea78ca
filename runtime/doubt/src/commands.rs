//! The `coco doubt` subcommands and the `coco eval --doubt` step as library functions, so that the CLI only
//! parses flags and prints: `fit` trains a model on flight logs and writes it with its loss curve, `show`
//! draws the density over speeds x headings (and reports the median error of each panel), `sample` writes
//! draws as CSV, `score` gives the mean log-likelihood of logs overall and per commanded speed, and
//! `calibrate_for_eval` checks a model against the program and smears a landscape.
//!
//! The panels of `show` vary the continuous features named `velocity` (or `speed`) and `heading`; every
//! other feature comes from `--theta`.

use crate::calibrate::{calibrate, prepare, Calibrated, CalibrationConfig, Prepared, Raster};
use crate::error::{write_atomically, DoubtError};
use crate::frame::ErrorFrame;
use crate::logs::{read_logs, LogMapping, LogOptions, MappingValue};
use crate::model::{load_model, DoubtModel};
use crate::schema::{DoubtSchema, FeatureDomain, FeatureValue, OutOfDomain, Theta};
use crate::train::{train, EpochReport, TrainConfig};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// The mapping file plus `--feature name=value` constants (which win over the file's global entries).
pub fn build_mapping(
    mapping_file: Option<&Path>,
    constants: &Theta,
) -> Result<LogMapping, DoubtError> {
    let mut mapping = match mapping_file {
        Some(path) => LogMapping::read(path)?,
        None => LogMapping::default(),
    };
    for (name, value) in &constants.values {
        let value = match value {
            FeatureValue::Number(number) => MappingValue::Number(*number),
            FeatureValue::Category(text) => MappingValue::Text(text.clone()),
        };
        mapping.features.insert(name.clone(), value);
    }
    Ok(mapping)
}

#[derive(Clone, Debug)]
pub struct FitOptions {
    pub logs: Vec<PathBuf>,
    pub program: PathBuf,
    pub mapping_file: Option<PathBuf>,
    pub constants: Theta,
    pub skip_bad_rows: bool,
    pub max_error: Option<f64>,
    pub output: PathBuf,
    /// `config.frame` is replaced by this frame, or without one by the schema's default (heading axes
    /// when the program declares a heading).
    pub config: TrainConfig,
    pub frame: Option<ErrorFrame>,
    /// The bar that shows the epochs (the caller's style; `ProgressBar::hidden()` for none); its
    /// length is set to the epoch limit here.
    pub progress: indicatif::ProgressBar,
}

/// Where the loss curve of a model file goes: `doubt.safetensors` -> `doubt.loss.png`.
pub fn loss_curve_path(model_path: &Path) -> PathBuf {
    model_path.with_extension("loss.png")
}

/// `coco doubt fit`: returns the text to print.
pub fn run_fit(options: &FitOptions) -> Result<String, DoubtError> {
    let schema = DoubtSchema::from_program_file(&options.program)?;
    let mapping = build_mapping(options.mapping_file.as_deref(), &options.constants)?;
    let dataset = read_logs(
        &options.logs,
        &schema,
        &mapping,
        LogOptions {
            skip_bad_rows: options.skip_bad_rows,
            max_error: options.max_error,
        },
    )?;
    let mut report = String::new();
    let _ = writeln!(
        report,
        "read {} rows from {} logs ({} bad rows skipped, {} rows of a standing set point and {} after a lost track left out, {} values clamped to their range)",
        dataset.len(),
        dataset.files.len(),
        dataset.skipped_rows,
        dataset.standing_rows,
        dataset.lost_rows,
        dataset.clamped_values
    );
    let bar = &options.progress;
    bar.set_length(options.config.max_epochs as u64);
    let mut on_epoch = |epoch: &EpochReport| {
        bar.set_position(epoch.epoch as u64);
        bar.set_message(format!(
            "training: log-likelihood {:.3} (validation {:.3})",
            epoch.train_log_likelihood, epoch.validation_log_likelihood
        ));
    };
    let config = TrainConfig {
        frame: options
            .frame
            .unwrap_or_else(|| ErrorFrame::default_for(&schema)),
        ..options.config.clone()
    };
    let trained = train(&dataset, &config, &mut on_epoch)?;
    bar.finish_and_clear();
    trained.save(&options.output)?;
    if let Some(summary) = &trained.header.training {
        let loss_path = loss_curve_path(&options.output);
        crate::plot::loss_curve_png(
            &loss_path,
            &summary.train_log_likelihood,
            &summary.validation_log_likelihood,
        )?;
        for (epoch, (train_ll, validation_ll)) in summary
            .train_log_likelihood
            .iter()
            .zip(&summary.validation_log_likelihood)
            .enumerate()
        {
            let _ = writeln!(
                report,
                "epoch {:>3}: train log-likelihood {train_ll:.4}, validation {validation_ll:.4}",
                epoch + 1
            );
        }
        let best = summary
            .validation_log_likelihood
            .get(summary.best_epoch.saturating_sub(1))
            .copied()
            .unwrap_or(f64::NAN);
        let _ = writeln!(
            report,
            "{} model in {} axes: best validation log-likelihood {best:.4} per row at epoch {} of {} ({} training rows, {} validation rows)",
            options.config.kind.name(),
            config.frame.name(),
            summary.best_epoch,
            summary.epochs_run,
            summary.n_train,
            summary.n_validation
        );
        let _ = writeln!(
            report,
            "wrote {} and {}",
            options.output.display(),
            loss_path.display()
        );
    }
    Ok(report)
}

/// A theta's context for a model, checked against the model's schema.
pub fn model_context(
    model: &dyn DoubtModel,
    theta: &Theta,
    out_of_domain: OutOfDomain,
) -> Result<(Vec<f64>, Vec<String>), DoubtError> {
    model.schema().context(theta, out_of_domain)
}

fn speed_feature(schema: &DoubtSchema) -> Option<(&str, f64, f64)> {
    schema
        .features
        .iter()
        .find_map(|feature| match (&feature.domain, feature.name.as_str()) {
            (FeatureDomain::Continuous { lo, hi }, "velocity" | "speed") => {
                Some((feature.name.as_str(), *lo, *hi))
            }
            _ => None,
        })
}

fn heading_feature(schema: &DoubtSchema) -> Option<(&str, f64, f64)> {
    schema
        .features
        .iter()
        .find_map(|feature| match (&feature.domain, feature.name.as_str()) {
            (FeatureDomain::Continuous { lo, hi }, "heading") => {
                Some((feature.name.as_str(), *lo, *hi))
            }
            _ => None,
        })
}

/// The median of |e| over `n` samples.
pub fn median_error(model: &dyn DoubtModel, context: &[f64], n: usize, seed: u64) -> f64 {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut norms: Vec<f64> = model
        .sample(n, context, &mut rng)
        .iter()
        .map(|error| error[0].hypot(error[1]))
        .collect();
    norms.sort_by(f64::total_cmp);
    norms.get(norms.len() / 2).copied().unwrap_or(f64::NAN)
}

#[derive(Clone, Debug)]
pub struct ShowOptions {
    pub model: PathBuf,
    pub theta: Theta,
    pub speeds: Vec<f64>,
    pub headings: Vec<f64>,
    pub extent: f64,
    pub panel_pixels: usize,
    pub output: PathBuf,
    pub out_of_domain: OutOfDomain,
}

/// `coco doubt show`: the density PNG; returns the text to print (median error per panel).
pub fn run_show(options: &ShowOptions) -> Result<String, DoubtError> {
    let model = load_model(&options.model)?;
    let schema = model.schema().clone();
    let speed = speed_feature(&schema);
    let heading = heading_feature(&schema);
    let speeds: Vec<Option<f64>> = match speed {
        Some(_) => options.speeds.iter().copied().map(Some).collect(),
        None => vec![None],
    };
    let headings: Vec<Option<f64>> = match heading {
        Some((_, lo, hi)) if options.headings.is_empty() => (0..4)
            .map(|k| Some(lo + (hi - lo) * k as f64 / 4.0 + (hi - lo) / 8.0))
            .collect(),
        Some(_) => options.headings.iter().copied().map(Some).collect(),
        None => vec![None],
    };
    let mut report = String::new();
    let mut panels = Vec::new();
    for speed_value in &speeds {
        let mut row = Vec::new();
        for heading_value in &headings {
            let mut theta = options.theta.clone();
            if let (Some((name, _, _)), Some(value)) = (speed, speed_value) {
                theta = theta.with(name, FeatureValue::Number(*value));
            }
            if let (Some((name, _, _)), Some(value)) = (heading, heading_value) {
                theta = theta.with(name, FeatureValue::Number(*value));
            }
            let (context, warnings) = model_context(model.as_ref(), &theta, options.out_of_domain)?;
            for warning in warnings {
                let _ = writeln!(report, "warning: {warning}");
            }
            let median = median_error(model.as_ref(), &context, 4000, 1);
            let _ = writeln!(
                report,
                "speed {:>5} heading {:>7}: median error {median:.3} m",
                speed_value
                    .map(|value| format!("{value:.2}"))
                    .unwrap_or_else(|| "-".into()),
                heading_value
                    .map(|value| format!("{value:.2}"))
                    .unwrap_or_else(|| "-".into()),
            );
            let mut label = Vec::new();
            if let (Some((name, _, _)), Some(value)) = (speed, speed_value) {
                label.push(format!("{name} {value:.2}"));
            }
            if let (Some((name, _, _)), Some(value)) = (heading, heading_value) {
                label.push(format!("{name} {value:.2}"));
            }
            row.push(crate::plot::DensityPanel { context, label });
        }
        panels.push(row);
    }
    crate::plot::density_grid_png(
        &options.output,
        model.as_ref(),
        &panels,
        options.extent,
        options.panel_pixels,
    )?;
    let _ = writeln!(
        report,
        "wrote {} (rows: speeds {:?}, columns: headings)",
        options.output.display(),
        options.speeds
    );
    Ok(report)
}

/// `coco doubt sample`: writes `n` draws as CSV (`errorX,errorY`).
pub fn run_sample(
    model_path: &Path,
    theta: &Theta,
    n: usize,
    seed: u64,
    out_of_domain: OutOfDomain,
    output: &Path,
) -> Result<String, DoubtError> {
    let model = load_model(model_path)?;
    let (context, warnings) = model_context(model.as_ref(), theta, out_of_domain)?;
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let samples = model.sample(n, &context, &mut rng);
    let mut text = String::from("errorX,errorY\n");
    for sample in &samples {
        let _ = writeln!(text, "{:.6},{:.6}", sample[0], sample[1]);
    }
    write_atomically(output, text.as_bytes())?;
    let mut report: String = warnings
        .into_iter()
        .map(|warning| format!("warning: {warning}\n"))
        .collect();
    let _ = writeln!(report, "wrote {n} samples to {}", output.display());
    Ok(report)
}

/// The result of `coco doubt score`.
#[derive(Clone, Debug)]
pub struct ScoreReport {
    pub overall: f64,
    pub n_rows: usize,
    pub per_speed: Vec<SpeedScore>,
}

/// The score of the rows with one commanded speed.
#[derive(Clone, Copy, Debug)]
pub struct SpeedScore {
    /// NaN when the logs' mapping gives no commanded speed.
    pub speed: f64,
    pub mean_log_likelihood: f64,
    pub rows: usize,
    /// The median |e| of the logs' rows.
    pub data_median_error: f64,
    /// The median |e| of one model draw per row, at that row's context (the model's marginal over the
    /// logs' headings and other features, comparable with the data's median).
    pub model_median_error: f64,
}

impl ScoreReport {
    pub fn render(&self) -> String {
        let mut text = format!(
            "mean log-likelihood {:.4} per row over {} rows\n",
            self.overall, self.n_rows
        );
        for score in &self.per_speed {
            let speed = if score.speed.is_nan() {
                "unknown".to_string()
            } else {
                format!("{:.2}", score.speed)
            };
            let _ = writeln!(
                text,
                "  speed {speed}: {:.4} ({} rows); median error: logs {:.3} m, model {:.3} m",
                score.mean_log_likelihood,
                score.rows,
                score.data_median_error,
                score.model_median_error
            );
        }
        text
    }
}

fn median(mut values: Vec<f64>) -> f64 {
    values.sort_by(f64::total_cmp);
    values.get(values.len() / 2).copied().unwrap_or(f64::NAN)
}

/// The mean log-likelihood of a model on logs, overall and per commanded speed, with the median errors
/// of the logs and of the model (one seeded draw per row).
pub fn score_model(model: &dyn DoubtModel, dataset: &crate::logs::LogDataset) -> ScoreReport {
    let log_probs = model.log_prob_each(&dataset.errors, &dataset.contexts);
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    let mut groups: BTreeMap<i64, (f64, f64, Vec<f64>, Vec<f64>)> = BTreeMap::new();
    for (row, log_prob) in log_probs.iter().enumerate() {
        let speed = dataset.speeds[row];
        let key = if speed.is_nan() {
            i64::MIN
        } else {
            (speed * 1000.0).round() as i64
        };
        let draw = model
            .sample(1, dataset.context_of(row), &mut rng)
            .first()
            .map(|error| error[0].hypot(error[1]))
            .unwrap_or(f64::NAN);
        let entry = groups
            .entry(key)
            .or_insert((speed, 0.0, Vec::new(), Vec::new()));
        entry.1 += log_prob;
        entry
            .2
            .push(dataset.errors[row][0].hypot(dataset.errors[row][1]));
        entry.3.push(draw);
    }
    ScoreReport {
        overall: log_probs.iter().sum::<f64>() / log_probs.len().max(1) as f64,
        n_rows: log_probs.len(),
        per_speed: groups
            .into_values()
            .map(|(speed, sum, data, drawn)| SpeedScore {
                speed,
                mean_log_likelihood: sum / data.len().max(1) as f64,
                rows: data.len(),
                data_median_error: median(data),
                model_median_error: median(drawn),
            })
            .collect(),
    }
}

/// `coco doubt score`.
pub fn run_score(
    model_path: &Path,
    logs: &[PathBuf],
    mapping_file: Option<&Path>,
    constants: &Theta,
    options: LogOptions,
) -> Result<ScoreReport, DoubtError> {
    let model = load_model(model_path)?;
    let mapping = build_mapping(mapping_file, constants)?;
    let dataset = read_logs(logs, model.schema(), &mapping, options)?;
    Ok(score_model(model.as_ref(), &dataset))
}

/// `coco eval --doubt`: checks the model against the program's doubt schema, builds the context of the
/// theta and calibrates the landscape; warnings (clamped values) are returned beside the result.
/// Loads a model and checks that its doubt schema is the program's (the same features, categories and
/// ranges); a mismatch names the model file. Returns the model and the program's schema.
pub fn load_model_for_program(
    model_path: &Path,
    program_text: &str,
) -> Result<(Box<dyn DoubtModel>, DoubtSchema), DoubtError> {
    let program_schema = DoubtSchema::from_program_text(program_text)?;
    let model = load_model(model_path)?;
    model
        .schema()
        .check_same(&program_schema)
        .map_err(|error| match error {
            DoubtError::Schema(message) => {
                DoubtError::Schema(format!("{}: {message}", model_path.display()))
            }
            other => other,
        })?;
    Ok((model, program_schema))
}

/// A doubt model checked against a program's schema, with the context of one theta: what `coco eval
/// --doubt` calibrates with, loaded before the landscape so that the calibration's buffers can be
/// counted against the memory budget first ([`ModelAtTheta::prepare`]).
pub struct ModelAtTheta {
    model: Box<dyn DoubtModel>,
    context: Vec<f64>,
    /// Out-of-domain theta values that were clamped.
    pub warnings: Vec<String>,
}

impl ModelAtTheta {
    pub fn load(
        program_text: &str,
        model_path: &Path,
        theta: &Theta,
        out_of_domain: OutOfDomain,
    ) -> Result<ModelAtTheta, DoubtError> {
        let (model, program_schema) = load_model_for_program(model_path, program_text)?;
        let (context, warnings) = program_schema.context(theta, out_of_domain)?;
        Ok(ModelAtTheta {
            model,
            context,
            warnings,
        })
    }

    /// The calibration of an `n_x` x `n_y` grid of cells `cell_size` metres (see [`prepare`]).
    pub fn prepare(
        &self,
        grid: [usize; 2],
        cell_size: [f64; 2],
        config: &CalibrationConfig,
    ) -> Result<Prepared<'_>, DoubtError> {
        prepare(
            self.model.as_ref(),
            self.context.clone(),
            grid,
            cell_size,
            config,
        )
    }
}

pub fn calibrate_for_eval(
    program_text: &str,
    model_path: &Path,
    theta: &Theta,
    out_of_domain: OutOfDomain,
    landscape: Raster<'_>,
    config: &CalibrationConfig,
) -> Result<(Calibrated, Vec<String>), DoubtError> {
    let model = ModelAtTheta::load(program_text, model_path, theta, out_of_domain)?;
    let calibrated = calibrate(landscape, model.model.as_ref(), &model.context, config)?;
    Ok((calibrated, model.warnings))
}

/// `coco doubt simulate`: synthetic testbed-like logs under `folder/<prefix>-<speed>/<k>.csv`.
pub fn run_simulate(
    folder: &Path,
    prefix: &str,
    speeds: &[f64],
    flights_per_speed: usize,
    seconds: f64,
    seed: u64,
) -> Result<String, DoubtError> {
    if speeds.is_empty() || flights_per_speed == 0 || seconds.is_nan() || seconds <= 0.0 {
        return Err(DoubtError::Usage(
            "simulate needs --speeds, at least one flight and a positive duration".to_string(),
        ));
    }
    let written = crate::simulate::write_flight_folders(
        folder,
        prefix,
        speeds,
        flights_per_speed,
        seconds,
        crate::simulate::ErrorShape::TESTBED_LIKE,
        seed,
    )?;
    Ok(format!(
        "wrote {} simulated flights under {}\n",
        written.len(),
        folder.display()
    ))
}
