//! `coco doubt fit|show|sample|score` and the `--doubt` flags of `coco eval`: flag parsing only; the work
//! is done by `coco_doubt::commands`. Every failure is a message and an exit code: 1 for bad input (logs,
//! schema mismatches, model files), 2 for usage and IO problems.

use crate::common::Failure;
use crate::output::{write, Outcome, Stream};
use coco_doubt::calibrate::{CalibrationConfig, Method, Outside, Prepared, Raster};
use coco_doubt::commands::{self, FitOptions, ShowOptions};
use coco_doubt::flow::FlowShape;
use coco_doubt::train::TrainConfig;
use coco_doubt::{DoubtError, ModelKind, OutOfDomain, Theta};
use std::path::PathBuf;

#[derive(Debug, clap::Args)]
pub struct DoubtArgs {
    #[command(subcommand)]
    command: DoubtCommand,
}

#[derive(Debug, clap::Subcommand)]
enum DoubtCommand {
    /// Train a doubt model on flight logs (CSV files or folders of them) for a program's doubt features.
    Fit(FitArgs),
    /// Draw the density of a model over a grid of speeds (rows) and headings (columns) as a PNG.
    Show(ShowArgs),
    /// Write samples of a model's error for one theta as CSV (errorX,errorY).
    Sample(SampleArgs),
    /// Mean log-likelihood of flight logs under a model, overall and per commanded speed.
    Score(ScoreArgs),
    /// Write synthetic flight logs (a drone tracking a figure-eight) in the testbed's CSV layout.
    Simulate(SimulateArgs),
}

#[derive(Debug, clap::Args)]
struct SimulateArgs {
    #[arg(long, value_delimiter = ',', default_value = "0.2,0.5,1.0")]
    speeds: Vec<f64>,
    #[arg(long, default_value_t = 1)]
    flights: usize,
    #[arg(long, default_value_t = 40.0)]
    seconds: f64,
    /// Folder name prefix: flights go to OUT/PREFIX-SPEED/K.csv.
    #[arg(long, default_value = "sim")]
    prefix: String,
    #[arg(long, default_value_t = 0)]
    seed: u64,
    #[arg(short, long, value_name = "OUT")]
    output: PathBuf,
}

/// How logs map to doubt features.
#[derive(Debug, clap::Args)]
struct LogArgs {
    /// TOML file mapping log columns and folder names to doubt features.
    #[arg(long, value_name = "TOML")]
    map_config: Option<PathBuf>,
    /// Constant feature values for every log, e.g. controller=tuning_0 (win over the mapping file).
    #[arg(long = "feature", value_name = "NAME=VALUE")]
    features: Vec<String>,
    /// Skip bad rows (counted) instead of failing at the first.
    #[arg(long)]
    skip_bad_rows: bool,
    /// A log ends at its first error longer than this (metres), e.g. after a collision.
    #[arg(long, value_name = "METRES")]
    max_error: Option<f64>,
}

impl LogArgs {
    fn options(&self) -> coco_doubt::logs::LogOptions {
        coco_doubt::logs::LogOptions {
            skip_bad_rows: self.skip_bad_rows,
            max_error: self.max_error,
        }
    }
}

#[derive(Debug, clap::Args)]
struct FitArgs {
    /// Flight logs: CSV files or folders (read recursively).
    #[arg(value_name = "LOGS", required = true)]
    logs: Vec<PathBuf>,
    /// The constitution whose doubt_feature declarations give the context.
    #[arg(long, value_name = "FILE")]
    program: PathBuf,
    /// flow (the paper's masked autoregressive flow) or gaussian (the baseline).
    #[arg(long, default_value = "flow")]
    model: String,
    #[command(flatten)]
    log_args: LogArgs,
    #[arg(long, default_value_t = 200)]
    epochs: usize,
    #[arg(long, default_value_t = 256)]
    batch_size: usize,
    #[arg(long, default_value_t = 1e-3)]
    learning_rate: f64,
    /// Epochs without a better validation score before stopping.
    #[arg(long, default_value_t = 15)]
    patience: usize,
    /// Fraction of flights (or rows, with fewer than 5 logs) held out for validation.
    #[arg(long, default_value_t = 0.2)]
    validation: f64,
    #[arg(long, default_value_t = 5)]
    layers: usize,
    #[arg(long, default_value_t = 100)]
    hidden: usize,
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// The axes the errors are modelled in: heading ([along, cross] of the `heading` feature; the default
    /// when the program declares one) or world (the map's x and y).
    #[arg(long, value_name = "FRAME", value_parser = ["heading", "world"])]
    frame: Option<String>,
    /// Output model file (safetensors); the loss curve goes beside it as NAME.loss.png.
    #[arg(short, long, value_name = "OUT")]
    output: PathBuf,
}

