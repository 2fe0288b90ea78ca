//! The driver: the one way from sources to a checked program and from a checked program to a circuit.
//!
//! Every front end (`coco check`, `query`, `compile`, `emit`, `eval`, the REPL, the language server, the
//! test harness) calls [`analyse`] and, when it needs a circuit, [`compile`]. There is no other
//! parse-then-check path in the toolchain. The driver does no IO: the caller puts every text into a
//! [`SourceMap`] (the program file, `--set` clauses, `--query` and `--evidence` atoms, REPL lines), each a
//! source of its own, so that a diagnostic points into the text the user typed.
//!
//! [`analyse`] parses each source tolerantly and merges them into one program:
//! - program sources (files and REPL lines) contribute their items in order;
//! - each `--set` source must be one clause; it replaces every program clause with the same head predicate;
//! - `--query` sources replace the program's `query/1` directives;
//! - `--evidence` sources override the program's evidence on the same atom (two flags that disagree are an
//!   error).
//!
//! The checker then runs on everything that parsed, even when a source has syntax errors: the parser
//! records the names a skipped clause mentions, and the checker keeps quiet about those, so one syntax error
//! hides no other problem. A [`Checked`] program exists only when no source has an error; compilation takes
//! nothing else.

use crate::check::{self, CheckConfig, Symbols};
use crate::compile::{self, CompileConfig, CompiledProgram};
use crate::library;
use crate::stdlib;
use coco_grammar::ast::{self, Item};
use coco_grammar::diagnostic::has_errors;
use coco_grammar::{Code, Diagnostic, FileId, SourceKind, SourceMap, Span};
use std::collections::BTreeSet;

/// What the caller asks of the front end.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct FrontConfig {
    /// A missing `constitution/2` entry clause in a program without a query is an error (evaluating a
    /// landscape needs something to evaluate) rather than warning W0401.
    pub require_constitution: bool,
    /// For a landscape: the atom that stands for the evaluated cell. A query whose first argument (the
    /// location) is a variable gets that variable replaced by this atom before checking, since the
    /// location is bound in every cell (`constitution(X, z)` is checked as `constitution(x, z)`).
    pub location_atom: Option<&'static str>,
}

/// Everything the front end found: the merged program, its symbol table (the language server wants it
/// even when there are errors), and every diagnostic of every source, sorted by source and position.
#[derive(Clone, Debug)]
pub struct Analysis {
    pub diagnostics: Vec<Diagnostic>,
    pub symbols: Symbols,
    program: ast::SourceFile,
    /// The library clauses the program calls (`library.rs`): checked with it, kept apart so that the
    /// program and its symbols show only what the user wrote; compilation gets both.
    library: Vec<Item>,
}

/// A program that parsed and checked without errors: the only input compilation takes.
#[derive(Clone, Debug)]
pub struct Checked {
    program: ast::SourceFile,
    symbols: Symbols,
}

impl Analysis {
    pub fn has_errors(&self) -> bool {
        has_errors(&self.diagnostics)
    }

    /// The merged program as parsed (after `--set`, `--query` and `--evidence`), errors or not.
    pub fn program(&self) -> &ast::SourceFile {
        &self.program
    }

    /// The merged program, its diagnostics and its symbols, without a copy of the program (the language
    /// server keeps all three).
    pub fn into_parts(self) -> (ast::SourceFile, Vec<Diagnostic>, Symbols) {
        (self.program, self.diagnostics, self.symbols)
    }

    /// The checked program, or `None` when a diagnostic is an error; the diagnostics either way.
    pub fn into_checked(self) -> (Option<Checked>, Vec<Diagnostic>) {
        if has_errors(&self.diagnostics) {
            return (None, self.diagnostics);
        }
        let mut program = self.program;
        program.items.extend(self.library);
        let checked = Checked {
            program,
            symbols: self.symbols,
        };
        (Some(checked), self.diagnostics)
    }
}

impl Checked {
    pub fn program(&self) -> &ast::SourceFile {
        &self.program
    }

    pub fn symbols(&self) -> &Symbols {
        &self.symbols
    }

    /// The program's queries (after `--query`), in source order.
    pub fn queries(&self) -> impl Iterator<Item = &ast::Query> {
        self.program.items.iter().filter_map(|item| match item {
            Item::Query(query) => Some(query),
            _ => None,
        })
    }

    /// The program's `doubt_feature` declarations, in source order (the doubt model's schema).
    pub fn doubt_features(&self) -> impl Iterator<Item = &ast::DoubtFeature> {
        self.program.items.iter().filter_map(|item| match item {
            Item::DoubtFeature(feature) => Some(feature),
            _ => None,
        })
    }
}

