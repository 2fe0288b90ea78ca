//! ProbLog's file directives: `:- consult(File).` (another program's clauses join this one) and
//! `:- csv_load(File, Predicate).` (`library(db)`: one fact `Predicate(V1, ..., Vn)` per row of a CSV
//! file).
//!
//! The compiler does no IO, so the work is split. A front end asks `driver::load_requests` which files a source
//! names, reads them (`coco_eval::load::load_files`) and adds each to the source map under the name
//! [`candidates`] gives (a consulted program as [`SourceKind::Consulted`], a CSV text as
//! [`SourceKind::Csv`]). The driver then calls [`resolve`]: a consulted program's clauses are already in
//! the merged program (consulted sources are parsed like the file); a CSV source becomes facts, each
//! with the span of its row; a file that no source holds is E0105 at the directive.
//!
//! ProbLog's rules, followed here (`problog/clausedb.py`, `problog/library/db.py`): a relative name is
//! resolved against the directory of the file whose directive names it; `consult` also tries the name
//! with `.pl` appended; a file is consulted once. A CSV file's first row names the columns (only their
//! number matters); the first data row decides each column's type: an integer, else a float, else text
//! (an atom, its value trimmed); a later value that does not fit its column's type is an error naming
//! the file and row, as is a row with another number of fields; empty rows are skipped.

use coco_grammar::ast::{self, Head, Item, Term, TermKind};
use coco_grammar::{Code, Diagnostic, FileId, SourceKind, SourceMap, Span};

/// What a directive asks a front end to read.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LoadKind {
    /// `consult/1`: a program (`.pl` appended when the name alone is no file).
    Consult,
    /// `csv_load/2`: a CSV file, read as it is named.
    Csv,
}

/// One file a source's directive names: the name as written and the span of the directive's argument.
#[derive(Clone, Debug, PartialEq)]
pub struct Request {
    pub kind: LoadKind,
    pub name: String,
    pub span: Span,
}

/// The directives that load files (a source that names neither loads nothing).
pub const DIRECTIVES: &[&str] = &["consult", "csv_load"];

/// The files the directives of one parsed source name, in order.
pub fn requests(file: &ast::SourceFile) -> Vec<Request> {
    let mut found = Vec::new();
    for item in &file.items {
        if let Item::Directive(term) = item {
            directive_requests(term, &mut found);
        }
    }
    found
}

fn directive_requests(term: &Term, found: &mut Vec<Request>) {
    match (term.functor(), term.args()) {
        (Some(("consult", 1)), [names]) => {
            for name in consult_names(names) {
                found.push(Request {
                    kind: LoadKind::Consult,
                    name: name.0,
                    span: name.1,
                });
            }
        }
        (Some(("csv_load", 2)), [name, _]) => {
            if let Some(text) = atom_text(name) {
                found.push(Request {
                    kind: LoadKind::Csv,
                    name: text,
                    span: name.span,
                });
            }
        }
        _ => {}
    }
}

/// The file names of `consult(a)` or `consult([a, 'b.pl'])`, with their spans.
fn consult_names(names: &Term) -> Vec<(String, Span)> {
    match &names.kind {
        TermKind::List(items, None) => items
            .iter()
            .filter_map(|item| Some((atom_text(item)?, item.span)))
            .collect(),
        _ => atom_text(names)
            .map(|text| vec![(text, names.span)])
            .unwrap_or_default(),
    }
}

fn atom_text(term: &Term) -> Option<String> {
    match &term.kind {
        TermKind::Atom(text) | TermKind::Str(text) => Some(text.clone()),
        _ => None,
    }
}

/// The source names a request made from the source named `from` may have, in the order a front end
/// tries them: the name joined to `from`'s directory (absolute names as they are), then for `consult`
/// the same with `.pl` appended.
pub fn candidates(from: &str, kind: LoadKind, name: &str) -> Vec<String> {
    let base = std::path::Path::new(from)
        .parent()
        .unwrap_or(std::path::Path::new(""));
    let joined = base.join(name).display().to_string();
    match kind {
        LoadKind::Consult => vec![joined.clone(), format!("{joined}.pl")],
        LoadKind::Csv => vec![joined],
    }
}

