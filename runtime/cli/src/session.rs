//! The REPL session: a program that grows line by line, queries answered against it, and maps to ask
//! about places.
//!
//! A line is one of:
//! - a query: `burglary`, `?- burglary.` or `query(a).` — answered exactly with the session's program and
//!   evidence, one line `atom: probability` per instance. With a map attached (`:map MAP`), a query whose
//!   location is a variable (`?- constitution(X, z).`) is evaluated over the grid: a summary and a heat map;
//!   one whose location is a point (`constitution((1.2, 0.4), z)`) or a named point (`:point`) is
//!   evaluated there;
//! - a clause ending in `.` (`0.3::rain.`, `wet :- rain.`) — added to the program, which is checked again;
//!   a clause with errors is reported and not added, so the session stays usable;
//! - a command (`:help` lists them).
//!
//! Every typed line is a source of its own (`<line N>`, N counting the lines read), so a diagnostic points
//! into the line the user typed. The program is the loaded file, the clause lines accepted so far, the
//! `:set` clauses and the `:retract`ed predicates, all as sources of the compiler's driver; each query runs
//! the driver on those sources plus the query.
//!
//! `Session::eval_line` returns the text to print, so the same code serves the terminal (rustyline, in the
//! `coco repl` binary) and the data tests (`tests/repl/*.session`). No line can make it panic or stop.
//! `Session::eval_line_cancellable` runs a line so that Ctrl-C can cancel it (`interrupt`): the compiler
//! polls the line's flag beside its budgets and stops within milliseconds.
//!
//! Grounding, compilation and StaR Maps run within the same budgets as on the command line
//! ([`crate::limits`]: fitted to the machine, or the REPL's `--memory-budget` and `--node-budget`), so a
//! runaway query ends with E0406 or E0411 and the session goes on.

mod interrupt;
mod maps;

pub use interrupt::{Cancelled, Evaluated, MAX_CANCELLED_RUNNING};

use coco_compiler::{Analysis, Flags, FrontConfig};
use coco_eval::landscape_output::TerminalStyle;
use coco_eval::query::{self, QueryRequest};
use coco_eval::render::render_text;
use coco_grammar::ast::{self, Item};
use coco_grammar::{Diagnostic, FileId, SourceKind, SourceMap};
use std::collections::BTreeMap;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

/// What the caller should do after a line.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Flow {
    Continue,
    Quit,
}

/// How the session prints: the heat map's style and width, and whether to show timings (the data tests
/// turn them off, since a time is different on every run).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SessionConfig {
    pub style: TerminalStyle,
    pub heat_map_width: usize,
    pub timings: bool,
}

impl Default for SessionConfig {
    fn default() -> SessionConfig {
        SessionConfig {
            style: TerminalStyle::Plain,
            heat_map_width: 60,
            timings: false,
        }
    }
}

#[derive(Clone, Debug, Default)]
pub struct Session {
    config: SessionConfig,
    /// The budgets of grounding, compilation and StaR Maps (the command line's, see [`crate::limits`]).
    budget: QueryRequest,
    /// Set when the line being evaluated was cancelled: grounding and compilation stop at once (E0413),
    /// the other phases at their next boundary.
    cancelled: Option<Arc<AtomicBool>>,
    /// The file the program was loaded from, for `:reload` and diagnostics.
    file: Option<PathBuf>,
    /// The loaded file's text.
    text: String,
    /// The clause lines added in the session, with their source names (`<line 3>`).
    lines: Vec<(String, String)>,
    /// `:set` clauses (each replaces the program's clauses with its head), with their source names.
    set_clauses: Vec<(String, String)>,
    /// `:retract`ed predicates (`name/arity` or `name`).
    retracted: Vec<String>,
    /// The front end's analysis of [`Session::program_sources`], kept from the line that made the program
    /// what it is (`:load`, a clause line, `:set`), so that `:explain`, `:list`, `:type`, completion and
    /// the tools do not analyse the program again; `None` after a change that was not analysed as a whole.
    analysed: Option<Arc<Analysis>>,
    /// Lines read so far (names the next line's source).
    n_read: usize,
    evidence: Vec<(String, bool)>,
    /// Named points for queries (`:point home 1.2,0.4`).
    points: BTreeMap<String, [f64; 2]>,
    maps: maps::MapState,
    /// `:doubt MODEL` and `:theta ...`: landscapes are then calibrated by the doubt model.
    doubt: Option<PathBuf>,
    theta: Option<String>,
}

