//! `coco compile FILE -o OUT` writes the compiled program (`coco-program 1`: queries, evidence, inputs and
//! the `coco-circuit 1` circuit), and `coco emit --stage ground|circuit FILE` prints a stage's stable text
//! dump on stdout (the expected output of the compiler's data tests).

use crate::budget::BudgetArgs;
use crate::common::{read_with_flags, show_diagnostics, shown, Failure};
use crate::output::{write, Outcome, Stream};
use coco_compiler::CompiledProgram;
use coco_eval::atomic::write_file_atomically;
use coco_eval::query::{self, QueryRequest};
use std::path::PathBuf;

#[derive(Debug, clap::Args)]
pub struct CompileArgs {
    /// The program to compile (`.coco` or ProbLog `.pl`).
    #[arg(value_name = "FILE")]
    file: PathBuf,
    /// Where to write the compiled program.
    #[arg(short = 'o', long = "output", value_name = "OUT")]
    output: PathBuf,
    /// A query atom; replaces the file's `query/1` directives. Repeatable.
    #[arg(long = "query", value_name = "ATOM")]
    queries: Vec<String>,
    /// Evidence `ATOM=true|false`. Repeatable.
    #[arg(long = "evidence", value_name = "ATOM=BOOL")]
    evidence: Vec<String>,
    /// Draws of the Monte Carlo fallback, for comparisons with no exact form (saved in the file).
    #[arg(long, value_name = "N", default_value_t = 10_000)]
    samples: usize,
    /// Seed of the Monte Carlo fallback (saved in the file).
    #[arg(long, value_name = "S", default_value_t = 0)]
    seed: u64,
    #[command(flatten)]
    budget: BudgetArgs,
}

#[derive(Debug, clap::Args)]
pub struct EmitArgs {
    /// Which stage to print.
    #[arg(long, value_enum)]
    stage: Stage,
    /// The program (`.coco` or ProbLog `.pl`).
    #[arg(value_name = "FILE")]
    file: PathBuf,
    /// A query atom; replaces the file's `query/1` directives. Repeatable.
    #[arg(long = "query", value_name = "ATOM")]
    queries: Vec<String>,
    #[command(flatten)]
    budget: BudgetArgs,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
enum Stage {
    Ground,
    Circuit,
}

/// Reads, checks and compiles, showing the diagnostics; `Ok(None)` when the program has errors.
fn compile(
    file: &std::path::Path,
    queries: &[String],
    evidence: &[String],
    request: &QueryRequest,
) -> Result<Option<CompiledProgram>, Failure> {
    let sources = read_with_flags(file, queries, evidence)?;
    let label = format!("compiling {}", file.display());
    let compiled = crate::progress::while_running(&label, || query::compile(&sources, request));
    Ok(shown(compiled, &sources))
}

pub fn run_compile(args: &CompileArgs) -> Result<Outcome, Failure> {
    if args.samples == 0 {
        return Err(Failure::usage("--samples must be at least 1"));
    }
    let request = QueryRequest {
        samples: Some(args.samples),
        seed: Some(args.seed),
        ..args.budget.request()?
    };
    let Some(compiled) = compile(&args.file, &args.queries, &args.evidence, &request)? else {
        return Ok(Outcome::InputErrors);
    };
    // Without per-cell inputs the evidence has one probability; a circuit for impossible evidence would
    // only give NaN later, so it is E0403 now, as `coco query` says.
    if compiled.inputs.is_empty() && compiled.evidence_root.is_some() {
        if let Err(diagnostic) = query::answer(&compiled) {
            if diagnostic.code == coco_grammar::Code::ImpossibleEvidence {
                let sources = coco_grammar::SourceMap::single(args.file.display().to_string(), "");
                show_diagnostics(&[*diagnostic], &sources);
                return Ok(Outcome::InputErrors);
            }
        }
    }
    write_file_atomically(&args.output, compiled.to_text().as_bytes()).map_err(|reason| {
        Failure::usage(format!(
            "cannot write '{}': {reason}",
            args.output.display()
        ))
    })?;
    crate::output::info_line(&format!(
        "compiled {} queries into {} circuit nodes ({} edges): {}",
        compiled.queries.len(),
        compiled.circuit.n_nodes(),
        compiled.circuit.n_edges(),
        args.output.display()
    ));
    Ok(Outcome::Success)
}

pub fn run_emit(args: &EmitArgs) -> Result<Outcome, Failure> {
    let request = args.budget.request()?;
    let Some(compiled) = compile(&args.file, &args.queries, &[], &request)? else {
        return Ok(Outcome::InputErrors);
    };
    let text = match args.stage {
        Stage::Ground => compiled.ground_text.clone(),
        Stage::Circuit => compiled.circuit.dump(),
    };
    write(Stream::Stdout, &text);
    Ok(Outcome::Success)
}