/// Checks every `consult/1` and `csv_load/2` directive of `program` against the sources the front end
/// read, and adds the facts of each CSV file.
pub(crate) fn resolve(
    program: &mut ast::SourceFile,
    sources: &SourceMap,
    diagnostics: &mut Vec<Diagnostic>,
) {
    let mut facts = Vec::new();
    let mut unloaded = Vec::new();
    for item in &program.items {
        let Item::Directive(term) = item else {
            continue;
        };
        let from = sources.name(term.span.file);
        match (term.functor(), term.args()) {
            (Some(("consult", 1)), [names]) => {
                let listed = consult_names(names);
                if listed.is_empty() {
                    diagnostics.push(malformed(
                        names,
                        "consult/1",
                        "a file name or a list of them",
                    ));
                }
                for (name, span) in listed {
                    if find(sources, from, LoadKind::Consult, &name).is_none() {
                        diagnostics.push(not_read(
                            span,
                            "consult/1",
                            from,
                            LoadKind::Consult,
                            &name,
                        ));
                    }
                }
            }
            (Some(("csv_load", 2)), [name, predicate]) => {
                let Some(file_name) = atom_text(name) else {
                    diagnostics.push(malformed(name, "csv_load/2", "a file name"));
                    continue;
                };
                let TermKind::Atom(predicate) = &predicate.kind else {
                    diagnostics.push(malformed(predicate, "csv_load/2", "a predicate name"));
                    continue;
                };
                match find(sources, from, LoadKind::Csv, &file_name) {
                    Some(file) => {
                        csv_facts(file, sources, predicate, &mut facts, diagnostics);
                    }
                    None => {
                        diagnostics.push(not_read(
                            name.span,
                            "csv_load/2",
                            from,
                            LoadKind::Csv,
                            &file_name,
                        ));
                        // Its uses are not unknown: the file that defines them is the problem.
                        unloaded.push(predicate.clone());
                    }
                }
            }
            _ => {}
        }
    }
    program.items.extend(facts);
    program.unparsed_names.extend(unloaded);
}

/// The source a request names, if the front end read it.
fn find(sources: &SourceMap, from: &str, kind: LoadKind, name: &str) -> Option<FileId> {
    let wanted: &[SourceKind] = match kind {
        // A program may consult a file that is already there (itself, or the program that consults it).
        LoadKind::Consult => &[SourceKind::Consulted, SourceKind::File],
        LoadKind::Csv => &[SourceKind::Csv],
    };
    let names = candidates(from, kind, name);
    sources
        .iter()
        .find(|(_, source)| wanted.contains(&source.kind) && names.contains(&source.name))
        .map(|(id, _)| id)
}

fn malformed(term: &Term, directive: &str, expected: &str) -> Diagnostic {
    Diagnostic::new(
        Code::MalformedDirective,
        term.span,
        format!("`{directive}` expects {expected} here"),
    )
    .with_label(format!("expected {expected}"))
}

fn not_read(span: Span, directive: &str, from: &str, kind: LoadKind, name: &str) -> Diagnostic {
    let tried = candidates(from, kind, name)
        .into_iter()
        .map(|candidate| format!("'{candidate}'"))
        .collect::<Vec<_>>()
        .join(" or ");
    Diagnostic::new(
        Code::LoadFailed,
        span,
        format!("cannot read the file `{name}` that `{directive}` names"),
    )
    .with_label(format!("no file {tried}"))
    .with_note("a relative name is resolved against the directory of the file that names it")
}

/// A CSV column's type, decided by the first data row as ProbLog does.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Column {
    Integer,
    Float,
    Text,
}

impl Column {
    fn of(field: &str) -> Column {
        let field = field.trim();
        if field.parse::<i64>().is_ok() {
            Column::Integer
        } else if field.parse::<f64>().is_ok_and(f64::is_finite) {
            Column::Float
        } else {
            Column::Text
        }
    }

    fn name(self) -> &'static str {
        match self {
            Column::Integer => "an integer",
            Column::Float => "a float",
            Column::Text => "text",
        }
    }

    fn value(self, field: &str, span: Span) -> Option<Term> {
        let field = field.trim();
        let kind = match self {
            Column::Integer => TermKind::Int(field.parse().ok()?),
            Column::Float => {
                let value: f64 = field.parse().ok()?;
                if !value.is_finite() {
                    return None;
                }
                TermKind::Float(value)
            }
            Column::Text => TermKind::Atom(field.to_string()),
        };
        Some(Term::new(kind, span))
    }
}