#[derive(Debug, clap::Args)]
struct ShowArgs {
    /// The doubt model file (safetensors, from `coco doubt fit`).
    #[arg(value_name = "MODEL")]
    model: PathBuf,
    /// Feature values, e.g. controller=tuning_0 (speed and heading vary over the panels).
    #[arg(long, default_value = "")]
    theta: String,
    #[arg(long, value_delimiter = ',', default_value = "0.2,0.5,1.0")]
    speeds: Vec<f64>,
    /// Headings of the columns (default: four spread over the declared range).
    #[arg(long, value_delimiter = ',')]
    headings: Vec<f64>,
    /// Half-width of each panel, metres of error.
    #[arg(long, default_value_t = 1.0)]
    extent: f64,
    #[arg(long, default_value_t = 160)]
    panel_pixels: usize,
    /// Clamp out-of-range feature values (with a warning) instead of failing.
    #[arg(long)]
    clamp_theta: bool,
    #[arg(short, long, value_name = "OUT")]
    output: PathBuf,
}

#[derive(Debug, clap::Args)]
struct SampleArgs {
    /// The doubt model file (safetensors, from `coco doubt fit`).
    #[arg(value_name = "MODEL")]
    model: PathBuf,
    #[arg(long)]
    theta: String,
    #[arg(short, default_value_t = 1000)]
    n: usize,
    #[arg(long, default_value_t = 0)]
    seed: u64,
    #[arg(long)]
    clamp_theta: bool,
    #[arg(short, long, value_name = "OUT")]
    output: PathBuf,
}

#[derive(Debug, clap::Args)]
struct ScoreArgs {
    /// The doubt model file (safetensors, from `coco doubt fit`).
    #[arg(value_name = "MODEL")]
    model: PathBuf,
    /// Flight logs to score: CSV files or folders (read recursively).
    #[arg(value_name = "LOGS", required = true)]
    logs: Vec<PathBuf>,
    #[command(flatten)]
    log_args: LogArgs,
}

/// The `--doubt` flags of `coco eval`.
#[derive(Debug, clap::Args)]
pub struct DoubtEvalArgs {
    /// A doubt model (from `coco doubt fit`): the landscape becomes P_theta(C | x) = E_e[P(C | x + e)].
    #[arg(long, value_name = "MODEL")]
    doubt: Option<PathBuf>,
    /// The doubt features, e.g. controller=tuning_0,velocity=1.0,heading=0.
    #[arg(long, value_name = "THETA", requires = "doubt")]
    theta: Option<String>,
    /// fft (deterministic convolution) or mc (Monte Carlo).
    #[arg(long, default_value = "fft", requires = "doubt", value_parser = ["fft", "mc"])]
    doubt_method: String,
    /// Samples per cell for --doubt-method mc.
    #[arg(long, default_value_t = 100, requires = "doubt")]
    doubt_samples: usize,
    /// Kernel mass the fft method may cut at its border.
    #[arg(long, default_value_t = 1e-3, requires = "doubt")]
    doubt_tolerance: f64,
    /// Compliance assumed off the grid (default: the landscape's border value).
    #[arg(long, value_name = "P", requires = "doubt")]
    outside: Option<f64>,
    /// Clamp out-of-range theta values (with a warning) instead of failing.
    #[arg(long, requires = "doubt")]
    clamp_theta: bool,
}

