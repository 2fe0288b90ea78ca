//! `coco explain FILE [QUERY] [--map MAP --at X,Y]`: why an answer is what it is, the same engine as the
//! REPL's `:explain`.
//!
//! The query (or, without one, each `query/1` of the file) is broken down through the rules that derive
//! it: each clause of its predicate with the probability of its body, each body literal with its own, down
//! to a few levels; then the most probable proof and the literal that costs most. With `--map`, the
//! query's location is a point: written in the query (`constitution((1.8, 1.4), z)`) or given with `--at`
//! for a query whose location is a variable.

use crate::common::{read_source, Failure};
use crate::output::{write, Outcome, Stream};
use crate::starmap::{flag_config_of, MapArgs};
use coco_cli::session::Session;
use std::path::PathBuf;

#[derive(Debug, clap::Args)]
pub struct ExplainArgs {
    /// The program (`.coco` or ProbLog `.pl`).
    #[arg(value_name = "FILE")]
    file: PathBuf,
    /// The query to explain (default: each `query/1` of the file).
    #[arg(value_name = "QUERY", allow_hyphen_values = true)]
    query: Option<String>,
    /// A map: the query's location is then a point of it.
    #[arg(long, value_name = "MAP")]
    map: Option<PathBuf>,
    /// The point to explain at, `X,Y` in metres, for a query whose location is a variable.
    #[arg(long, value_name = "X,Y", allow_hyphen_values = true)]
    at: Option<String>,
    #[command(flatten)]
    map_args: MapArgs,
}

pub fn run(args: &ExplainArgs) -> Result<Outcome, Failure> {
    let name = args.file.display().to_string();
    // Read here for the usage error (exit 2) of a file that cannot be read; the session loads it.
    read_source(&args.file)
        .map_err(|reason| Failure::usage(format!("cannot read '{name}': {reason}")))?;
    let point = match &args.at {
        Some(text) => Some(parse_point(text)?),
        None => None,
    };
    let mut session = Session::new();
    let loaded = session.load(args.file.clone());
    if !loaded.starts_with("loaded") {
        write(Stream::Stderr, &loaded);
        return Ok(Outcome::InputErrors);
    }
    if let Some(map) = &args.map {
        let config = flag_config_of(&args.map_args)?;
        let attached = session.attach_map(map.clone(), &config);
        if attached.starts_with("error") {
            return Err(Failure::input(
                attached.trim_start_matches("error: ").trim(),
            ));
        }
        let (out, _) = session.eval_line(&format!(":samples {}", args.map_args.samples));
        if out.starts_with("usage") {
            return Err(Failure::usage("--samples must be between 1 and 100000"));
        }
        let _ = session.eval_line(&format!(":seed {}", args.map_args.seed));
    }
    let queries = match &args.query {
        Some(query) => vec![query.clone()],
        None => session.queries(),
    };
    if queries.is_empty() {
        return Err(Failure::usage(format!(
            "'{name}' has no `query/1` directive and no QUERY was given"
        )));
    }
    let mut failed = false;
    for query in queries {
        let out = session.explain_at(&query, point);
        failed |=
            out.starts_with("error") || out.contains("\nerror") || out.starts_with("no point");
        write(Stream::Stdout, &out);
    }
    Ok(if failed {
        Outcome::InputErrors
    } else {
        Outcome::Success
    })
}

fn parse_point(text: &str) -> Result<[f64; 2], Failure> {
    coco_eval::grid::parse_point(text)
        .ok_or_else(|| Failure::usage(format!("--at `{text}` must be X,Y (two numbers)")))
}
