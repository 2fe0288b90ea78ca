//! `coco experiment CONFIG.toml [--logs FOLDER] [--output FOLDER]`: the paper's flight experiment
//! (`coco_plan::experiment`): plans with the baseline and with CoCo at every speed and in the
//! dynamic-speed mode, flies each plan in simulation with recorded tracking errors, prints the table and
//! writes it with a path picture per plan to the output folder.

use crate::common::Failure;
use crate::output::{write_line, Outcome, Stream};
use crate::plan::plan_failure;
use coco_plan::experiment::{run as run_experiment, ExperimentConfig};
use std::path::PathBuf;

#[derive(Debug, clap::Args)]
pub struct ExperimentArgs {
    /// The experiment config (TOML); its paths are relative to it.
    #[arg(value_name = "CONFIG")]
    config: PathBuf,
    /// The flight-log folder (`<planner>-<speed>/*.csv`) instead of the config's `logs`.
    #[arg(long, value_name = "FOLDER")]
    logs: Option<PathBuf>,
    /// The output folder instead of the config's `output`.
    #[arg(long, value_name = "FOLDER")]
    output: Option<PathBuf>,
    /// A learned doubt model (`coco doubt fit`) for CoCo's calibration instead of the config's `doubt`.
    #[arg(long, value_name = "MODEL")]
    doubt: Option<PathBuf>,
    /// The model's other doubt features instead of the config's `theta`, e.g. controller=tuning_0.
    #[arg(long, value_name = "THETA")]
    theta: Option<String>,
}

pub fn run(args: &ExperimentArgs) -> Result<Outcome, Failure> {
    let name = args.config.display().to_string();
    let text = std::fs::read_to_string(&args.config)
        .map_err(|error| Failure::usage(format!("cannot read '{name}': {error}")))?;
    let mut config = ExperimentConfig::from_toml(&text, &name).map_err(plan_failure)?;
    let folder = args
        .config
        .parent()
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from("."));
    config.resolve(&folder);
    if let Some(logs) = &args.logs {
        config.logs = logs.clone();
    }
    if let Some(output) = &args.output {
        config.output = output.clone();
    }
    if let Some(model) = &args.doubt {
        config.doubt = Some(model.clone());
    }
    if let Some(theta) = &args.theta {
        config.theta = theta.clone();
    }
    if !config.logs.is_dir() {
        return Err(Failure::usage(format!(
            "the flight-log folder '{}' does not exist (give one with --logs)",
            config.logs.display()
        )));
    }
    let report = run_experiment(&config, None, &mut |line| crate::output::info_line(line))
        .map_err(plan_failure)?;
    write_line(Stream::Stdout, report.table().trim_end());
    crate::output::info_line(&format!(
        "calibration: {}; recorded cruising errors: {}; simulated tracking: {}; wrote {}",
        report.calibrator,
        report
            .n_recorded_errors
            .iter()
            .map(|(speed, count)| format!("{count} at {speed} m/s"))
            .collect::<Vec<_>>()
            .join(", "),
        report
            .tracking
            .iter()
            .map(|(speed, tracking)| format!("{speed} m/s {tracking}"))
            .collect::<Vec<_>>()
            .join(", "),
        config.output.join("table.txt").display()
    ));
    Ok(Outcome::Success)
}