/// Texts given beside a program file on the command line (or by a library caller): each becomes a source
/// of its own in [`flag_sources`].
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Flags {
    /// Clauses that replace the program's clauses with the same head (`--set`).
    pub set: Vec<String>,
    /// Atoms that replace the program's queries (`--query`).
    pub queries: Vec<String>,
    /// Atoms with their truth value (`--evidence ATOM=BOOL`).
    pub evidence: Vec<(String, bool)>,
}

/// The sources of one run: the program file first, then one source per flag value, named after its flag
/// (`--set`, `--set #2`, ...), which is the label its diagnostics show.
pub fn flag_sources(file_name: &str, text: &str, flags: &Flags) -> SourceMap {
    let mut sources = SourceMap::single(file_name, text);
    add_flag_sources(&mut sources, flags);
    sources
}

/// Adds one source per flag value to `sources` (see [`flag_sources`]).
pub fn add_flag_sources(sources: &mut SourceMap, flags: &Flags) {
    let name = |flag: &str, idx: usize| match idx {
        0 => flag.to_string(),
        _ => format!("{flag} #{}", idx + 1),
    };
    for (idx, clause) in flags.set.iter().enumerate() {
        sources.add(name("--set", idx), clause.clone(), SourceKind::Set);
    }
    for (idx, query) in flags.queries.iter().enumerate() {
        sources.add(name("--query", idx), query.clone(), SourceKind::Query);
    }
    for (idx, (atom, value)) in flags.evidence.iter().enumerate() {
        sources.add(
            name("--evidence", idx),
            atom.clone(),
            SourceKind::Evidence(*value),
        );
    }
}

/// The files that the `consult/1` and `csv_load/2` directives of source `file` name, for a front end to
/// read (`coco_compiler::load`); none for an id of another map.
pub fn load_requests(sources: &SourceMap, file: FileId) -> Vec<crate::load::Request> {
    let text = sources.text(file);
    // A lexer pass first: parsing a large source twice (here and in `analyse`) doubled the front end's
    // time and peak memory for a source that loads nothing, which is nearly every source.
    if !coco_grammar::mentions(text, crate::load::DIRECTIVES) {
        return Vec::new();
    }
    let (parsed, _) = coco_grammar::parse(file, text);
    crate::load::requests(&parsed)
}

/// Parses every source, merges them into one program, and checks it.
pub fn analyse(sources: &SourceMap, config: &FrontConfig) -> Analysis {
    let mut diagnostics = Vec::new();
    let mut program = ast::SourceFile::default();
    let mut set_clauses = Vec::new();
    let mut flag_queries = Vec::new();
    let mut flag_evidence: Vec<ast::Evidence> = Vec::new();
    let mut retracted = Vec::new();
    for (file, source) in sources.iter() {
        match source.kind {
            SourceKind::File | SourceKind::ReplLine | SourceKind::Consulted => {
                let (parsed, parse_diagnostics) = coco_grammar::parse(file, &source.text);
                diagnostics.extend(parse_diagnostics);
                program.items.extend(parsed.items);
                program.unparsed_names.extend(parsed.unparsed_names);
            }
            SourceKind::Set => {
                let (parsed, parse_diagnostics) = coco_grammar::parse(file, &source.text);
                let failed = has_errors(&parse_diagnostics);
                diagnostics.extend(parse_diagnostics);
                program.unparsed_names.extend(parsed.unparsed_names);
                match parsed.items.as_slice() {
                    [Item::Clause(_)] => set_clauses.extend(parsed.items),
                    _ if failed => {}
                    _ => diagnostics.push(not_one_clause(file, &source.text)),
                }
            }
            SourceKind::Query => {
                let (atom, atom_diagnostics) = coco_grammar::parse_atom(file, &source.text);
                diagnostics.extend(atom_diagnostics);
                if let Some(atom) = atom {
                    let span = atom.span;
                    flag_queries.push(Item::Query(ast::Query {
                        atom,
                        negated: false,
                        rule: false,
                        span,
                    }));
                }
            }
            SourceKind::Evidence(value) => {
                let (atom, atom_diagnostics) = coco_grammar::parse_atom(file, &source.text);
                diagnostics.extend(atom_diagnostics);
                if let Some(atom) = atom {
                    add_flag_evidence(&mut flag_evidence, atom, value, &mut diagnostics);
                }
            }
            SourceKind::Retract => {
                retracted.push(retract_key(file, &source.text, &mut diagnostics))
            }
            SourceKind::Stdlib | SourceKind::Csv => {}
        }
    }
    for (name, arity) in retracted.into_iter().flatten() {
        program.items.retain(|item| {
            item.head_keys()
                .iter()
                .all(|(head, head_arity)| *head != name || arity.is_some_and(|a| a != *head_arity))
        });
    }
    replace_by_head(&mut program, set_clauses);
    if !flag_queries.is_empty() {
        program.items.retain(|item| !matches!(item, Item::Query(_)));
        program.items.extend(flag_queries);
    }
    override_evidence(&mut program, flag_evidence);
    if let Some(location_atom) = config.location_atom {
        bind_locations(&mut program, location_atom);
    }

    crate::load::resolve(&mut program, sources, &mut diagnostics);
    check::negative_heads::rewrite(&mut program, &mut diagnostics);
    library::add_called(&mut program);
    let check_config = CheckConfig {
        require_constitution: config.require_constitution,
    };
    let report = check::check(&program, &check_config);
    let unknown_fails = program.items.iter().any(|item| {
        matches!(item, Item::Directive(term)
            if term.functor() == Some(("unknown", 1))
                && matches!(&term.args()[0].kind, ast::TermKind::Atom(mode) if mode == "fail"))
    });
    diagnostics.extend(
        report
            .diagnostics
            .into_iter()
            .filter(|diagnostic| !library::is_about_library(diagnostic))
            .map(|diagnostic| {
                // ProbLog's `:- unknown(fail).`: an undefined predicate's calls fail (the grounder
                // finds no clause for them); still said, as a warning.
                if unknown_fails && diagnostic.code == Code::UnknownPredicate {
                    let mut warning = diagnostic
                        .with_severity(coco_grammar::Severity::Warning)
                        .with_note("`:- unknown(fail).` is given: the call fails");
                    warning.code = Code::UnknownPredicateFails;
                    warning
                } else {
                    diagnostic
                }
            }),
    );
    sort_diagnostics(&mut diagnostics);
    cap_per_source(&mut diagnostics);
    let (library, items): (Vec<Item>, Vec<Item>) = std::mem::take(&mut program.items)
        .into_iter()
        .partition(|item| item.span().file == library::LIBRARY_FILE);
    program.items = items;
    let mut symbols = report.symbols;
    library::forget_library_places(&mut symbols);
    Analysis {
        diagnostics,
        symbols,
        program,
        library,
    }
}

