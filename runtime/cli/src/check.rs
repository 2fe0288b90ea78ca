//! `coco check FILE...`: parse and check constitution files and report every problem.
//!
//! Each file is read, checked through the compiler's driver (`coco_compiler::analyse`), and its diagnostics
//! rendered: as ariadne text on stderr followed by one summary line (`checked 3 files: 2 errors,
//! 1 warning`), or, with `--format json`, as a single JSON array on stdout covering all files. A file that
//! cannot be read (missing, a directory, not UTF-8) gets one line `error: cannot read 'x': ...`; the other
//! files are still checked, and the exit code is 2. Otherwise the exit code is 1 when any file has an error
//! (or a warning under `--deny-warnings`) and 0 when none has.

use crate::common::{read_source, Failure};
use crate::output::{plural, use_color, write, write_line, Outcome, Stream};
use coco_compiler::FrontConfig;
use coco_eval::render::{json_array, json_diagnostics, render_text, JsonDiagnostic};
use coco_grammar::{Diagnostic, SourceMap};
use std::path::PathBuf;

#[derive(Debug, clap::Args)]
pub struct CheckArgs {
    /// The constitution files to check.
    #[arg(required = true, value_name = "FILE")]
    files: Vec<PathBuf>,
    /// How to report diagnostics: text for people (stderr), json for tools (stdout).
    #[arg(long, value_enum, default_value_t = Format::Text)]
    format: Format,
    /// Treat warnings as errors for the exit code.
    #[arg(long)]
    deny_warnings: bool,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
enum Format {
    Text,
    Json,
}

/// Counts of a set of diagnostics, for the summary and the exit code.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
struct Counts {
    errors: usize,
    warnings: usize,
}

impl Counts {
    fn of(diagnostics: &[Diagnostic]) -> Counts {
        let errors = diagnostics
            .iter()
            .filter(|diagnostic| diagnostic.is_error())
            .count();
        Counts {
            errors,
            warnings: diagnostics.len() - errors,
        }
    }
}

impl std::ops::Add for Counts {
    type Output = Counts;

    fn add(self, other: Counts) -> Counts {
        Counts {
            errors: self.errors + other.errors,
            warnings: self.warnings + other.warnings,
        }
    }
}

pub fn run(args: &CheckArgs) -> Result<Outcome, Failure> {
    let color = args.format == Format::Text && use_color(Stream::Stderr);
    let config = FrontConfig::default();
    let mut counts = Counts::default();
    let mut n_checked = 0;
    let mut unreadable = false;
    let mut records: Vec<JsonDiagnostic> = Vec::new();

    for path in &args.files {
        let name = path.display().to_string();
        let text = match read_source(path) {
            Ok(text) => text,
            Err(reason) => {
                write_line(
                    Stream::Stderr,
                    &format!("error: cannot read '{name}': {reason}"),
                );
                unreadable = true;
                continue;
            }
        };
        let mut sources = SourceMap::single(name.clone(), text);
        coco_eval::load::load_files(&mut sources, path);
        let diagnostics = coco_compiler::analyse(&sources, &config).diagnostics;
        n_checked += 1;
        counts = counts + Counts::of(&diagnostics);
        match args.format {
            Format::Text => {
                if !diagnostics.is_empty() {
                    write(Stream::Stderr, &render_text(&diagnostics, &sources, color));
                }
            }
            Format::Json => records.extend(json_diagnostics(&diagnostics, &sources)),
        }
    }

    match args.format {
        Format::Text => crate::output::info_line(&summary(n_checked, counts)),
        Format::Json => write_line(Stream::Stdout, &json_array(&records)),
    }

    Ok(if unreadable {
        Outcome::Trouble
    } else if counts.errors > 0 || (args.deny_warnings && counts.warnings > 0) {
        Outcome::InputErrors
    } else {
        Outcome::Success
    })
}

/// `checked 3 files: 2 errors, 1 warning`.
fn summary(n_checked: usize, counts: Counts) -> String {
    format!(
        "checked {}: {}, {}",
        plural(n_checked, "file"),
        plural(counts.errors, "error"),
        plural(counts.warnings, "warning")
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn summary_counts_with_plurals() {
        assert_eq!(
            summary(
                3,
                Counts {
                    errors: 2,
                    warnings: 1
                }
            ),
            "checked 3 files: 2 errors, 1 warning"
        );
        assert_eq!(
            summary(1, Counts::default()),
            "checked 1 file: 0 errors, 0 warnings"
        );
    }

    #[test]
    fn reading_reports_why_not() {
        let dir = std::env::temp_dir().join(format!("coco-check-test-{}", std::process::id()));
        let _ = std::fs::create_dir_all(&dir);
        let not_utf8 = dir.join("latin1.coco");
        let _ = std::fs::write(&not_utf8, b"a.\nb(\xe9).\n");
        assert_eq!(read_source(&dir), Err("is a directory".to_string()));
        assert_eq!(
            read_source(&dir.join("missing.coco")),
            Err("no such file".to_string())
        );
        assert_eq!(
            read_source(&not_utf8),
            Err("not UTF-8 text (invalid byte at line 2, column 3)".to_string())
        );
        let _ = std::fs::remove_dir_all(&dir);
    }
}
