//! `coco compile FILE -o OUT` writes the compiled program (`coco-program 1`: queries, evidence, inputs and
//! the `coco-circuit 1` circuit), and `coco emit --stage ground|circuit FILE` prints a stage's stable text
//! dump on stdout (the expected output of the compiler's data tests).

use crate::check::read_source;
use crate::output::{use_color, write, write_file_atomically, write_line, Outcome, Stream};
use crate::query::parse_evidence;
use coco_compiler::inference::CompiledProgram;
use coco_grammar::diagnostic::has_errors;
use coco_runtime::query::{self, QueryRequest};
use coco_runtime::render::render_text;
use std::path::PathBuf;

#[derive(Debug, clap::Args)]
pub struct CompileArgs {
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
}

#[derive(Debug, clap::Args)]
pub struct EmitArgs {
    /// Which stage to print.
    #[arg(long, value_enum)]
    stage: Stage,
    #[arg(value_name = "FILE")]
    file: PathBuf,
    /// A query atom; replaces the file's `query/1` directives. Repeatable.
    #[arg(long = "query", value_name = "ATOM")]
    queries: Vec<String>,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
enum Stage {
    Ground,
    Circuit,
}

/// Reads, checks and compiles; renders diagnostics; `None` when it could not.
fn compile(
    file: &std::path::Path,
    queries: &[String],
    evidence: &[String],
) -> Result<CompiledProgram, Outcome> {
    let name = file.display().to_string();
    let text = read_source(file).map_err(|reason| {
        write_line(
            Stream::Stderr,
            &format!("error: cannot read '{name}': {reason}"),
        );
        Outcome::Trouble
    })?;
    let mut request = QueryRequest {
        queries: queries.to_vec(),
        evidence: Vec::new(),
        ..QueryRequest::default()
    };
    for item in evidence {
        request
            .evidence
            .push(parse_evidence(item).map_err(|reason| {
                write_line(Stream::Stderr, &format!("error: {reason}"));
                Outcome::Trouble
            })?);
    }
    let (compiled, diagnostics) = query::compile(&text, &request).map_err(|reason| {
        write_line(Stream::Stderr, &format!("error: {reason}"));
        Outcome::Trouble
    })?;
    if !diagnostics.is_empty() {
        write(
            Stream::Stderr,
            &render_text(&diagnostics, &name, &text, use_color(Stream::Stderr)),
        );
    }
    match compiled {
        Some(compiled) if !has_errors(&diagnostics) => Ok(compiled),
        _ => Err(Outcome::InputErrors),
    }
}

pub fn run_compile(args: &CompileArgs) -> Outcome {
    let compiled = match compile(&args.file, &args.queries, &args.evidence) {
        Ok(compiled) => compiled,
        Err(outcome) => return outcome,
    };
    if compiled.samples.is_some() {
        write_line(
            Stream::Stderr,
            "error: this program needs Monte Carlo draws (warning W0404), which the circuit file cannot hold yet",
        );
        return Outcome::InputErrors;
    }
    if let Err(reason) = write_file_atomically(&args.output, compiled.to_text().as_bytes()) {
        write_line(
            Stream::Stderr,
            &format!("error: cannot write '{}': {reason}", args.output.display()),
        );
        return Outcome::Trouble;
    }
    write_line(
        Stream::Stderr,
        &format!(
            "compiled {} queries into {} circuit nodes ({} edges): {}",
            compiled.queries.len(),
            compiled.circuit.n_nodes(),
            compiled.circuit.n_edges(),
            args.output.display()
        ),
    );
    Outcome::Success
}

pub fn run_emit(args: &EmitArgs) -> Outcome {
    let compiled = match compile(&args.file, &args.queries, &[]) {
        Ok(compiled) => compiled,
        Err(outcome) => return outcome,
    };
    let text = match args.stage {
        Stage::Ground => compiled.ground_text.clone(),
        Stage::Circuit => compiled.circuit.dump(),
    };
    write(Stream::Stdout, &text);
    Outcome::Success
}