/// Grounds and compiles a checked program into its circuit; `config.queries`, when given, replaces the
/// program's queries (a landscape binds the location of its query first).
pub fn compile(
    checked: &Checked,
    config: &CompileConfig,
) -> (Option<CompiledProgram>, Vec<Diagnostic>) {
    let kinds = stdlib::builtin_kinds();
    let (compiled, mut diagnostics) = compile::compile(&checked.program, &kinds, config);
    sort_diagnostics(&mut diagnostics);
    (compiled, diagnostics)
}

/// Sorts by source, then primary span start, then end, then code; stable, so equal keys keep the phases'
/// order and output is the same on every run.
pub fn sort_diagnostics(diagnostics: &mut [Diagnostic]) {
    diagnostics.sort_by_key(|diagnostic| {
        (
            diagnostic.span.file,
            diagnostic.span.start,
            diagnostic.span.end,
            diagnostic.code,
        )
    });
}

/// `name/arity` or `name` (every arity); `None` with E0017 for anything else.
fn retract_key(
    file: FileId,
    text: &str,
    diagnostics: &mut Vec<Diagnostic>,
) -> Option<(String, Option<usize>)> {
    let text = text.trim();
    let (name, arity) = match text.rsplit_once('/') {
        Some((name, arity)) => (name.trim(), arity.trim().parse::<usize>().ok().map(Some)),
        None => (text, Some(None)),
    };
    let is_name = name
        .chars()
        .next()
        .is_some_and(|first| first.is_ascii_lowercase())
        && name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_');
    match arity {
        Some(arity) if is_name => Some((name.to_string(), arity)),
        _ => {
            diagnostics.push(
                Diagnostic::new(
                    Code::NotAnAtom,
                    Span::in_file(file, 0, text.len()),
                    format!("`{text}` names no predicate"),
                )
                .with_label("expected `name/arity` or `name`"),
            );
            None
        }
    }
}

/// How many diagnostics of one source are shown; the rest become one summary (rendering thousands of
/// problems of a generated or binary file costs more than it tells).
pub const MAX_DIAGNOSTICS_PER_SOURCE: usize = 200;

