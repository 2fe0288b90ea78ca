//! `coco repl [FILE] [--map MAP ...]`: an interactive session over `coco_cli::session::Session`.
//!
//! At a terminal (rustyline): history saved in the user's data directory (`$XDG_DATA_HOME/coco/history`,
//! else `~/.local/share/coco/history`), Tab completion of commands, predicate names, builtins, map tags
//! and file paths (after `:load`, `:map`, `:plot`), input that goes on over several lines until a clause's
//! final `.` (or its brackets close), pasted blocks answered line by line, Ctrl-C to cancel the input being
//! typed, Ctrl-D to leave. A Ctrl-C while a line runs cancels it and brings the prompt back at once, with
//! the program and the evidence as they were before the line (`Session::eval_line_cancellable`).
//!
//! Queries run within the budgets of the command line: fitted to the machine, or `--memory-budget` and
//! `--node-budget` (crate::budget), so a runaway query ends with E0406/E0411 and the session goes on.
//!
//! When stdin is not a terminal the lines are read as they come, without a prompt or banner, so a session
//! can be piped in; a clause spread over several lines is read the same way. Every problem is printed and
//! the session goes on.

use crate::common::Failure;
use crate::output::{use_color, write, Outcome, Stream};
use crate::starmap::{flag_config_of, MapArgs};
use coco_cli::session::{Cancelled, Evaluated, Flow, Session, SessionConfig, COMMANDS, HELP};
use coco_eval::landscape_output::TerminalStyle;
use rustyline::completion::{Completer, FilenameCompleter, Pair};
use rustyline::validate::{ValidationContext, ValidationResult, Validator};
use rustyline::{Context, Helper, Highlighter, Hinter};
use std::io::{BufRead, IsTerminal};
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

#[derive(Debug, clap::Args)]
pub struct ReplArgs {
    /// A program to load first.
    #[arg(value_name = "FILE")]
    file: Option<PathBuf>,
    /// A map to attach (as `:map`), read with the map flags below.
    #[arg(long, value_name = "MAP")]
    map: Option<PathBuf>,
    #[command(flatten)]
    map_args: MapArgs,
    #[command(flatten)]
    budget: crate::budget::BudgetArgs,
}

pub fn run(args: &ReplArgs) -> Result<Outcome, Failure> {
    let interactive = std::io::stdin().is_terminal();
    let style = if interactive && use_color(Stream::Stdout) {
        TerminalStyle::Colour
    } else {
        TerminalStyle::Plain
    };
    let mut session = Session::with_config(SessionConfig {
        style,
        heat_map_width: 60,
        timings: interactive,
    })
    .with_budget(args.budget.request()?);
    if let Some(file) = &args.file {
        write(Stream::Stdout, &session.load(file.clone()));
    }
    if let Some(map) = &args.map {
        let config = flag_config_of(&args.map_args)?;
        write(Stream::Stdout, &session.attach_map(map.clone(), &config));
    }
    for (command, value) in [
        (":grid", args.map_args.grid.clone()),
        (":bbox", args.map_args.bbox.clone()),
        (":samples", Some(args.map_args.samples.to_string())),
        (":seed", Some(args.map_args.seed.to_string())),
    ] {
        if let Some(value) = value {
            // Quietly: the defaults need no confirmation at start-up.
            let (out, _) = session.eval_line(&format!("{command} {value}"));
            if out.starts_with("error") || out.starts_with("usage") {
                write(Stream::Stderr, &out);
                return Ok(Outcome::Trouble);
            }
        }
    }
    if interactive {
        Ok(run_terminal(&mut session))
    } else {
        Ok(run_piped(&mut session))
    }
}

/// Lines from a pipe: each complete input (a clause may span lines) is evaluated in order.
fn run_piped(session: &mut Session) -> Outcome {
    let mut pending = String::new();
    for line in std::io::stdin().lock().lines() {
        let Ok(line) = line else {
            return Outcome::Trouble;
        };
        if !pending.is_empty() {
            pending.push('\n');
        }
        pending.push_str(&line);
        if needs_more(&pending) {
            continue;
        }
        let input = std::mem::take(&mut pending);
        let (out, flow) = session.eval_line(&input);
        write(Stream::Stdout, &out);
        if flow == Flow::Quit {
            return Outcome::Success;
        }
    }
    if !pending.trim().is_empty() {
        let (out, _) = session.eval_line(&pending);
        write(Stream::Stdout, &out);
    }
    Outcome::Success
}

