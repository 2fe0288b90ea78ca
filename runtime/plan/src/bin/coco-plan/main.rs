//! `coco-plan`: the planner's subcommands (`plan`, `validate`, `experiment`) until the `coco` binary
//! moves into its own crate (issue 8) and can depend on coco-plan; each subcommand is one thin file that
//! moves there unchanged.
//!
//! Exit codes: 0 success; 1 a problem with the input (a program with errors, a start in a forbidden
//! cell, no path, a malformed track); 2 usage and IO problems; 3 (`validate --threshold`) compliance
//! dropped below the threshold somewhere along the track.

mod common;
mod experiment;
mod plan;
mod validate;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

/// Constitutional control: plan through compliance landscapes, validate tracks, run the flight experiment.
#[derive(Debug, Parser)]
#[command(name = "coco-plan", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Plan a path over (x, y, v) through the constitution's landscapes (A*).
    Plan(plan::PlanArgs),
    /// The instantaneous compliance P(C_t) along a flown or planned track.
    Validate(validate::ValidateArgs),
    /// The paper's flight experiment from a TOML config.
    Experiment(experiment::ExperimentArgs),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let code = match cli.command {
        Command::Plan(args) => plan::run(&args),
        Command::Validate(args) => validate::run(&args),
        Command::Experiment(args) => experiment::run(&args),
    };
    ExitCode::from(code)
}
