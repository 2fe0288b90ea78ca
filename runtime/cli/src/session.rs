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
//!
//! Every typed line is a source of its own (`<line N>`, N counting the lines read), so a diagnostic points
//! into the line the user typed. The program is the loaded file followed by the clause lines accepted so
//! far; each query runs the compiler's driver on those sources plus the query as a `--query`-like source.

use coco_compiler::{Flags, FrontConfig};
use coco_eval::query::{self, QueryRequest};
use coco_eval::render::render_text;
use coco_grammar::diagnostic::has_errors;
use coco_grammar::{SourceKind, SourceMap};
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
    /// The loaded file's text.
    text: String,
    /// The clause lines added in the session, with their source names (`<line 3>`).
    lines: Vec<(String, String)>,
    /// Lines read so far (names the next line's source).
    n_read: usize,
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
                let sources = SourceMap::single(name.clone(), text.clone());
                let diagnostics =
                    coco_compiler::analyse(&sources, &FrontConfig::default()).diagnostics;
                let mut out = render_text(&diagnostics, &sources, false);
                if has_errors(&diagnostics) {
                    out.push_str(&format!("not loaded: '{name}' has errors\n"));
                    return out;
                }
                self.text = text;
                self.lines.clear();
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

    /// The session's program as sources: the loaded file, then every accepted clause line.
    fn program_sources(&self) -> SourceMap {
        let mut sources = SourceMap::single(self.name(), self.text.clone());
        for (name, line) in &self.lines {
            sources.add(name.clone(), line.clone(), SourceKind::ReplLine);
        }
        sources
    }

    /// Evaluates one input line.
    pub fn eval_line(&mut self, line: &str) -> (String, Flow) {
        self.n_read += 1;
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
                let mut text = self.text.clone();
                for (_, line) in &self.lines {
                    if !text.is_empty() && !text.ends_with('\n') {
                        text.push('\n');
                    }
                    text.push_str(line);
                }
                if text.trim().is_empty() {
                    "(empty program)\n".to_string()
                } else {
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
                    let name = self.line_name();
                    let mut sources = SourceMap::new();
                    let file =
                        sources.add(name, atom.clone(), SourceKind::Evidence(value == "true"));
                    match coco_grammar::parse_atom(file, &atom) {
                        (Some(_), _) => {
                            self.evidence.retain(|(existing, _)| *existing != atom);
                            self.evidence.push((atom.clone(), value == "true"));
                            format!("evidence {atom}={value}\n")
                        }
                        (None, diagnostics) => render_text(&diagnostics, &sources, false),
                    }
                }
                _ => "usage: :evidence ATOM=true|false\n".to_string(),
            },
            "clear" | "c" => {
                self.text.clear();
                self.lines.clear();
                self.evidence.clear();
                self.file = None;
                "cleared the program and the evidence\n".to_string()
            }
            _ => format!("unknown command `:{name}`; :help lists the commands\n"),
        };
        (out, Flow::Continue)
    }

    /// The source name of the line being read: `<line N>`.
    fn line_name(&self) -> String {
        format!("<line {}>", self.n_read)
    }

    fn add_clause(&mut self, clause: &str) -> String {
        let mut sources = self.program_sources();
        let name = self.line_name();
        let file = sources.add(name.clone(), clause.to_string(), SourceKind::ReplLine);
        let diagnostics = coco_compiler::analyse(&sources, &FrontConfig::default()).diagnostics;
        // Only problems in the new line block it; the rest of the program was accepted before.
        let in_clause: Vec<_> = diagnostics
            .into_iter()
            .filter(|d| d.span.file == file && d.is_error())
            .collect();
        if !in_clause.is_empty() {
            return render_text(&in_clause, &sources, false);
        }
        self.lines.push((name, clause.to_string()));
        "ok\n".to_string()
    }

    fn answer(&self, goal: &str) -> String {
        if goal.is_empty() {
            return "usage: write a query atom, e.g. constitution(x, z)\n".to_string();
        }
        let mut sources = self.program_sources();
        // The query is the line just typed, a source named after the line.
        sources.add(self.line_name(), goal.to_string(), SourceKind::Query);
        let flags = Flags {
            evidence: self.evidence.clone(),
            ..Flags::default()
        };
        coco_compiler::add_flag_sources(&mut sources, &flags);
        let (compiled, diagnostics) = query::compile(&sources, &QueryRequest::default());
        let no_derivation = diagnostics
            .iter()
            .any(|d| d.code == coco_grammar::Code::QueryMatchesNothing);
        let errors: Vec<_> = diagnostics.into_iter().filter(|d| d.is_error()).collect();
        if !errors.is_empty() {
            return render_text(&errors, &sources, false);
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
            Err(diagnostic) => render_text(&[*diagnostic], &sources, false),
        }
    }
}