pub const HELP: &str = "\
queries:   constitution(x, z)   ?- burglary.   query(a).
           with a map: ?- constitution(X, z).  (landscape)   ?- constitution((1.2, 0.4), z).  (a point)
clauses:   0.3::rain.   wet :- rain.        (added to the program)
program:   :load FILE  :reload  :program  :list [PRED]  :type PRED  :set CLAUSE  :retract NAME[/ARITY]
           :evidence ATOM=true|false  :evidence  :clear
maps:      :map MAP  :grid WxH  :bbox X0,Y0,X1,Y1  :samples N  :seed S  :point NAME X,Y  :plot OUT
           :explain QUERY   (the answer broken down through the rules, at a point or the last one asked)
           :plan X1,Y1 X2,Y2   (A* over position and speed 0.2, 0.5, 1.0 m/s through the landscapes)
doubt:     :doubt MODEL  :theta controller=tuning_0,velocity=1.0,heading=0  :doubt off
           (landscapes are then P_theta(C | x): smeared by where the agent will really be)
session:   :help  :quit";

/// The commands, for completion.
pub const COMMANDS: &[&str] = &[
    ":help",
    ":quit",
    ":load",
    ":reload",
    ":program",
    ":list",
    ":type",
    ":set",
    ":retract",
    ":evidence",
    ":clear",
    ":map",
    ":grid",
    ":bbox",
    ":samples",
    ":seed",
    ":point",
    ":plot",
    ":explain",
    ":plan",
];

impl Session {
    pub fn new() -> Session {
        Session::with_config(SessionConfig::default())
    }

    /// A session printing as `config` says, within the machine-fitted budgets of the command line.
    pub fn with_config(config: SessionConfig) -> Session {
        Session {
            config,
            budget: crate::limits::machine_request(),
            ..Session::default()
        }
    }

    /// The session with other budgets (the REPL's `--memory-budget` and `--node-budget`).
    pub fn with_budget(self, budget: QueryRequest) -> Session {
        Session { budget, ..self }
    }

    /// The budgets a query runs within, and the line's cancellation flag (the compiler stops with E0413
    /// once it is set).
    fn request(&self) -> QueryRequest {
        QueryRequest {
            cancel: self.cancelled.clone().map_or_else(
                coco_compiler::Cancel::default,
                coco_compiler::Cancel::when_set,
            ),
            ..self.budget.clone()
        }
    }

    /// The bytes a StaR Map may take.
    fn memory_budget(&self) -> usize {
        self.budget
            .limits
            .map_or(coco_compiler::DEFAULT_GROUNDING_BYTES, |limits| {
                limits.max_bytes
            })
    }

    /// True once the line being evaluated was cancelled (its result is dropped: stop early).
    fn is_cancelled(&self) -> bool {
        self.cancelled
            .as_ref()
            .is_some_and(|flag| flag.load(Ordering::SeqCst))
    }

    /// Loads a file as the session's program (replacing it); returns what to print.
    pub fn load(&mut self, path: PathBuf) -> String {
        match std::fs::read_to_string(&path) {
            Ok(text) => {
                let name = path.display().to_string();
                let mut sources = SourceMap::single(name.clone(), text.clone());
                coco_eval::load::load_files(&mut sources, &path);
                let analysis = coco_compiler::analyse(&sources, &FrontConfig::default());
                let mut out = render_text(&analysis.diagnostics, &sources, false);
                if analysis.has_errors() {
                    out.push_str(&format!("not loaded: '{name}' has errors\n"));
                    return out;
                }
                self.text = text;
                self.lines.clear();
                self.set_clauses.clear();
                self.retracted.clear();
                self.file = Some(path);
                // These sources are `program_sources()` now: the file (same name) and what it loads.
                self.analysed = Some(Arc::new(analysis));
                out.push_str(&format!("loaded '{name}'\n"));
                out
            }
            Err(error) => format!("error: cannot read '{}': {error}\n", path.display()),
        }
    }

    /// Attaches a map read with `config` (the command line's map flags); returns what to print.
    pub fn attach_map(&mut self, path: PathBuf, config: &coco_eval::map::MapConfig) -> String {
        self.maps.attach_with(path, config)
    }

    /// `:explain` for a caller that holds the goal and, for a goal whose location is a variable, the
    /// point to explain at (`coco explain --at X,Y`).
    pub fn explain_at(&mut self, goal: &str, point: Option<[f64; 2]>) -> String {
        if point.is_some() {
            self.maps.set_last_point(point);
        }
        self.explain(goal)
    }

