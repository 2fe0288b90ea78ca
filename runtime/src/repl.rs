//! The REPL session: a program that grows line by line, and queries answered against it.
//!
//! A line is one of:
//! - a query: `constitution(x, z)`, `?- burglary.` or `query(a).` — answered exactly with the session's
//!   program and evidence, one line `atom: probability` per instance;
//! - a clause ending in `.` (`0.3::rain.`, `wet :- rain.`) — added to the program, which is checked again;
//!   a clause with errors is reported and not added, so the session stays usable;
//! - a command: `:help`, `:load FILE`, `:reload`, `:program`, `:evidence ATOM=true|false`, `:evidence`
//!   (list), `:clear`, `:quit`.
//!
//! `Session::eval_line` returns the text to print, so the same code serves the terminal (rustyline, in the
//! `coco repl` binary) and the data tests (`tests/repl/*.session`). No line can make it panic or stop.

use crate::query::{self, QueryRequest};
use crate::render::render_text;
use coco_grammar::diagnostic::has_errors;
use std::path::PathBuf;

/// What the caller should do after a line.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Flow {
    Continue,
    Quit,
}

#[derive(Debug, Default)]
pub struct Session {
    /// The file the program was loaded from, for `:reload` and diagnostics.
    file: Option<PathBuf>,
    /// The program text: the loaded file followed by the clauses added in the session.
    text: String,
    evidence: Vec<(String, bool)>,
}

pub const HELP: &str = "\
queries:   constitution(x, z)   ?- burglary.   query(a).
clauses:   0.3::rain.   wet :- rain.        (added to the program)
commands:  :load FILE  :reload  :program  :evidence ATOM=true|false  :evidence  :clear  :help  :quit";

impl Session {
    pub fn new() -> Session {
        Session::default()
    }

    /// Loads a file as the session's program (replacing it); returns what to print.
    pub fn load(&mut self, path: PathBuf) -> String {
        match std::fs::read_to_string(&path) {
            Ok(text) => {
                let name = path.display().to_string();
                let diagnostics = crate::pipeline::check_source(&name, &text, &Default::default());
                let mut out = render_text(&diagnostics, &name, &text, false);
                if has_errors(&diagnostics) {
                    out.push_str(&format!("not loaded: '{name}' has errors\n"));
                    return out;
                }
                self.text = text;
                self.file = Some(path);
                out.push_str(&format!("loaded '{name}'\n"));
                out
            }
            Err(error) => format!("error: cannot read '{}': {error}\n", path.display()),
        }
    }

    fn name(&self) -> String {
        self.file
            .as_ref()
            .map_or_else(|| "<repl>".to_string(), |path| path.display().to_string())
    }

    /// Evaluates one input line.
    pub fn eval_line(&mut self, line: &str) -> (String, Flow) {
        let line = line.trim();
        if line.is_empty() || line.starts_with('%') {
            return (String::new(), Flow::Continue);
        }
        if let Some(command) = line.strip_prefix(':') {
            return self.command(command.trim());
        }
        if let Some(goal) = line.strip_prefix("?-") {
            return (
                self.answer(goal.trim().trim_end_matches('.')),
                Flow::Continue,
            );
        }
        if let Some(goal) = line
            .strip_prefix("query(")
            .and_then(|rest| rest.trim_end_matches('.').strip_suffix(')'))
        {
            return (self.answer(goal), Flow::Continue);
        }
        if line.ends_with('.') {
            return (self.add_clause(line), Flow::Continue);
        }
        (self.answer(line), Flow::Continue)
    }

