//! `coco lsp`: runs the language server ([`coco_lsp`]) on stdin/stdout until the editor says
//! `exit` or closes the pipe. Stdout carries the protocol only; log lines go to stderr, which editors show
//! in their output panel.
//!
//! The exit code follows the protocol: 0 for `exit` after `shutdown`, 1 for `exit` without it or for the
//! input ending first, 2 when stdin or stdout fails.

use crate::output::{write_line, Outcome, Stream};
use coco_lsp::{serve_stdio, SessionEnd};

#[derive(Debug, clap::Args)]
pub struct LspArgs {
    /// Accepted for clients that pass it (vscode-languageclient's stdio transport); stdio is the only
    /// transport.
    #[arg(long)]
    stdio: bool,
}

pub fn run(args: &LspArgs) -> Outcome {
    let _ = args.stdio;
    match serve_stdio() {
        Ok(SessionEnd::Clean) => Outcome::Success,
        Ok(SessionEnd::Unclean) => Outcome::InputErrors,
        Err(error) => {
            write_line(Stream::Stderr, &format!("error: coco lsp: {error}"));
            Outcome::Trouble
        }
    }
}