    fn name(&self) -> String {
        self.file
            .as_ref()
            .map_or_else(|| "<repl>".to_string(), |path| path.display().to_string())
    }

    /// The analysis of the session's program: the one kept from the line that made it, else a new one.
    fn program_analysis(&self) -> Arc<Analysis> {
        match &self.analysed {
            Some(analysis) => Arc::clone(analysis),
            None => Arc::new(coco_compiler::analyse(
                &self.program_sources(),
                &FrontConfig::default(),
            )),
        }
    }

    /// The program's queries as text, in order (`coco explain` without a QUERY explains each).
    pub fn queries(&self) -> Vec<String> {
        self.program_analysis()
            .program()
            .items
            .iter()
            .filter_map(|item| match item {
                Item::Query(query) => Some(coco_grammar::print::term(&query.atom)),
                _ => None,
            })
            .collect()
    }

    /// The predicate names of the program and the map's tags, for completion.
    pub fn completion_words(&self) -> Vec<String> {
        let analysis = self.program_analysis();
        let mut words: Vec<String> = analysis
            .symbols
            .predicates
            .keys()
            .map(|key| key.name.clone())
            .chain(analysis.symbols.builtins.keys().map(|key| key.name.clone()))
            .chain(self.maps.tags())
            .chain(self.points.keys().cloned())
            .collect();
        words.sort();
        words.dedup();
        words
    }

    /// The session's program as sources: the loaded file, every accepted clause line, the set clauses and
    /// the retracted predicates.
    fn program_sources(&self) -> SourceMap {
        let mut sources = SourceMap::single(self.name(), self.text.clone());
        coco_eval::load::load_files(&mut sources, std::path::Path::new(&self.name()));
        for (name, line) in &self.lines {
            sources.add(name.clone(), line.clone(), SourceKind::ReplLine);
        }
        for (idx, retracted) in self.retracted.iter().enumerate() {
            sources.add(
                format!(":retract #{}", idx + 1),
                retracted.clone(),
                SourceKind::Retract,
            );
        }
        for (name, clause) in &self.set_clauses {
            sources.add(name.clone(), clause.clone(), SourceKind::Set);
        }
        sources
    }