/// True while an input is unfinished: a clause without its final `.`, or open brackets or quotes.
/// Commands (`:...`) and bare queries are complete on one line.
pub fn needs_more(input: &str) -> bool {
    let trimmed = input.trim();
    if trimmed.is_empty() || trimmed.starts_with(':') || trimmed.starts_with('%') {
        return false;
    }
    let mut depth: i64 = 0;
    let mut quote: Option<char> = None;
    let mut chars = trimmed.chars().peekable();
    while let Some(c) = chars.next() {
        match (quote, c) {
            (Some(q), '\\') if q != '%' => {
                chars.next();
            }
            (Some('%'), '\n') => quote = None,
            (Some(q), c) if c == q && q != '%' => quote = None,
            (Some(_), _) => {}
            (None, '\'' | '"') => quote = Some(c),
            (None, '%') => quote = Some('%'),
            (None, '(' | '[' | '{') => depth += 1,
            (None, ')' | ']' | '}') => depth -= 1,
            _ => {}
        }
    }
    if (quote.is_some() && quote != Some('%')) || depth > 0 {
        return true;
    }
    let code = trimmed
        .lines()
        .map(|line| line.split('%').next().unwrap_or(""))
        .collect::<Vec<_>>()
        .join("\n");
    let code = code.trim();
    let is_clause =
        code.contains(":-") || code.contains("::") || code.contains('~') || code.starts_with("?-");
    is_clause && !code.ends_with('.')
}

/// Splits a block of input (a paste) into the inputs it holds, each complete.
fn split_inputs(block: &str) -> Vec<String> {
    let mut inputs = Vec::new();
    let mut pending = String::new();
    for line in block.lines() {
        if !pending.is_empty() {
            pending.push('\n');
        }
        pending.push_str(line);
        if !needs_more(&pending) {
            inputs.push(std::mem::take(&mut pending));
        }
    }
    if !pending.trim().is_empty() {
        inputs.push(pending);
    }
    inputs
}

#[derive(Helper, Hinter, Highlighter)]
struct ReplHelper {
    words: Vec<String>,
    files: FilenameCompleter,
}

impl Completer for ReplHelper {
    type Candidate = Pair;

    fn complete(
        &self,
        line: &str,
        pos: usize,
        ctx: &Context<'_>,
    ) -> rustyline::Result<(usize, Vec<Pair>)> {
        let before = line.get(..pos).unwrap_or(line);
        let takes_path = [":load ", ":l ", ":map ", ":plot "]
            .iter()
            .any(|command| before.trim_start().starts_with(command));
        if takes_path {
            return self.files.complete(line, pos, ctx);
        }
        let start = before
            .char_indices()
            .rev()
            .find(|(_, c)| !(c.is_alphanumeric() || *c == '_' || *c == ':'))
            .map_or(0, |(idx, c)| idx + c.len_utf8());
        let word = &before[start..];
        let candidates: Vec<&str> = if word.starts_with(':') {
            COMMANDS.to_vec()
        } else {
            self.words.iter().map(String::as_str).collect()
        };
        let pairs = candidates
            .into_iter()
            .filter(|candidate| candidate.starts_with(word) && !word.is_empty())
            .map(|candidate| Pair {
                display: candidate.to_string(),
                replacement: candidate.to_string(),
            })
            .collect();
        Ok((start, pairs))
    }
}

impl Validator for ReplHelper {
    fn validate(&self, ctx: &mut ValidationContext<'_>) -> rustyline::Result<ValidationResult> {
        Ok(if needs_more(ctx.input()) {
            ValidationResult::Incomplete
        } else {
            ValidationResult::Valid(None)
        })
    }
}

