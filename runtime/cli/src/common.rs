//! What the subcommands share: the failure type every subcommand returns, reading a program and its flag
//! values into sources, evidence flags, the check front of `coco mpe`/`sample` (read, analyse, show the
//! diagnostics, stop on errors), and showing diagnostics.
//!
//! Every subcommand is `fn run(&Args) -> Result<Outcome, Failure>`; `main` reports a failure once (one
//! `error: ...` line on stderr) and turns it into the exit code, so the error style is the same everywhere.

use crate::output::{use_color, write, write_line, Outcome, Stream};
use coco_compiler::{Checked, Flags, FrontConfig};
use coco_eval::render::render_text;
use coco_grammar::{Diagnostic, SourceMap};
use std::path::Path;

/// A problem for the user: the message and the exit it deserves.
#[derive(Debug)]
pub struct Failure {
    pub message: String,
    pub outcome: Outcome,
}

impl Failure {
    /// The input is wrong (exit 1).
    pub fn input(message: impl Into<String>) -> Failure {
        Failure {
            message: message.into(),
            outcome: Outcome::InputErrors,
        }
    }

    /// A usage or IO problem (exit 2).
    pub fn usage(message: impl Into<String>) -> Failure {
        Failure {
            message: message.into(),
            outcome: Outcome::Trouble,
        }
    }

    /// Prints the message and gives the outcome.
    pub fn report(&self) -> Outcome {
        write_line(Stream::Stderr, &format!("error: {}", self.message));
        self.outcome
    }
}

/// Reads a program file and puts it, with one source per flag value, into a source map.
pub fn read_program(path: &Path, flags: &Flags) -> Result<SourceMap, Failure> {
    let name = path.display().to_string();
    let text = read_source(path)
        .map_err(|reason| Failure::usage(format!("cannot read '{name}': {reason}")))?;
    let mut sources = coco_compiler::flag_sources(&name, &text, flags);
    coco_eval::load::load_files(&mut sources, path);
    Ok(sources)
}

/// Reads a program with the `--query` and `--evidence` values of a subcommand.
pub fn read_with_flags(
    path: &Path,
    queries: &[String],
    evidence: &[String],
) -> Result<SourceMap, Failure> {
    let flags = Flags {
        queries: queries.to_vec(),
        evidence: parse_all_evidence(evidence)?,
        ..Flags::default()
    };
    read_program(path, &flags)
}

/// Shows the diagnostics of a phase and passes its result on: `None` when the phase found errors.
pub fn shown<T>(
    (result, diagnostics): (Option<T>, Vec<Diagnostic>),
    sources: &SourceMap,
) -> Option<T> {
    show_diagnostics(&diagnostics, sources);
    result
}

/// Analyses a program read with its flags, showing what the analysis found: `None` on errors.
pub fn check_program(sources: &SourceMap) -> Option<Checked> {
    shown(
        coco_compiler::analyse(sources, &FrontConfig::default()).into_checked(),
        sources,
    )
}

/// Renders diagnostics on stderr (coloured for a terminal), if there are any.
pub fn show_diagnostics(diagnostics: &[Diagnostic], sources: &SourceMap) {
    if !diagnostics.is_empty() {
        write(
            Stream::Stderr,
            &render_text(diagnostics, sources, use_color(Stream::Stderr)),
        );
    }
}

/// `calls(john)=true` -> (`calls(john)`, true).
pub fn parse_evidence(text: &str) -> Result<(String, bool), Failure> {
    let Some((atom, value)) = text.rsplit_once('=') else {
        return Err(Failure::usage(format!(
            "evidence `{text}` must be written ATOM=true or ATOM=false"
        )));
    };
    match value.trim() {
        "true" => Ok((atom.trim().to_string(), true)),
        "false" => Ok((atom.trim().to_string(), false)),
        other => Err(Failure::usage(format!(
            "evidence value `{other}` must be `true` or `false`"
        ))),
    }
}

/// Every `--evidence` value parsed.
pub fn parse_all_evidence(texts: &[String]) -> Result<Vec<(String, bool)>, Failure> {
    texts.iter().map(|text| parse_evidence(text)).collect()
}

/// Reads a file as UTF-8 text, or says in a few words why it cannot be read.
pub(crate) fn read_source(path: &Path) -> Result<String, String> {
    if path.is_dir() {
        return Err("is a directory".to_string());
    }
    let bytes = std::fs::read(path).map_err(|error| match error.kind() {
        std::io::ErrorKind::NotFound => "no such file".to_string(),
        std::io::ErrorKind::PermissionDenied => "permission denied".to_string(),
        _ => error.to_string(),
    })?;
    String::from_utf8(bytes).map_err(|error| {
        let utf8_error = error.utf8_error();
        let valid = error
            .as_bytes()
            .get(..utf8_error.valid_up_to())
            .unwrap_or_default();
        let valid_text = String::from_utf8_lossy(valid);
        let line = valid_text.matches('\n').count() + 1;
        let column = valid_text
            .rsplit('\n')
            .next()
            .map_or(0, |last| last.chars().count())
            + 1;
        format!("not UTF-8 text (invalid byte at line {line}, column {column})")
    })
}