impl DoubtEvalArgs {
    pub fn is_off(&self) -> bool {
        self.doubt.is_none()
    }
}

/// Usage and IO problems exit 2, bad input (logs, schemas, model files) exits 1.
fn fail(error: DoubtError) -> Failure {
    match error {
        DoubtError::Usage(_) | DoubtError::Io { .. } => Failure::usage(error.to_string()),
        _ => Failure::input(error.to_string()),
    }
}

fn out_of_domain(clamp: bool) -> OutOfDomain {
    if clamp {
        OutOfDomain::Clamp
    } else {
        OutOfDomain::Error
    }
}

fn constants(args: &LogArgs) -> Result<Theta, DoubtError> {
    Theta::parse(&args.features.join(","))
}

pub fn run(args: &DoubtArgs) -> Result<Outcome, Failure> {
    let result = match &args.command {
        DoubtCommand::Fit(fit) => run_fit(fit),
        DoubtCommand::Show(show) => commands::run_show(&ShowOptions {
            model: show.model.clone(),
            theta: match Theta::parse(&show.theta) {
                Ok(theta) => theta,
                Err(error) => return Err(fail(error)),
            },
            speeds: show.speeds.clone(),
            headings: show.headings.clone(),
            extent: show.extent,
            panel_pixels: show.panel_pixels,
            output: show.output.clone(),
            out_of_domain: out_of_domain(show.clamp_theta),
        }),
        DoubtCommand::Sample(sample) => Theta::parse(&sample.theta).and_then(|theta| {
            commands::run_sample(
                &sample.model,
                &theta,
                sample.n,
                sample.seed,
                out_of_domain(sample.clamp_theta),
                &sample.output,
            )
        }),
        DoubtCommand::Score(score) => constants(&score.log_args).and_then(|theta| {
            commands::run_score(
                &score.model,
                &score.logs,
                score.log_args.map_config.as_deref(),
                &theta,
                score.log_args.options(),
            )
            .map(|report| report.render())
        }),
        DoubtCommand::Simulate(simulate) => commands::run_simulate(
            &simulate.output,
            &simulate.prefix,
            &simulate.speeds,
            simulate.flights,
            simulate.seconds,
            simulate.seed,
        ),
    };
    let text = result.map_err(fail)?;
    // `score` prints its result; the others describe the files they wrote (the epochs of a fit, the
    // panels of a picture), which `--quiet` leaves out but for their warnings.
    if matches!(args.command, DoubtCommand::Score(_)) || !crate::output::quiet() {
        write(Stream::Stdout, &text);
    } else {
        for line in text.lines().filter(|line| line.starts_with("warning:")) {
            crate::output::write_line(Stream::Stderr, line);
        }
    }
    Ok(Outcome::Success)
}

fn run_fit(args: &FitArgs) -> Result<String, DoubtError> {
    let kind = ModelKind::parse(&args.model)?;
    commands::run_fit(&FitOptions {
        logs: args.logs.clone(),
        program: args.program.clone(),
        mapping_file: args.log_args.map_config.clone(),
        constants: constants(&args.log_args)?,
        skip_bad_rows: args.log_args.skip_bad_rows,
        max_error: args.log_args.max_error,
        output: args.output.clone(),
        config: TrainConfig {
            kind,
            shape: FlowShape {
                n_layers: args.layers,
                hidden: args.hidden,
                n_blocks: 2,
            },
            max_epochs: args.epochs,
            batch_size: args.batch_size,
            learning_rate: args.learning_rate,
            validation_fraction: args.validation,
            patience: args.patience,
            seed: args.seed,
            frame: coco_doubt::frame::ErrorFrame::World,
        },
        frame: args
            .frame
            .as_deref()
            .map(coco_doubt::frame::ErrorFrame::parse)
            .transpose()?,
        progress: crate::progress::bar(args.epochs as u64, "training", "epochs", false),
    })
}