    fn command(&mut self, command: &str) -> (String, Flow) {
        let (name, argument) = command
            .split_once(char::is_whitespace)
            .unwrap_or((command, ""));
        let argument = argument.trim();
        let out = match name {
            "q" | "quit" | "exit" => return (String::new(), Flow::Quit),
            "h" | "help" => format!("{HELP}\n"),
            "load" | "l" if !argument.is_empty() => self.load(PathBuf::from(argument)),
            "load" | "l" => "usage: :load FILE\n".to_string(),
            "reload" | "r" => match self.file.clone() {
                Some(path) => self.load(path),
                None => "nothing to reload: no file was loaded\n".to_string(),
            },
            "program" | "p" => {
                if self.text.trim().is_empty() {
                    "(empty program)\n".to_string()
                } else {
                    let mut text = self.text.clone();
                    if !text.ends_with('\n') {
                        text.push('\n');
                    }
                    text
                }
            }
            "evidence" | "e" if argument.is_empty() => {
                if self.evidence.is_empty() {
                    "(no evidence)\n".to_string()
                } else {
                    self.evidence
                        .iter()
                        .map(|(atom, value)| format!("{atom}={value}\n"))
                        .collect()
                }
            }
            "evidence" | "e" => match argument.rsplit_once('=') {
                Some((atom, value @ ("true" | "false"))) => {
                    let atom = atom.trim().to_string();
                    match query::parse_atom(&atom) {
                        Ok(_) => {
                            self.evidence.retain(|(existing, _)| *existing != atom);
                            self.evidence.push((atom.clone(), value == "true"));
                            format!("evidence {atom}={value}\n")
                        }
                        Err(reason) => format!("error: {reason}\n"),
                    }
                }
                _ => "usage: :evidence ATOM=true|false\n".to_string(),
            },
            "clear" | "c" => {
                self.text.clear();
                self.evidence.clear();
                self.file = None;
                "cleared the program and the evidence\n".to_string()
            }
            _ => format!("unknown command `:{name}`; :help lists the commands\n"),
        };
        (out, Flow::Continue)
    }

    fn add_clause(&mut self, clause: &str) -> String {
        let mut candidate = self.text.clone();
        if !candidate.is_empty() && !candidate.ends_with('\n') {
            candidate.push('\n');
        }
        candidate.push_str(clause);
        candidate.push('\n');
        let (_, parse_diagnostics) = coco_grammar::parse(clause);
        if has_errors(&parse_diagnostics) {
            return render_text(&parse_diagnostics, "<input>", clause, false);
        }
        let diagnostics =
            crate::pipeline::check_source(&self.name(), &candidate, &Default::default());
        // Only problems in the new clause block it; the rest of the program was accepted before.
        let start = candidate.len() - clause.len() - 1;
        let in_clause: Vec<_> = diagnostics
            .into_iter()
            .filter(|d| d.span.start as usize >= start && d.is_error())
            .collect();
        if !in_clause.is_empty() {
            return render_text(&in_clause, &self.name(), &candidate, false);
        }
        self.text = candidate;
        "ok\n".to_string()
    }

    fn answer(&self, goal: &str) -> String {
        if goal.is_empty() {
            return "usage: write a query atom, e.g. constitution(x, z)\n".to_string();
        }
        let request = QueryRequest {
            queries: vec![goal.to_string()],
            evidence: self.evidence.clone(),
            ..QueryRequest::default()
        };
        let (compiled, diagnostics) = match query::compile(&self.text, &request) {
            Ok(result) => result,
            Err(reason) => return format!("error: {reason}\n"),
        };
        let no_derivation = diagnostics
            .iter()
            .any(|d| d.code == coco_grammar::Code::QueryMatchesNothing);
        let errors: Vec<_> = diagnostics.into_iter().filter(|d| d.is_error()).collect();
        if !errors.is_empty() {
            return render_text(&errors, &self.name(), &self.text, false);
        }
        let Some(compiled) = compiled else {
            return "error: the query could not be compiled\n".to_string();
        };
        let note = if no_derivation {
            format!("note: no clause derives `{goal}` (is the predicate defined?)\n")
        } else {
            String::new()
        };
        match query::answer(&compiled) {
            Ok(answers) if answers.is_empty() => format!("no answers\n{note}"),
            Ok(answers) => answers
                .iter()
                .map(|answer| format!("{answer}\n"))
                .chain(std::iter::once(note))
                .collect(),
            Err(diagnostic) => render_text(&[*diagnostic], &self.name(), &self.text, false),
        }
    }
}
