//! `coco mpe FILE [--evidence ATOM=BOOL]...`: the most probable explanation of the evidence, ProbLog's
//! `mpe` mode.
//!
//! The compiler searches the assignments of the program's probabilistic choices exactly (branch and bound,
//! `coco_compiler::most_probable_explanation`) for the most probable world where the evidence holds, and
//! this prints its choices, one line each (`burglary`, `\+earthquake`, the chosen head of an annotated
//! disjunction), then `% Probability: P`, the probability of that world, as ProbLog prints it.

use crate::common::{check_program, read_with_flags, shown, Failure};
use crate::output::{write, Outcome, Stream};
use std::path::PathBuf;

#[derive(Debug, clap::Args)]
pub struct MpeArgs {
    /// The program (`.coco` or ProbLog `.pl`).
    #[arg(value_name = "FILE")]
    file: PathBuf,
    /// Evidence `ATOM=true` or `ATOM=false`, added to the file's. Repeatable.
    #[arg(long = "evidence", value_name = "ATOM=BOOL")]
    evidence: Vec<String>,
}

pub fn run(args: &MpeArgs) -> Result<Outcome, Failure> {
    let sources = read_with_flags(&args.file, &[], &args.evidence)?;
    let Some(checked) = check_program(&sources) else {
        return Ok(Outcome::InputErrors);
    };
    let Some(explanation) = shown(coco_compiler::most_probable_explanation(&checked), &sources)
    else {
        return Ok(Outcome::InputErrors);
    };
    let mut text: String = explanation
        .choices
        .iter()
        .map(|choice| format!("{choice}\n"))
        .collect();
    text.push_str(&format!(
        "% Probability: {}\n",
        coco_eval::query::format_probability(explanation.probability)
    ));
    write(Stream::Stdout, &text);
    Ok(Outcome::Success)
}
