//! What every subcommand shares about output: the outcome and its exit code, the colour decision, and
//! writing to stdout/stderr without panicking.
//!
//! `println!` panics when stdout is a closed pipe (`coco check ... | head -1`); the writers here ignore
//! write errors instead, since a reader that went away wants no more output. Colour is on only when the
//! stream is a terminal and `NO_COLOR` is unset or empty (the no-color.org convention).
//!
//! `--quiet` is one global flag: [`info_line`] (the "wrote ..." summaries and timings on stderr, and the
//! reports that only describe a file just written) prints nothing under it, and the progress bars are
//! hidden; results, warnings and errors still print, so a script loses no information it could act on.

use std::io::{IsTerminal, Write};
use std::sync::atomic::{AtomicBool, Ordering};

/// `--quiet`, set once by `main` before any subcommand runs.
static QUIET: AtomicBool = AtomicBool::new(false);

/// Records the global `--quiet` flag.
pub fn set_quiet(quiet: bool) {
    QUIET.store(quiet, Ordering::Relaxed);
}

/// Whether `--quiet` was given.
pub fn quiet() -> bool {
    QUIET.load(Ordering::Relaxed)
}

/// An informational line on stderr (a summary, a timing): nothing under `--quiet`.
pub fn info_line(text: &str) {
    if !quiet() {
        write_line(Stream::Stderr, text);
    }
}
use std::process::ExitCode;

/// How a subcommand ended, mapped to the exit codes all subcommands share.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Outcome {
    /// The job succeeded: exit 0.
    Success,
    /// The input has errors (or warnings under `--deny-warnings`): exit 1.
    InputErrors,
    /// A usage or IO problem, such as an unreadable file: exit 2.
    Trouble,
    /// `coco validate --threshold T`: compliance dropped below T along the track: exit 3.
    BelowThreshold,
}

impl Outcome {
    pub fn exit_code(self) -> ExitCode {
        match self {
            Outcome::Success => ExitCode::SUCCESS,
            Outcome::InputErrors => ExitCode::from(1),
            Outcome::Trouble => ExitCode::from(2),
            Outcome::BelowThreshold => ExitCode::from(3),
        }
    }
}

/// The stream a piece of output goes to; it decides whether colour is wanted.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stream {
    Stdout,
    Stderr,
}

/// True when output to `stream` should be coloured.
pub fn use_color(stream: Stream) -> bool {
    let no_color = std::env::var_os("NO_COLOR").is_some_and(|value| !value.is_empty());
    let terminal = match stream {
        Stream::Stdout => std::io::stdout().is_terminal(),
        Stream::Stderr => std::io::stderr().is_terminal(),
    };
    terminal && !no_color
}

/// Writes `text` as is to `stream`, ignoring a closed pipe.
pub fn write(stream: Stream, text: &str) {
    let _ = match stream {
        Stream::Stdout => std::io::stdout().lock().write_all(text.as_bytes()),
        Stream::Stderr => std::io::stderr().lock().write_all(text.as_bytes()),
    };
}

/// Writes `text` and a newline to `stream`.
pub fn write_line(stream: Stream, text: &str) {
    write(stream, &format!("{text}\n"));
}

/// `1 error`, `2 errors`.
pub fn plural(count: usize, noun: &str) -> String {
    if count == 1 {
        format!("{count} {noun}")
    } else {
        format!("{count} {noun}s")
    }
}