/// A calibrated landscape and the message for stderr.
pub type Calibration = (Vec<f64>, String);

/// `--doubt` read and checked before the landscape is evaluated: the model at its theta (checked against
/// the program's doubt features) and the calibration's settings.
pub struct DoubtEval {
    model: commands::ModelAtTheta,
    config: CalibrationConfig,
    model_path: PathBuf,
    theta_text: String,
}

/// Reads the `--doubt` flags and the model; `Ok(None)` when no model was given.
pub fn load_doubt(args: &DoubtEvalArgs, program_text: &str) -> Result<Option<DoubtEval>, Failure> {
    let Some(model_path) = &args.doubt else {
        return Ok(None);
    };
    let to_failure = fail;
    let Some(theta_text) = &args.theta else {
        return Err(Failure::usage(
            "--doubt needs --theta (e.g. controller=tuning_0,velocity=1.0,heading=0)".to_string(),
        ));
    };
    let theta = Theta::parse(theta_text).map_err(to_failure)?;
    let method = Method::parse(&args.doubt_method, args.doubt_samples).map_err(to_failure)?;
    let outside = match args.outside {
        None => Outside::Border,
        Some(value) if (0.0..=1.0).contains(&value) => Outside::Value(value),
        Some(value) => {
            return Err(Failure::usage(format!(
                "--outside {value} is not a probability in [0, 1]"
            )))
        }
    };
    if !(args.doubt_tolerance > 0.0 && args.doubt_tolerance < 1.0) {
        return Err(Failure::usage(
            "--doubt-tolerance must be in (0, 1)".to_string(),
        ));
    }
    let config = CalibrationConfig {
        method,
        outside,
        tolerance: args.doubt_tolerance,
        seed: 0,
    };
    let model = commands::ModelAtTheta::load(
        program_text,
        model_path,
        &theta,
        out_of_domain(args.clamp_theta),
    )
    .map_err(to_failure)?;
    Ok(Some(DoubtEval {
        model,
        config,
        model_path: model_path.clone(),
        theta_text: theta_text.clone(),
    }))
}

impl DoubtEval {
    /// The calibration of `grid` (its FFT kernel built; see `Prepared::estimated_bytes`).
    pub fn prepare(&self, grid: &coco_eval::grid::Grid) -> Result<Prepared<'_>, Failure> {
        self.model
            .prepare(
                [grid.n_x, grid.n_y],
                [grid.cell_width(), grid.cell_height()],
                &self.config,
            )
            .map_err(fail)
    }

    /// The calibrated landscape, and the message for stderr (the theta warnings, then a summary line).
    pub fn apply(
        &self,
        prepared: &Prepared<'_>,
        raster: Raster<'_>,
    ) -> Result<Calibration, Failure> {
        let start = std::time::Instant::now();
        let calibrated = prepared.apply(raster).map_err(fail)?;
        let mut message: String = self
            .model
            .warnings
            .iter()
            .map(|warning| format!("warning: {warning}\n"))
            .collect();
        let seconds = start.elapsed().as_secs_f64();
        let (model_path, theta_text) = (self.model_path.display(), &self.theta_text);
        match self.config.method {
            Method::Fft => message.push_str(&format!(
                "doubt: {model_path} with theta {theta_text}, fft kernel {}x{} cells (mass on the evaluated box {:.4}), {seconds:.3} s",
                calibrated.kernel_size.0,
                calibrated.kernel_size.1,
                calibrated.kernel_mass
            )),
            Method::MonteCarlo { samples } => {
                let max_error = calibrated.standard_error.as_ref().map(|errors| errors.iter().cloned().fold(0.0, f64::max)).unwrap_or(0.0);
                message.push_str(&format!(
                    "doubt: {model_path} with theta {theta_text}, Monte Carlo with {samples} samples (largest standard error {max_error:.4}), {seconds:.3} s"
                ))
            }
        }
        Ok((calibrated.values, message))
    }
}
