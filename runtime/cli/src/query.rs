//! `coco query FILE [--query ATOM]... [--evidence ATOM=true|false]...`: exact probabilities at one point.
//!
//! Prints one line `ATOM: PROBABILITY` (12 decimals; 12 significant digits below 1e-6) per query instance,
//! in the order the queries appear (the instances of a non-ground query sorted by their text). `--format json` prints one JSON array of
//! `{"query", "probability", "monte_carlo_draws"}` objects instead, the probability at full precision
//! (the shortest decimal that reads back as the same f64). `-o FILE` writes the answers to FILE (through
//! the atomic writer, so a failed run leaves no half-written file) instead of stdout. Diagnostics go to stderr as for `coco check`;
//! warnings do not stop the answer, errors do (exit 1). `.pl` files are read the same way: a ProbLog program
//! in the supported fragment runs unchanged.

use crate::common::{read_with_flags, show_diagnostics, shown, Failure};
use crate::output::{write, Outcome, Stream};
use coco_eval::atomic::write_file_atomically;
use coco_eval::query::{self, QueryRequest};
use coco_grammar::FileId;
use std::path::PathBuf;

#[derive(Debug, clap::Args)]
pub struct QueryArgs {
    /// The program (`.coco` or ProbLog `.pl`).
    #[arg(value_name = "FILE")]
    file: PathBuf,
    /// A query atom; when given, replaces the file's `query/1` directives. Repeatable.
    #[arg(long = "query", value_name = "ATOM")]
    queries: Vec<String>,
    /// Evidence `ATOM=true` or `ATOM=false`, added to the file's. Repeatable.
    #[arg(long = "evidence", value_name = "ATOM=BOOL")]
    evidence: Vec<String>,
    /// Draws of the Monte Carlo fallback, for comparisons with no exact form.
    #[arg(long, value_name = "N", default_value_t = 10_000)]
    samples: usize,
    /// Seed of the Monte Carlo fallback.
    #[arg(long, value_name = "S", default_value_t = 0)]
    seed: u64,
    #[command(flatten)]
    budget: crate::budget::BudgetArgs,
    /// `text`: `ATOM: PROBABILITY` lines at 12 decimals; `json`: one array, full precision.
    #[arg(long, value_enum, default_value_t = AnswerFormat::Text)]
    format: AnswerFormat,
    /// Write the answers to this file (atomically) instead of stdout.
    #[arg(short, long, value_name = "FILE")]
    output: Option<PathBuf>,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
enum AnswerFormat {
    Text,
    Json,
}

/// The answers as the chosen format's text.
fn format_answers(answers: &[query::Answer], format: AnswerFormat) -> String {
    match format {
        AnswerFormat::Text => answers.iter().map(|answer| format!("{answer}\n")).collect(),
        AnswerFormat::Json => {
            let records: Vec<serde_json::Value> = answers
                .iter()
                .map(|answer| {
                    serde_json::json!({
                        "query": answer.atom,
                        // serde_json writes an f64 as the shortest text that reads back exactly;
                        // a NaN (impossible evidence is an error before this) would become null.
                        "probability": answer.probability,
                        "monte_carlo_draws": answer.estimate_samples,
                    })
                })
                .collect();
            let mut text = serde_json::to_string_pretty(&records).unwrap_or_default();
            text.push('\n');
            text
        }
    }
}

pub fn run(args: &QueryArgs) -> Result<Outcome, Failure> {
    let sources = read_with_flags(&args.file, &args.queries, &args.evidence)?;
    let name = sources.name(FileId::default()).to_string();
    let request = QueryRequest {
        samples: Some(args.samples),
        seed: Some(args.seed),
        ..args.budget.request()?
    };
    let label = format!("compiling {}", args.file.display());
    let compiled = crate::progress::while_running(&label, || query::compile(&sources, &request));
    let Some(compiled) = shown(compiled, &sources) else {
        return Ok(Outcome::InputErrors);
    };
    if compiled.queries.is_empty() {
        return Err(Failure::usage(format!(
            "'{name}' has no `query/1` directive and no --query was given (e.g. --query 'constitution(x, z)')"
        )));
    }
    match query::answer(&compiled) {
        Ok(answers) => {
            let text = format_answers(&answers, args.format);
            match &args.output {
                None => write(Stream::Stdout, &text),
                Some(path) => write_file_atomically(path, text.as_bytes()).map_err(|reason| {
                    Failure::usage(format!("cannot write '{}': {reason}", path.display()))
                })?,
            }
            Ok(Outcome::Success)
        }
        Err(diagnostic) => {
            show_diagnostics(&[*diagnostic], &sources);
            Ok(Outcome::InputErrors)
        }
    }
}