/// Keeps the first [`MAX_DIAGNOSTICS_PER_SOURCE`] diagnostics of each source (the list is sorted by
/// source) and replaces the rest with one E0019 saying how many errors and warnings were left out; it is
/// an error when an error was left out, so the exit code does not change.
fn cap_per_source(diagnostics: &mut Vec<Diagnostic>) {
    let mut capped: Vec<Diagnostic> = Vec::with_capacity(diagnostics.len().min(1024));
    let mut current: Option<FileId> = None;
    let mut shown = 0;
    let mut left_out: Vec<Diagnostic> = Vec::new();
    let flush = |left_out: &mut Vec<Diagnostic>, capped: &mut Vec<Diagnostic>| {
        let Some(first) = left_out.first() else {
            return;
        };
        let errors = left_out.iter().filter(|d| d.is_error()).count();
        let warnings = left_out.len() - errors;
        let mut summary = Diagnostic::new(
            Code::TooManyDiagnostics,
            Span::in_file(
                first.span.file,
                first.span.start as usize,
                first.span.end as usize,
            ),
            format!(
                "{errors} more errors and {warnings} more warnings in this source are not shown"
            ),
        )
        .with_label("the first of them")
        .with_help(format!(
            "the first {MAX_DIAGNOSTICS_PER_SOURCE} problems of a source are shown; fix those first"
        ));
        if errors == 0 {
            summary.severity = coco_grammar::Severity::Warning;
        }
        capped.push(summary);
        left_out.clear();
    };
    for diagnostic in diagnostics.drain(..) {
        if current != Some(diagnostic.span.file) {
            flush(&mut left_out, &mut capped);
            current = Some(diagnostic.span.file);
            shown = 0;
        }
        if shown < MAX_DIAGNOSTICS_PER_SOURCE {
            shown += 1;
            capped.push(diagnostic);
        } else {
            left_out.push(diagnostic);
        }
    }
    flush(&mut left_out, &mut capped);
    *diagnostics = capped;
}

fn not_one_clause(file: FileId, text: &str) -> Diagnostic {
    Diagnostic::new(
        Code::NotOneClause,
        Span::in_file(file, 0, text.len()),
        "a set clause must be exactly one clause",
    )
    .with_label("expected one clause, such as `velocity(z) ~ normal(0.7, 0.1).`")
    .with_help("give each replacement clause its own `--set`")
}

/// Replaces a variable first argument of every query by the location atom.
fn bind_locations(program: &mut ast::SourceFile, location_atom: &str) {
    for item in &mut program.items {
        let Item::Query(query) = item else {
            continue;
        };
        let location = match query.atom.args().first().map(|arg| &arg.kind) {
            Some(ast::TermKind::Var(name)) => name.clone(),
            _ => continue,
        };
        query.atom.substitute_var(&location, location_atom);
    }
}

/// Drops the program's clauses whose head predicate a set clause defines, then adds the set clauses.
fn replace_by_head(program: &mut ast::SourceFile, set_clauses: Vec<Item>) {
    if set_clauses.is_empty() {
        return;
    }
    let replaced: BTreeSet<(String, usize)> =
        set_clauses.iter().flat_map(Item::head_keys).collect();
    program
        .items
        .retain(|item| item.head_keys().iter().all(|key| !replaced.contains(key)));
    program.items.extend(set_clauses);
}

/// Adds one `--evidence` atom; the same atom twice with different values is an error at the second.
fn add_flag_evidence(
    flag_evidence: &mut Vec<ast::Evidence>,
    atom: ast::Term,
    value: bool,
    diagnostics: &mut Vec<Diagnostic>,
) {
    let text = coco_grammar::print::term(&atom);
    if let Some(earlier) = flag_evidence
        .iter()
        .find(|evidence| coco_grammar::print::term(&evidence.atom) == text)
    {
        if earlier.value != value {
            diagnostics.push(
                Diagnostic::new(
                    Code::ContradictoryEvidence,
                    atom.span,
                    format!("`{text}` is given as evidence both true and false"),
                )
                .with_label(format!("here it is {value}"))
                .with_secondary(earlier.span, format!("here it is {}", earlier.value)),
            );
        }
        return;
    }
    let span = atom.span;
    flag_evidence.push(ast::Evidence {
        atom,
        value,
        rule: false,
        span,
    });
}

/// The command line's evidence replaces the program's evidence on the same atom.
fn override_evidence(program: &mut ast::SourceFile, flag_evidence: Vec<ast::Evidence>) {
    if flag_evidence.is_empty() {
        return;
    }
    let overridden: BTreeSet<String> = flag_evidence
        .iter()
        .map(|evidence| coco_grammar::print::term(&evidence.atom))
        .collect();
    program.items.retain(|item| match item {
        Item::Evidence(evidence) => {
            !overridden.contains(&coco_grammar::print::term(&evidence.atom))
        }
        _ => true,
    });
    program
        .items
        .extend(flag_evidence.into_iter().map(Item::Evidence));
}