/// The facts of one CSV source: one per data row, spans on the row's line.
fn csv_facts(
    file: FileId,
    sources: &SourceMap,
    predicate: &str,
    facts: &mut Vec<Item>,
    diagnostics: &mut Vec<Diagnostic>,
) {
    let text = sources.text(file);
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(true)
        .flexible(true)
        .from_reader(text.as_bytes());
    let width = match reader.headers() {
        Ok(header) => header.len(),
        Err(error) => {
            diagnostics.push(bad_row(file, text, &error, "the header row is not CSV"));
            return;
        }
    };
    let mut columns: Option<Vec<Column>> = None;
    for record in reader.records() {
        let record = match record {
            Ok(record) => record,
            Err(error) => {
                diagnostics.push(bad_row(file, text, &error, "this row is not CSV"));
                return;
            }
        };
        let start = record
            .position()
            .map_or(0, |position| position.byte() as usize);
        let span = line_span(file, text, start);
        let row = record.position().map_or(0, csv::Position::line);
        if record.is_empty() || (record.len() == 1 && record[0].trim().is_empty()) {
            continue;
        }
        if record.len() != width {
            diagnostics.push(
                Diagnostic::new(
                    Code::LoadFailed,
                    span,
                    format!(
                        "row {row} of `{}` has {} fields, its header {width}",
                        sources.name(file),
                        record.len()
                    ),
                )
                .with_label(format!("expected {width} fields")),
            );
            continue;
        }
        let types = columns.get_or_insert_with(|| record.iter().map(Column::of).collect());
        let mut args = Vec::with_capacity(width);
        for (idx, (field, column)) in record.iter().zip(types.iter()).enumerate() {
            match column.value(field, span) {
                Some(value) => args.push(value),
                None => {
                    diagnostics.push(
                        Diagnostic::new(
                            Code::LoadFailed,
                            span,
                            format!(
                                "row {row} of `{}`: column {} holds `{}`, not {}",
                                sources.name(file),
                                idx + 1,
                                field.trim(),
                                column.name()
                            ),
                        )
                        .with_label(format!("expected {}", column.name()))
                        .with_note(
                            "a column's type is that of its value in the first data row, as in ProbLog",
                        ),
                    );
                    break;
                }
            }
        }
        if args.len() != width {
            continue;
        }
        let atom = Term::new(TermKind::Compound(predicate.to_string(), args), span);
        facts.push(Item::Clause(ast::Clause {
            head: Head::Atom { prob: None, atom },
            body: None,
            doc: None,
            span,
        }));
    }
}

/// The span of the line that starts at or contains byte `start`.
fn line_span(file: FileId, text: &str, start: usize) -> Span {
    let start = start.min(text.len());
    let end = text
        .get(start..)
        .and_then(|rest| rest.find(['\n', '\r']))
        .map_or(text.len(), |offset| start + offset);
    Span::in_file(file, start, end)
}

fn bad_row(file: FileId, text: &str, error: &csv::Error, message: &str) -> Diagnostic {
    let start = error
        .position()
        .map_or(0, |position| position.byte() as usize);
    Diagnostic::new(Code::LoadFailed, line_span(file, text, start), message)
        .with_label(error.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn facts_of(csv: &str) -> (Vec<String>, Vec<String>) {
        let mut sources = SourceMap::single("dir/p.pl", ":- csv_load('d.csv', d).\n");
        sources.add("dir/d.csv", csv, SourceKind::Csv);
        let (mut program, _) = coco_grammar::parse(FileId::default(), sources.text(FileId(0)));
        let mut diagnostics = Vec::new();
        resolve(&mut program, &sources, &mut diagnostics);
        let facts = program
            .items
            .iter()
            .filter_map(|item| match item {
                Item::Clause(clause) => match &clause.head {
                    Head::Atom { atom, .. } => Some(coco_grammar::print::term(atom)),
                    _ => None,
                },
                _ => None,
            })
            .collect();
        let messages = diagnostics.iter().map(|d| d.message.clone()).collect();
        (facts, messages)
    }

    #[test]
    fn rows_become_facts_typed_by_the_first_row() {
        let (facts, messages) = facts_of("name,age,score\nalice,30,2.5\n\nbob, 41 ,1\n");
        assert_eq!(facts, ["d(alice, 30, 2.5)", "d(bob, 41, 1.0)"]);
        assert!(messages.is_empty(), "{messages:?}");
    }

    #[test]
    fn a_bad_row_is_named_with_its_file_and_row() {
        let (facts, messages) = facts_of("name,age\nalice,30\nbob,x\ncarol\n");
        assert_eq!(facts, ["d(alice, 30)"]);
        assert_eq!(
            messages,
            [
                "row 3 of `dir/d.csv`: column 2 holds `x`, not an integer",
                "row 4 of `dir/d.csv` has 1 fields, its header 2"
            ]
        );
    }

    #[test]
    fn names_resolve_against_the_naming_file() {
        assert_eq!(
            candidates("a/b/p.pl", LoadKind::Consult, "q"),
            ["a/b/q", "a/b/q.pl"]
        );
        assert_eq!(candidates("p.pl", LoadKind::Csv, "d.csv"), ["d.csv"]);
        assert_eq!(
            candidates("a/p.pl", LoadKind::Csv, "/x/d.csv"),
            ["/x/d.csv"]
        );
    }
}
