//! The `coco` command: a thin dispatcher from the command line (clap derive) to one module per subcommand.
//!
//! Exit codes are the same for every subcommand: 0 when the job succeeded, 1 when the input has errors (or
//! warnings under `--deny-warnings`), 2 for usage and IO problems (clap's own usage errors already exit 2),
//! and 3 from `coco validate --threshold T` when compliance dropped below T along the track; 130 and 143
//! after SIGINT and SIGTERM, with the output files being written removed.
//! Nothing here panics on any input: every failure becomes a message on stderr and an exit code.

mod budget;
mod check;
mod common;
mod compile;
mod doubt;
mod eval;
mod experiment;
mod explain;
mod lsp;
mod merge;
mod mpe;
mod output;
mod picture;
mod plan;
mod progress;
mod query;
mod repl;
mod sample;
mod starmap;
mod tile;
mod validate;

use clap::{CommandFactory, Parser, Subcommand};
use std::process::ExitCode;

/// CoCo: check, compile and evaluate constitutions (probabilistic logic programs for agents under doubt).
#[derive(Debug, Parser)]
#[command(name = "coco", version, about)]
struct Cli {
    /// No progress bars, summaries or timings (results, warnings and errors still print).
    #[arg(short, long, global = true)]
    quiet: bool,
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Parse and check constitution files, reporting every problem with its source location.
    Check(check::CheckArgs),
    /// Exact probabilities of the queries at one point (ProbLog `.pl` files run unchanged).
    Query(query::QueryArgs),
    /// The most probable explanation of the evidence: the likeliest world's choices (ProbLog's `mpe`).
    Mpe(mpe::MpeArgs),
    /// Seeded possible worlds: the query atoms true in each (ProbLog's `sample`).
    Sample(sample::SampleArgs),
    /// An interactive session: load a program, add clauses, ask queries.
    Repl(repl::ReplArgs),
    /// Compile a program into an arithmetic circuit file (`coco-program 1`).
    Compile(compile::CompileArgs),
    /// Print a compiler stage as stable text: the relevant ground program or the circuit.
    Emit(compile::EmitArgs),
    /// Run the language server on stdin/stdout (for editors: diagnostics, hover, definition, completion).
    Lsp(lsp::LspArgs),
    /// Explain an answer: the query broken down through its rules, the most probable proof, the costliest literal.
    Explain(explain::ExplainArgs),
    /// Evaluate the compliance landscape P(constitution | x) over a grid of a map into .npy/.tif/.csv/.png.
    Eval(eval::EvalArgs),
    /// Stitch the tiles of `coco eval --tile I/N` into one landscape (.npy/.tif/.csv/.png).
    Merge(merge::MergeArgs),
    /// Sample a StaR Map of a map and save it (`.star`) so repeated evaluations skip the sampling.
    Starmap(starmap::StarmapArgs),
    /// Print a shell completion script: `coco completions bash > /etc/bash_completion.d/coco`.
    Completions {
        /// The shell to complete for.
        #[arg(value_enum)]
        shell: clap_complete::Shell,
    },
    /// Print the man page (roff): `coco man > coco.1`.
    Man,
    /// Plan a path over (x, y, v) through the constitution's landscapes (A*), as CSV/GeoJSON/PNG.
    Plan(plan::PlanArgs),
    /// The instantaneous compliance P(C_t) along a flown or planned track (exit 3 below --threshold).
    Validate(validate::ValidateArgs),
    /// The paper's flight experiment from a TOML config: plans, simulated flights, the crash table.
    Experiment(experiment::ExperimentArgs),
    /// Learn and inspect doubt models: error densities of the agent from its flight logs.
    Doubt(doubt::DoubtArgs),
}

/// On SIGINT or SIGTERM (outside the REPL), remove the output files being written and exit 130 or 143,
/// the shells' codes for those signals, so an interrupted run leaves no hidden temporary file behind.
fn clean_up_on_signals() {
    use signal_hook::consts::{SIGINT, SIGTERM};
    let Ok(mut signals) = signal_hook::iterator::Signals::new([SIGINT, SIGTERM]) else {
        return;
    };
    std::thread::spawn(move || {
        if let Some(signal) = signals.forever().next() {
            coco_eval::atomic::remove_temporary_files();
            std::process::exit(128 + signal);
        }
    });
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    output::set_quiet(cli.quiet);
    if !matches!(
        cli.command,
        Command::Repl(_) | Command::Lsp(_) | Command::Completions { .. } | Command::Man
    ) {
        clean_up_on_signals();
    }
    let result = match cli.command {
        Command::Completions { shell } => {
            let mut command = Cli::command();
            let mut out = Vec::new();
            clap_complete::generate(shell, &mut command, "coco", &mut out);
            output::write(output::Stream::Stdout, &String::from_utf8_lossy(&out));
            Ok(output::Outcome::Success)
        }
        Command::Man => {
            let mut out = Vec::new();
            match clap_mangen::Man::new(Cli::command()).render(&mut out) {
                Ok(()) => {
                    output::write(output::Stream::Stdout, &String::from_utf8_lossy(&out));
                    Ok(output::Outcome::Success)
                }
                Err(error) => Err(common::Failure::usage(format!(
                    "cannot render the man page: {error}"
                ))),
            }
        }
        Command::Check(args) => check::run(&args),
        Command::Query(args) => query::run(&args),
        Command::Mpe(args) => mpe::run(&args),
        Command::Sample(args) => sample::run(&args),
        Command::Repl(args) => repl::run(&args),
        Command::Compile(args) => compile::run_compile(&args),
        Command::Emit(args) => compile::run_emit(&args),
        Command::Lsp(args) => Ok(lsp::run(&args)),
        Command::Eval(args) => eval::run(&args),
        Command::Explain(args) => explain::run(&args),
        Command::Merge(args) => merge::run(&args),
        Command::Starmap(args) => starmap::run(&args),
        Command::Plan(args) => plan::run(&args),
        Command::Validate(args) => validate::run(&args),
        Command::Experiment(args) => experiment::run(&args),
        Command::Doubt(args) => doubt::run(&args),
    };
    match result {
        Ok(outcome) => outcome.exit_code(),
        Err(failure) => failure.report().exit_code(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every positional argument of every (sub)subcommand says in `--help` what it is.
    #[test]
    fn every_positional_argument_is_described() {
        fn walk(command: &clap::Command, path: &str, missing: &mut Vec<String>) {
            for argument in command.get_positionals() {
                if argument.get_help().is_none() {
                    missing.push(format!("{path} <{}>", argument.get_id()));
                }
            }
            for sub in command.get_subcommands() {
                walk(sub, &format!("{path} {}", sub.get_name()), missing);
            }
        }
        let mut missing = Vec::new();
        walk(&Cli::command(), "coco", &mut missing);
        assert!(
            missing.is_empty(),
            "positional arguments without help: {missing:?}"
        );
    }
}
