//! `coco sample FILE [-N n] [--seed S] [--query ATOM]... [--evidence ATOM=BOOL]...`: seeded possible worlds,
//! ProbLog's `sample` mode.
//!
//! Each world is drawn by the compiler (`coco_compiler::sample_worlds`: every probabilistic choice from its
//! distribution, a ChaCha8 stream from the seed, worlds where the evidence fails drawn again) and printed as
//! ProbLog prints it: the query instances true in it, one `ATOM.` line each, worlds separated by a line of
//! dashes. The same seed gives the same worlds on every machine; ProbLog's own random stream is another.

use crate::common::{check_program, read_with_flags, shown, Failure};
use crate::output::{write, Outcome, Stream};
use std::path::PathBuf;

#[derive(Debug, clap::Args)]
pub struct SampleArgs {
    /// The program (`.coco` or ProbLog `.pl`).
    #[arg(value_name = "FILE")]
    file: PathBuf,
    /// How many worlds to draw.
    #[arg(short = 'N', long = "samples", value_name = "N", default_value_t = 1)]
    samples: usize,
    /// Seed of the random stream.
    #[arg(long, value_name = "S", default_value_t = 0)]
    seed: u64,
    /// A query atom; when given, replaces the file's `query/1` directives. Repeatable.
    #[arg(long = "query", value_name = "ATOM")]
    queries: Vec<String>,
    /// Evidence `ATOM=true` or `ATOM=false`, added to the file's. Repeatable.
    #[arg(long = "evidence", value_name = "ATOM=BOOL")]
    evidence: Vec<String>,
}

pub fn run(args: &SampleArgs) -> Result<Outcome, Failure> {
    let sources = read_with_flags(&args.file, &args.queries, &args.evidence)?;
    let Some(checked) = check_program(&sources) else {
        return Ok(Outcome::InputErrors);
    };
    let Some(worlds) = shown(
        coco_compiler::sample_worlds(&checked, args.samples, args.seed),
        &sources,
    ) else {
        return Ok(Outcome::InputErrors);
    };
    let text: Vec<String> = worlds
        .iter()
        .map(|world| world.iter().map(|atom| format!("{atom}.\n")).collect())
        .collect();
    write(Stream::Stdout, &text.join("----------------\n"));
    Ok(Outcome::Success)
}