/// `$XDG_DATA_HOME/coco/history`, else `~/.local/share/coco/history`; `None` without either.
fn history_path() -> Option<PathBuf> {
    let base = match std::env::var_os("XDG_DATA_HOME").filter(|value| !value.is_empty()) {
        Some(data) => PathBuf::from(data),
        None => PathBuf::from(std::env::var_os("HOME")?).join(".local/share"),
    };
    Some(base.join("coco").join("history"))
}

fn run_terminal(session: &mut Session) -> Outcome {
    let helper = ReplHelper {
        words: session.completion_words(),
        files: FilenameCompleter::new(),
    };
    let Ok(mut editor) = rustyline::Editor::<ReplHelper, rustyline::history::FileHistory>::new()
    else {
        write(
            Stream::Stderr,
            "error: cannot open the terminal for line editing\n",
        );
        return Outcome::Trouble;
    };
    editor.set_helper(Some(helper));
    let history = history_path();
    if let Some(path) = &history {
        if let Some(folder) = path.parent() {
            let _ = std::fs::create_dir_all(folder);
        }
        let _ = editor.load_history(path);
    }
    // A Ctrl-C while a query runs sets this flag instead of ending the process (at the prompt the editor
    // reads Ctrl-C as a key, so no signal arrives there).
    let interrupted = Arc::new(AtomicBool::new(false));
    let _ = signal_hook::flag::register(signal_hook::consts::SIGINT, Arc::clone(&interrupted));
    let mut cancelled = Cancelled::default();
    write(
        Stream::Stdout,
        &format!("CoCo REPL. {}\n", HELP.lines().next().unwrap_or("")),
    );
    write(
        Stream::Stdout,
        "Type :help for commands, :quit or Ctrl-D to leave.\n",
    );
    let outcome = loop {
        match editor.readline("coco> ") {
            Ok(block) => {
                let _ = editor.add_history_entry(block.as_str());
                let mut quit = false;
                for input in split_inputs(&block) {
                    interrupted.store(false, Ordering::SeqCst);
                    match session.eval_line_cancellable(&input, &interrupted, &mut cancelled) {
                        Evaluated::Done(out, flow) => {
                            write(Stream::Stdout, &out);
                            if flow == Flow::Quit {
                                quit = true;
                                break;
                            }
                        }
                        Evaluated::Cancelled { still_running } => {
                            // The rest of a pasted block is dropped with the cancelled line.
                            write(
                                Stream::Stdout,
                                "interrupted: the program and the evidence are as before the line\n",
                            );
                            if still_running {
                                write(
                                    Stream::Stdout,
                                    "note: the cancelled line stops at the end of its current step, in the background\n",
                                );
                            }
                            break;
                        }
                    }
                }
                if quit {
                    break Outcome::Success;
                }
                if let Some(helper) = editor.helper_mut() {
                    helper.words = session.completion_words();
                }
            }
            Err(rustyline::error::ReadlineError::Interrupted) => continue,
            Err(rustyline::error::ReadlineError::Eof) => break Outcome::Success,
            Err(error) => {
                write(Stream::Stderr, &format!("error: {error}\n"));
                break Outcome::Trouble;
            }
        }
    };
    if let Some(path) = &history {
        let _ = editor.save_history(path);
    }
    outcome
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clauses_go_on_until_their_full_stop() {
        assert!(needs_more("wet :- rain,"));
        assert!(needs_more("wet :-\n  rain"));
        assert!(!needs_more("wet :-\n  rain."));
        assert!(needs_more("p(X) :- member(X, [a,"));
        assert!(!needs_more(":map testbed.geojson"));
        assert!(!needs_more("burglary"));
        assert!(needs_more("?- constitution(X,"));
        assert!(!needs_more("0.3::rain. % a comment"));
        assert!(needs_more("0.3::rain % no dot yet"));
    }

    #[test]
    fn a_pasted_block_is_split_into_its_inputs() {
        let block = "0.3::rain.\nwet :-\n  rain.\n?- wet.\n:evidence rain=true\nwet";
        assert_eq!(
            split_inputs(block),
            [
                "0.3::rain.",
                "wet :-\n  rain.",
                "?- wet.",
                ":evidence rain=true",
                "wet"
            ]
        );
    }
}
