//! One open document and what the server knows about it: the text, the parsed file, the diagnostics and
//! the symbol table, recomputed from scratch on every change (a constitution is small: parsing and checking
//! a few hundred lines takes well under a millisecond, so incremental analysis would buy nothing).
//!
//! The document goes through the compiler's driver like every other front end, so the editor shows what
//! `coco check` reports: every syntax error and every problem the checker finds in the clauses that did
//! parse. The symbol table is built in either case, so hover and completion keep working while the user is
//! half-way through a clause. Diagnostics become LSP diagnostics with their code, severity, message (the label, `help:` and
//! `note:` lines appended), and secondary labels as related information.

use super::position::PositionIndex;
use coco_compiler::FrontConfig;
use coco_compiler::Symbols;
use coco_grammar::{ast, Diagnostic, FileId, Severity, SourceMap};
use lsp_types::{
    DiagnosticRelatedInformation, DiagnosticSeverity, Location, NumberOrString, Position, Range,
    TextDocumentContentChangeEvent, Uri,
};
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::time::SystemTime;

/// The files the documents consult or load as CSV, by path, with the modification time and size they
/// had when read. Analysing a document on every keystroke reads each such file once: after that only
/// its metadata, and the text again when the time or the size changed.
#[derive(Debug, Default)]
pub struct FileCache {
    files: HashMap<PathBuf, CachedFile>,
    reads: usize,
}

#[derive(Debug)]
struct CachedFile {
    modified: SystemTime,
    len: u64,
    text: String,
}

impl FileCache {
    /// The text of the file at `path`: the cached one while its modification time and size are
    /// those it was read with, else read from disk. `None`: it cannot be read. A file system without
    /// modification times is read every time.
    pub fn read(&mut self, path: &Path) -> Option<String> {
        let metadata = std::fs::metadata(path).ok();
        let stamp = metadata
            .as_ref()
            .and_then(|metadata| Some((metadata.modified().ok()?, metadata.len())));
        if let (Some((modified, len)), Some(cached)) = (stamp, self.files.get(path)) {
            if cached.modified == modified && cached.len == len {
                return Some(cached.text.clone());
            }
        }
        self.files.remove(path);
        let text = std::fs::read_to_string(path).ok()?;
        self.reads += 1;
        if let Some((modified, len)) = stamp {
            self.files.insert(
                path.to_path_buf(),
                CachedFile {
                    modified,
                    len,
                    text: text.clone(),
                },
            );
        }
        Some(text)
    }

    /// How many times a file was read from disk.
    #[cfg(test)]
    pub fn reads(&self) -> usize {
        self.reads
    }
}

/// An open document, analysed.
#[derive(Debug)]
pub struct Document {
    pub uri: Uri,
    pub text: String,
    pub index: PositionIndex,
    pub file: ast::SourceFile,
    pub diagnostics: Vec<Diagnostic>,
    pub symbols: Symbols,
}

impl Document {
    /// [`Document::analyse_with`] with a cache of its own, for the tests.
    #[cfg(test)]
    pub fn analyse(uri: Uri, text: String) -> Document {
        Document::analyse_with(uri, text, &mut FileCache::default())
    }

    /// Parses and checks `text` through the driver.
    ///
    /// The files its `consult/1` and `csv_load/2` directives name are read through the loader the CLI
    /// uses (`coco_eval::load`), so their predicates are known here as in `coco check`; they are read
    /// through `files`, which the server keeps for all its documents, so that an edit does not read them
    /// again. What the editor shows stays in this document: diagnostics and symbol positions in the
    /// other files are left out (`coco check` reports those files).
    pub fn analyse_with(uri: Uri, text: String, files: &mut FileCache) -> Document {
        let mut sources = SourceMap::single(uri.as_str(), text.clone());
        if let Some(path) = super::features::document_path(&uri) {
            coco_eval::load::load_files_with(&mut sources, &path, &mut |path| files.read(path));
        }
        let (file, diagnostics, mut symbols) =
            coco_compiler::analyse(&sources, &FrontConfig::default()).into_parts();
        let main = FileId::default();
        keep_in_file(&mut symbols, main);
        Document {
            uri,
            index: PositionIndex::new(&text),
            text,
            file,
            diagnostics: diagnostics
                .into_iter()
                .filter(|diagnostic| diagnostic.span.file == main)
                .collect(),
            symbols,
        }
    }

