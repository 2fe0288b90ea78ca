//! `coco query FILE [--query ATOM]... [--evidence ATOM=true|false]...`: exact probabilities at one point.
//!
//! Prints one line `ATOM: PROBABILITY` (12 decimals; 12 significant digits below 1e-6) per query instance,
//! in the order the queries appear (the instances of a non-ground query sorted by their text); with
//! `--format json`, one JSON array of `{"atom", "probability", "estimate_draws"}` objects with every digit
//! of each probability (Rust's shortest round-tripping form). Diagnostics go to stderr as for `coco check`;
//! warnings do not stop the answer, errors do (exit 1). `.pl` files are read the same way: a ProbLog program
//! in the supported fragment runs unchanged.

use crate::common::{parse_all_evidence, read_program, show_diagnostics, Failure};
use crate::output::{write, Outcome, Stream};
use coco_compiler::Flags;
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
    /// How to print the answers: text lines, or a JSON array with full precision.
    #[arg(long, value_enum, default_value_t = AnswerFormat::Text)]
    format: AnswerFormat,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
enum AnswerFormat {
    Text,
    Json,
}

/// The answers as a JSON array; a probability is a JSON number with all its digits (NaN is `null`).
fn answers_json(answers: &[query::Answer]) -> String {
    let values: Vec<serde_json::Value> = answers
        .iter()
        .map(|answer| {
            serde_json::json!({
                "atom": answer.atom,
                "probability": answer.probability,
                "estimate_draws": answer.estimate_samples,
            })
        })
        .collect();
    format!("{}\n", serde_json::Value::Array(values))
}

pub fn run(args: &QueryArgs) -> Result<Outcome, Failure> {
    let flags = Flags {
        queries: args.queries.clone(),
        evidence: parse_all_evidence(&args.evidence)?,
        ..Flags::default()
    };
    let sources = read_program(&args.file, &flags)?;
    let name = sources.name(FileId::default()).to_string();
    let request = QueryRequest {
        samples: Some(args.samples),
        seed: Some(args.seed),
        ..args.budget.request()?
    };
    let (compiled, diagnostics) = query::compile(&sources, &request);
    show_diagnostics(&diagnostics, &sources);
    let Some(compiled) = compiled else {
        return Ok(Outcome::InputErrors);
    };
    if compiled.queries.is_empty() {
        return Err(Failure::usage(format!(
            "'{name}' has no `query/1` directive and no --query was given (e.g. --query 'constitution(x, z)')"
        )));
    }
    match query::answer(&compiled) {
        Ok(answers) => {
            let out = match args.format {
                AnswerFormat::Json => answers_json(&answers),
                AnswerFormat::Text => answers.iter().map(|answer| format!("{answer}\n")).collect(),
            };
            write(Stream::Stdout, &out);
            Ok(Outcome::Success)
        }
        Err(diagnostic) => {
            show_diagnostics(&[*diagnostic], &sources);
            Ok(Outcome::InputErrors)
        }
    }
}
