//! `coco query FILE [--query ATOM]... [--evidence ATOM=true|false]...`: exact probabilities at one point.
//!
//! Prints one line `ATOM: PROBABILITY` (12 decimals) per query instance, in the order the queries appear
//! (the instances of a non-ground query sorted by their text). Diagnostics go to stderr as for `coco check`;
//! warnings do not stop the answer, errors do (exit 1). `.pl` files are read the same way: a ProbLog program
//! in the supported fragment runs unchanged.

use crate::check::read_source;
use crate::output::{use_color, write, write_line, Outcome, Stream};
use coco_grammar::diagnostic::has_errors;
use coco_runtime::query::{self, QueryRequest};
use coco_runtime::render::render_text;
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
}

/// `calls(john)=true` -> (`calls(john)`, true).
pub(crate) fn parse_evidence(text: &str) -> Result<(String, bool), String> {
    let Some((atom, value)) = text.rsplit_once('=') else {
        return Err(format!(
            "evidence `{text}` must be written ATOM=true or ATOM=false"
        ));
    };
    match value.trim() {
        "true" => Ok((atom.trim().to_string(), true)),
        "false" => Ok((atom.trim().to_string(), false)),
        other => Err(format!(
            "evidence value `{other}` must be `true` or `false`"
        )),
    }
}

pub fn run(args: &QueryArgs) -> Outcome {
    let name = args.file.display().to_string();
    let text = match read_source(&args.file) {
        Ok(text) => text,
        Err(reason) => {
            write_line(
                Stream::Stderr,
                &format!("error: cannot read '{name}': {reason}"),
            );
            return Outcome::Trouble;
        }
    };
    let mut request = QueryRequest {
        queries: args.queries.clone(),
        evidence: Vec::new(),
        samples: Some(args.samples),
        seed: Some(args.seed),
    };
    for evidence in &args.evidence {
        match parse_evidence(evidence) {
            Ok(pair) => request.evidence.push(pair),
            Err(reason) => {
                write_line(Stream::Stderr, &format!("error: {reason}"));
                return Outcome::Trouble;
            }
        }
    }
    let color = use_color(Stream::Stderr);
    let (compiled, diagnostics) = match query::compile(&text, &request) {
        Ok(result) => result,
        Err(reason) => {
            write_line(Stream::Stderr, &format!("error: {reason}"));
            return Outcome::Trouble;
        }
    };
    if !diagnostics.is_empty() {
        write(
            Stream::Stderr,
            &render_text(&diagnostics, &name, &text, color),
        );
    }
    let Some(compiled) = compiled.filter(|_| !has_errors(&diagnostics)) else {
        return Outcome::InputErrors;
    };
    if compiled.queries.is_empty() {
        write_line(
            Stream::Stderr,
            &format!(
                "error: '{name}' has no `query/1` directive and no --query was given (e.g. --query 'constitution(x, z)')"
            ),
        );
        return Outcome::Trouble;
    }
    match query::answer(&compiled) {
        Ok(answers) => {
            let mut out = String::new();
            for answer in answers {
                out.push_str(&format!("{answer}\n"));
            }
            write(Stream::Stdout, &out);
            Outcome::Success
        }
        Err(diagnostic) => {
            write(
                Stream::Stderr,
                &render_text(&[*diagnostic], &name, &text, color),
            );
            Outcome::InputErrors
        }
    }
}