    /// The text after applying the changes of a `didChange` in order: a change without a range replaces the
    /// whole text (the full sync the server asks for); one with a range replaces that range.
    pub fn changed_text(&self, changes: Vec<TextDocumentContentChangeEvent>) -> String {
        let mut text = self.text.clone();
        for change in changes {
            match change.range {
                None => text = change.text,
                Some(range) => {
                    let index = PositionIndex::new(&text);
                    let start = index.offset(&text, range.start);
                    let end = index.offset(&text, range.end).max(start);
                    text.replace_range(start..end, &change.text);
                }
            }
        }
        text
    }

    pub fn range(&self, span: coco_grammar::Span) -> Range {
        self.index.range(&self.text, span)
    }

    pub fn offset(&self, position: Position) -> usize {
        self.index.offset(&self.text, position)
    }

    /// The source text under a span (empty when the span does not fit the text).
    pub fn slice(&self, span: coco_grammar::Span) -> &str {
        self.text.get(span.range()).unwrap_or("")
    }

    /// The diagnostics as the protocol has them.
    pub fn lsp_diagnostics(&self) -> Vec<lsp_types::Diagnostic> {
        self.diagnostics
            .iter()
            .map(|diagnostic| self.lsp_diagnostic(diagnostic))
            .collect()
    }

    fn lsp_diagnostic(&self, diagnostic: &Diagnostic) -> lsp_types::Diagnostic {
        let mut message = diagnostic.message.clone();
        if !diagnostic.label.is_empty() && diagnostic.label != diagnostic.message {
            message.push_str(&format!("\n{}", diagnostic.label));
        }
        if let Some(help) = &diagnostic.help {
            message.push_str(&format!("\nhelp: {help}"));
        }
        for note in &diagnostic.notes {
            message.push_str(&format!("\nnote: {note}"));
        }
        let related: Vec<DiagnosticRelatedInformation> = diagnostic
            .secondary
            .iter()
            .map(|label| DiagnosticRelatedInformation {
                location: Location::new(self.uri.clone(), self.range(label.span)),
                message: label.message.clone(),
            })
            .collect();
        lsp_types::Diagnostic {
            range: self.range(diagnostic.span),
            severity: Some(match diagnostic.severity {
                Severity::Error => DiagnosticSeverity::ERROR,
                Severity::Warning => DiagnosticSeverity::WARNING,
            }),
            code: Some(NumberOrString::String(diagnostic.code.as_str().to_string())),
            source: Some("coco".to_string()),
            message,
            related_information: (!related.is_empty()).then_some(related),
            ..lsp_types::Diagnostic::default()
        }
    }
}