    /// The program sources plus a query typed now (as the current line) and the session's evidence.
    fn query_sources(&self, goal: &str) -> (SourceMap, FileId) {
        let mut sources = self.program_sources();
        let query = sources.add(self.line_name(), goal.to_string(), SourceKind::Query);
        let flags = Flags {
            evidence: self.evidence.clone(),
            ..Flags::default()
        };
        coco_compiler::add_flag_sources(&mut sources, &flags);
        (sources, query)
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
            "program" | "p" => self.program_text(),
            "list" => self.list(argument),
            "type" | "t" => self.type_of(argument),
            "set" if !argument.is_empty() => self.set(argument),
            "set" => "usage: :set CLAUSE   e.g. :set velocity(z) ~ normal(0.5, 0.1).\n".to_string(),
            "retract" if !argument.is_empty() => self.retract(argument),
            "retract" => "usage: :retract NAME/ARITY\n".to_string(),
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
                self.analysed = None;
                self.text.clear();
                self.lines.clear();
                self.set_clauses.clear();
                self.retracted.clear();
                self.evidence.clear();
                self.file = None;
                "cleared the program and the evidence\n".to_string()
            }
            "map" => self.maps.attach(argument),
            "grid" => self.maps.set_grid(argument),
            "bbox" => self.maps.set_bbox(argument),
            "samples" => self.maps.set_samples(argument),
            "seed" => self.maps.set_seed(argument),
            "point" => self.point(argument),
            "plot" => self.maps.plot(argument, &self.name()),
            "explain" | "x" => self.explain(argument),
            "plan" => self.plan(argument),
            "doubt" if argument.is_empty() => match &self.doubt {
                Some(model) => format!("doubt model '{}'\n", model.display()),
                None => {
                    "no doubt model: landscapes are not calibrated (:doubt MODEL)\n".to_string()
                }
            },
            "doubt" if argument == "off" => {
                self.doubt = None;
                "doubt model off\n".to_string()
            }
            "doubt" => {
                let path = PathBuf::from(argument);
                match coco_doubt::model::load_model(&path) {
                    Ok(model) => {
                        let out = format!(
                            "doubt model '{}' ({}); set its features with :theta\n",
                            path.display(),
                            model.schema().describe()
                        );
                        self.doubt = Some(path);
                        out
                    }
                    Err(error) => format!("error: {error}\n"),
                }
            }
            "theta" if argument.is_empty() => match &self.theta {
                Some(theta) => format!("theta {theta}\n"),
                None => "usage: :theta controller=tuning_0,velocity=1.0,heading=0\n".to_string(),
            },
            "theta" => match coco_doubt::schema::Theta::parse(argument) {
                Ok(_) => {
                    self.theta = Some(argument.to_string());
                    format!("theta {argument}\n")
                }
                Err(error) => format!("error: {error}\n"),
            },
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
        let analysis = coco_compiler::analyse(&sources, &FrontConfig::default());
        // Only problems in the new line block it; the rest of the program was accepted before.
        let in_clause: Vec<_> = analysis
            .diagnostics
            .iter()
            .filter(|d| d.span.file == file && d.is_error())
            .cloned()
            .collect();
        if !in_clause.is_empty() {
            return render_text(&in_clause, &sources, false);
        }
        // Without `:set` and `:retract` sources (which `program_sources` puts after the lines) these
        // sources are `program_sources()` with the line: the analysis is the new program's.
        let in_order = self.set_clauses.is_empty() && self.retracted.is_empty();
        self.analysed = in_order.then(|| Arc::new(analysis));
        self.lines.push((name, clause.to_string()));
        "ok\n".to_string()
    }

    /// `:set CLAUSE`: replaces the program's clauses with the clause's head, for the rest of the session
    /// (and an earlier `:set` of the same head).
    fn set(&mut self, clause: &str) -> String {
        let heads = clause_heads(clause);
        let earlier = std::mem::take(&mut self.set_clauses);
        let (replaced, kept): (Vec<_>, Vec<_>) = earlier.into_iter().partition(|(_, earlier)| {
            clause_heads(earlier)
                .iter()
                .any(|head| heads.contains(head))
        });
        self.set_clauses = kept;
        let mut sources = self.program_sources();
        let name = format!(":set ({})", self.line_name());
        let file = sources.add(name.clone(), clause.to_string(), SourceKind::Set);
        let analysis = coco_compiler::analyse(&sources, &FrontConfig::default());
        let in_clause: Vec<_> = analysis
            .diagnostics
            .iter()
            .filter(|d| d.span.file == file && d.is_error())
            .cloned()
            .collect();
        if !in_clause.is_empty() {
            // The session keeps what it had (the set clauses in another order: analysed anew when needed).
            self.set_clauses.extend(replaced);
            self.analysed = None;
            return render_text(&in_clause, &sources, false);
        }
        // The set clause is the last source of `program_sources()` too.
        self.analysed = Some(Arc::new(analysis));
        self.set_clauses.push((name, clause.to_string()));
        format!("set {clause}\n")
    }

    /// `:retract NAME/ARITY`: removes the predicate's clauses (file, lines and set clauses).
    fn retract(&mut self, head: &str) -> String {
        let mut sources = self.program_sources();
        let before = coco_compiler::analyse(&sources, &FrontConfig::default());
        let file = sources.add(self.line_name(), head.to_string(), SourceKind::Retract);
        let after = coco_compiler::analyse(&sources, &FrontConfig::default());
        let problems: Vec<Diagnostic> = after
            .diagnostics
            .iter()
            .filter(|d| d.span.file == file && d.is_error())
            .cloned()
            .collect();
        if !problems.is_empty() {
            return render_text(&problems, &sources, false);
        }
        // Set clauses come after retractions in the driver: drop the ones for this head here.
        let (name, arity) = match head.rsplit_once('/') {
            Some((name, arity)) => (name.trim(), arity.trim().parse::<usize>().ok()),
            None => (head.trim(), None),
        };
        let matches = |key: &(String, usize)| key.0 == name && arity.is_none_or(|a| a == key.1);
        let n_sets = self.set_clauses.len();
        self.set_clauses
            .retain(|(_, clause)| !clause_heads(clause).iter().any(matches));
        let removed_sets = n_sets - self.set_clauses.len();
        // The file's and the lines' clauses the retraction drops, plus the set clauses dropped above.
        let removed_program = before
            .program()
            .items
            .len()
            .saturating_sub(after.program().items.len());
        let total = removed_program + removed_sets;
        if total == 0 {
            return format!("no clause of `{head}` to retract\n");
        }
        self.retracted.push(head.to_string());
        self.analysed = None;
        format!(
            "retracted {total} clause{} of `{head}`\n",
            if total == 1 { "" } else { "s" }
        )
    }

    /// `:program`: the program as written: the file, the lines added, then the `:set` and `:retract`s.
    fn program_text(&self) -> String {
        let mut text = self.text.clone();
        let lines = self.lines.iter().map(|(_, line)| line.clone());
        let sets = self
            .set_clauses
            .iter()
            .map(|(_, clause)| format!(":set {clause}"));
        let retracts = self.retracted.iter().map(|head| format!(":retract {head}"));
        for line in lines.chain(sets).chain(retracts) {
            if !text.is_empty() && !text.ends_with('\n') {
                text.push('\n');
            }
            text.push_str(&line);
        }
        if text.trim().is_empty() {
            return "(empty program)\n".to_string();
        }
        if !text.ends_with('\n') {
            text.push('\n');
        }
        text
    }

    /// The landscape calibrated by the session's doubt model at its theta, and a line saying so; the
    /// landscape as it is without a model.
    fn calibrated(
        &self,
        grid: &coco_eval::grid::Grid,
        values: Vec<f64>,
    ) -> Result<(Vec<f64>, Option<String>), String> {
        let Some(model) = &self.doubt else {
            return Ok((values, None));
        };
        let Some(theta_text) = &self.theta else {
            return Err("a doubt model is set but no theta: give one with :theta (e.g. controller=tuning_0,velocity=1.0,heading=0)".to_string());
        };
        let theta =
            coco_doubt::schema::Theta::parse(theta_text).map_err(|error| error.to_string())?;
        let raster = coco_doubt::calibrate::Raster {
            values: &values,
            n_x: grid.n_x,
            n_y: grid.n_y,
            cell_width: grid.cell_width(),
            cell_height: grid.cell_height(),
        };
        let (calibrated, _) = coco_doubt::commands::calibrate_for_eval(
            &self.program_text_for_tools(),
            model,
            &theta,
            coco_doubt::schema::OutOfDomain::Error,
            raster,
            &coco_doubt::calibrate::CalibrationConfig::default(),
        )
        .map_err(|error| error.to_string())?;
        Ok((
            calibrated.values,
            Some(format!(
                "  calibrated by '{}' at {theta_text}\n",
                model.display()
            )),
        ))
    }

    /// The program as one text for tools that take a file's text (the planner): the file and the lines
    /// added; the `:set` clauses replace theirs as `--set` would.
    fn program_text_for_tools(&self) -> String {
        self.program_analysis()
            .program()
            .items
            .iter()
            .filter_map(coco_grammar::print::item_as_written)
            .map(|text| format!("{text}\n"))
            .collect()
    }

    /// `:list [PRED]`: the program's clauses, or those of one predicate.
    fn list(&self, predicate: &str) -> String {
        let analysis = self.program_analysis();
        let wanted = |item: &Item| -> bool {
            if predicate.is_empty() {
                return true;
            }
            let (name, arity) = match predicate.rsplit_once('/') {
                Some((name, arity)) => (name, arity.parse::<usize>().ok()),
                None => (predicate, None),
            };
            item.head_keys()
                .iter()
                .any(|(head, head_arity)| head == name && arity.is_none_or(|a| a == *head_arity))
        };
        let lines: Vec<String> = analysis
            .program()
            .items
            .iter()
            .filter(|item| wanted(item))
            .filter_map(coco_grammar::print::item_as_written)
            .map(|text| format!("{text}\n"))
            .collect();
        match (lines.is_empty(), predicate.is_empty()) {
            (true, true) => "(empty program)\n".to_string(),
            (true, false) => format!("no clause of `{predicate}`\n"),
            _ => lines.concat(),
        }
    }

    /// `:type PRED`: a builtin's declared signature and doc, or how a program predicate is defined.
    fn type_of(&self, predicate: &str) -> String {
        if predicate.is_empty() {
            return "usage: :type PRED   e.g. :type distance\n".to_string();
        }
        let name = predicate.split('/').next().unwrap_or(predicate);
        let table = coco_compiler::stdlib::builtins();
        let mut out = String::new();
        for builtin in table
            .decls
            .values()
            .filter(|builtin| builtin.key.name == name)
        {
            out.push_str(&format!(
                "{} ({} builtin)\n",
                builtin.signature(),
                builtin.kind.as_str()
            ));
            if let Some(doc) = &builtin.doc {
                for line in doc.lines() {
                    out.push_str(&format!("  {line}\n"));
                }
            }
        }
        let sources = self.program_sources();
        let analysis = self.program_analysis();
        for (key, symbol) in &analysis.symbols.predicates {
            if key.name != name {
                continue;
            }
            let places: Vec<String> = symbol
                .heads
                .iter()
                .map(|span| {
                    let line = sources
                        .get(span.file)
                        .map_or(0, |source| source.line_col(span.start).0);
                    format!("{}:{line}", sources.name(span.file))
                })
                .collect();
            out.push_str(&format!(
                "{key}: {} predicate, {} clause{} ({})\n",
                format!("{:?}", symbol.kind).to_lowercase(),
                symbol.heads.len(),
                if symbol.heads.len() == 1 { "" } else { "s" },
                places.join(", ")
            ));
        }
        if out.is_empty() {
            format!("`{predicate}` is neither a builtin nor defined by the program\n")
        } else {
            out
        }
    }

    /// `:point NAME X,Y`: a named location for queries.
    fn point(&mut self, argument: &str) -> String {
        if argument.is_empty() {
            if self.points.is_empty() {
                return "(no named points)\n".to_string();
            }
            return self
                .points
                .iter()
                .map(|(name, [x, y])| format!("{name} = ({x}, {y})\n"))
                .collect();
        }
        let Some((name, coordinates)) = argument.split_once(char::is_whitespace) else {
            return "usage: :point NAME X,Y\n".to_string();
        };
        let parsed = coco_eval::grid::parse_point(coordinates);
        let is_name = name
            .chars()
            .next()
            .is_some_and(|first| first.is_ascii_lowercase())
            && name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_');
        match (is_name, parsed) {
            (true, Some([x, y])) => {
                self.points.insert(name.to_string(), [x, y]);
                format!("point {name} = ({x}, {y})\n")
            }
            _ => "usage: :point NAME X,Y   (NAME an atom, X and Y numbers)\n".to_string(),
        }
    }

    fn answer(&mut self, goal: &str) -> String {
        if goal.is_empty() {
            return "usage: write a query atom, e.g. constitution(x, z)\n".to_string();
        }
        let (sources, query_file) = self.query_sources(goal);
        let (atom, _) = coco_grammar::parse_atom(query_file, goal);
        if let Some(atom) = &atom {
            if let Some(location) = self.location_of(atom) {
                return self.answer_over_map(goal, location);
            }
        }
        self.answer_exactly(goal, &sources)
    }

    /// The answer of the exact inference at one point (no map).
    fn answer_exactly(&self, goal: &str, sources: &SourceMap) -> String {
        let (compiled, diagnostics) = query::compile(sources, &self.request());
        if self.is_cancelled() {
            return "interrupted\n".to_string();
        }
        let no_derivation = diagnostics
            .iter()
            .any(|d| d.code == coco_grammar::Code::QueryMatchesNothing);
        let errors: Vec<_> = diagnostics.into_iter().filter(|d| d.is_error()).collect();
        if !errors.is_empty() {
            return render_text(&errors, sources, false);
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
            Err(diagnostic) => {
                let reads_map = diagnostic.code == coco_grammar::Code::NonGroundQuery;
                let mut out = render_text(&[*diagnostic], sources, false);
                if reads_map && !self.maps.is_attached() {
                    out.push_str("note: attach a map with `:map MAP` and ask with the location as a variable, e.g. `?- constitution(X, z).`\n");
                }
                out
            }
        }
    }

    /// Where a goal is to be evaluated over the map: a variable location (the landscape) or a point.
    fn location_of(&self, atom: &ast::Term) -> Option<maps::Location> {
        let first = atom.args().first()?;
        if let Some(point) = coco_eval::landscape::point_of(first) {
            return Some(maps::Location::Point(point));
        }
        match &first.kind {
            ast::TermKind::Var(_) if self.maps.is_attached() => Some(maps::Location::Everywhere),
            ast::TermKind::Atom(name) => self
                .points
                .get(name)
                .map(|point| maps::Location::Named(name.clone(), *point)),
            _ => None,
        }
    }
}

/// The predicates a clause's text defines (nothing when it does not parse).
fn clause_heads(clause: &str) -> Vec<(String, usize)> {
    let sources = SourceMap::single("clause", clause);
    coco_compiler::analyse(&sources, &FrontConfig::default())
        .program()
        .items
        .iter()
        .flat_map(Item::head_keys)
        .collect()
}