/// Drops the positions the symbol table has in other files than `file` (consulted programs, CSV rows):
/// every range the server answers with is a range of the open document.
fn keep_in_file(symbols: &mut Symbols, file: FileId) {
    for predicate in symbols.predicates.values_mut() {
        predicate.clauses.retain(|span| span.file == file);
        predicate.heads.retain(|span| span.file == file);
        predicate.uses.retain(|used| used.span.file == file);
    }
    for builtin in symbols.builtins.values_mut() {
        builtin.uses.retain(|used| used.span.file == file);
    }
    symbols
        .doubt_features
        .retain(|_, feature| feature.name_span.file == file);
    symbols
        .unresolved
        .retain(|(_, used)| used.span.file == file);
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::str::FromStr;

    fn document(text: &str) -> Result<Document, String> {
        let uri = Uri::from_str("file:///tmp/test.coco").map_err(|error| error.to_string())?;
        Ok(Document::analyse(uri, text.to_string()))
    }

    #[test]
    fn checker_diagnostics_carry_code_and_utf16_range() -> Result<(), String> {
        let diagnostics = document("% é\nb :- nope.\nquery(b).\n")?.lsp_diagnostics();
        let first = diagnostics.first().ok_or("no diagnostic")?;
        assert_eq!(
            first.code,
            Some(NumberOrString::String("E0101".to_string()))
        );
        assert_eq!(
            first.range,
            Range::new(Position::new(1, 5), Position::new(1, 9))
        );
        assert_eq!(first.severity, Some(DiagnosticSeverity::ERROR));
        Ok(())
    }

    #[test]
    fn a_syntax_error_hides_no_other_problem_and_keeps_symbols() -> Result<(), String> {
        // `b`'s clause does not parse; `c :- b` must not call `b` unknown, but `nope` is.
        let document = document("a.\nb :- a(.\nc :- a, b.\nd :- nope.\nquery(c).\nquery(d).\n")?;
        let codes: Vec<&str> = document
            .diagnostics
            .iter()
            .map(|diagnostic| diagnostic.code.as_str())
            .collect();
        assert_eq!(codes, ["E0010", "E0101"]);
        assert!(document.diagnostics[1].message.contains("nope"));
        assert!(document
            .symbols
            .predicates
            .contains_key(&coco_compiler::PredicateKey::new("c", 0)));
        Ok(())
    }

    /// The consulted program and the CSV file are read from beside the document, as `coco check`
    /// reads them: their predicates are defined, a missing file is still E0105 at its directive, and
    /// nothing of the other files' positions reaches the editor.
    #[test]
    fn consulted_and_csv_files_are_read_from_disk() -> Result<(), String> {
        let dir = std::env::temp_dir().join(format!("coco-lsp-consult-{}", std::process::id()));
        std::fs::create_dir_all(&dir).map_err(|error| error.to_string())?;
        let write = |name: &str, text: &str| {
            std::fs::write(dir.join(name), text).map_err(|error| error.to_string())
        };
        write("rules.pl", "0.5::b.\nunused_there :- b.\n")?;
        write("people.csv", "name,age\nann,30\n")?;
        let text = ":- consult(rules).\n:- csv_load('people.csv', person).\n:- consult(missing).\n\
                    a :- b, person(ann, 30).\nquery(a).\n";
        let uri = Uri::from_str(&format!("file://{}/main.pl", dir.display()))
            .map_err(|error| error.to_string())?;
        let document = Document::analyse(uri, text.to_string());
        let _ = std::fs::remove_dir_all(&dir);
        let codes: Vec<(&str, u32)> = document
            .diagnostics
            .iter()
            .map(|diagnostic| (diagnostic.code.as_str(), diagnostic.span.file.0))
            .collect();
        assert_eq!(codes, [("E0105", 0)], "{:?}", document.diagnostics);
        let b = document
            .symbols
            .predicates
            .get(&coco_compiler::PredicateKey::new("b", 0))
            .ok_or("`b` of the consulted file is not known")?;
        assert!(b.heads.is_empty() && b.clauses.is_empty());
        assert_eq!(b.uses.len(), 1);
        Ok(())
    }

    /// Editing the document reads the consulted and CSV files once; changing one on disk reads it
    /// again, and its new predicate is known.
    #[test]
    fn consulted_files_are_read_again_only_when_they_change() -> Result<(), String> {
        let dir = std::env::temp_dir().join(format!("coco-lsp-cache-{}", std::process::id()));
        std::fs::create_dir_all(&dir).map_err(|error| error.to_string())?;
        let write = |name: &str, text: &str| {
            std::fs::write(dir.join(name), text).map_err(|error| error.to_string())
        };
        write("rules.pl", "0.5::b.\n")?;
        write("people.csv", "name,age\nann,30\n")?;
        let uri = Uri::from_str(&format!("file://{}/main.pl", dir.display()))
            .map_err(|error| error.to_string())?;
        let text =
            ":- consult(rules).\n:- csv_load('people.csv', person).\na :- b, person(ann, 30).\n";
        let mut files = FileCache::default();
        let knows = |document: &Document, name: &str| {
            document
                .symbols
                .predicates
                .contains_key(&coco_compiler::PredicateKey::new(name, 0))
        };
        let first = Document::analyse_with(uri.clone(), text.to_string(), &mut files);
        assert_eq!(files.reads(), 2);
        assert!(knows(&first, "b") && !knows(&first, "c"));
        // Three edits of the document: the two files are not read again.
        for edit in [
            "query(a).\n",
            "query(a).\nq :- a.\n",
            "query(a).\nq :- c.\n",
        ] {
            let _ = Document::analyse_with(uri.clone(), format!("{text}{edit}"), &mut files);
        }
        assert_eq!(files.reads(), 2);
        // The consulted program gains `c` (and a different size, whatever the clock's resolution).
        write("rules.pl", "0.5::b.\n0.25::c.\n")?;
        let changed = Document::analyse_with(uri, format!("{text}q :- c.\n"), &mut files);
        let _ = std::fs::remove_dir_all(&dir);
        assert_eq!(files.reads(), 3);
        assert!(knows(&changed, "c"), "{:?}", changed.diagnostics);
        assert!(
            !changed.diagnostics.iter().any(|d| d.is_error()),
            "{:?}",
            changed.diagnostics
        );
        Ok(())
    }

    #[test]
    fn ranged_changes_splice_the_text() -> Result<(), String> {
        let document = document("foo.\nbar.\n")?;
        let change = TextDocumentContentChangeEvent {
            range: Some(Range::new(Position::new(1, 0), Position::new(1, 3))),
            range_length: None,
            text: "baz".to_string(),
        };
        assert_eq!(document.changed_text(vec![change]), "foo.\nbaz.\n");
        let full = TextDocumentContentChangeEvent {
            range: None,
            range_length: None,
            text: "new.".to_string(),
        };
        assert_eq!(document.changed_text(vec![full]), "new.");
        Ok(())
    }
}
