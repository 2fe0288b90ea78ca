//! The sources of one run: the program file and every piece of text the user gave elsewhere (a `--set`
//! clause, a `--query` or `--evidence` atom, a line typed at the REPL, a stdlib file).
//!
//! Each source has a [`FileId`] (its index here), a name that diagnostics show as their label (`alarm.pl`,
//! `--set #1`, `repl:3`), its text, and a kind. Spans carry the `FileId`, so rendering looks the text up
//! here; nothing is padded or concatenated to make offsets line up. The map only grows: ids stay valid for
//! the whole run, and a REPL session adds one source per line it reads.

use crate::span::{FileId, LineIndex};

/// Where a source came from; it decides how the driver reads it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum SourceKind {
    /// A program file (or an editor buffer, or the text a REPL session loaded).
    File,
    /// A clause given with `--set` (or the REPL's `:set`): replaces the program's clauses with its head.
    Set,
    /// An atom given with `--query`.
    Query,
    /// An atom given with `--evidence ATOM=BOOL`: the text is the atom alone, the value is here.
    Evidence(bool),
    /// A clause or directive typed at the REPL, added to the program.
    ReplLine,
    /// A predicate to remove (the REPL's `:retract`): `name/arity`, or `name` for every arity. The
    /// program's clauses with that head are dropped before set clauses are added.
    Retract,
    /// One of the embedded `stdlib/*.coco` files.
    Stdlib,
    /// A program file named by a `:- consult(File).` directive, read by the front end: its clauses join
    /// the program's. Its name is the path as the driver resolves it (`coco_compiler::load`).
    Consulted,
    /// The text of a CSV file named by a `:- csv_load(File, Predicate).` directive, read by the front
    /// end; the driver turns its rows into facts (spans point into this text, so a bad row is shown
    /// at its line).
    Csv,
}

/// One source: its name (the label diagnostics show), its text and its kind.
#[derive(Clone, Debug)]
pub struct Source {
    pub name: String,
    pub text: String,
    pub kind: SourceKind,
    line_index: LineIndex,
}

impl Source {
    /// 1-based (line, column) of a byte offset in this source.
    pub fn line_col(&self, offset: u32) -> (usize, usize) {
        self.line_index.line_col(offset)
    }

    pub fn line_index(&self) -> &LineIndex {
        &self.line_index
    }
}

/// Every source of a run, indexed by [`FileId`].
#[derive(Clone, Debug, Default)]
pub struct SourceMap {
    sources: Vec<Source>,
}

impl SourceMap {
    pub fn new() -> SourceMap {
        SourceMap::default()
    }

    /// A map holding one program file.
    pub fn single(name: impl Into<String>, text: impl Into<String>) -> SourceMap {
        let mut sources = SourceMap::new();
        sources.add(name, text, SourceKind::File);
        sources
    }

    /// Adds a source and returns its id.
    pub fn add(
        &mut self,
        name: impl Into<String>,
        text: impl Into<String>,
        kind: SourceKind,
    ) -> FileId {
        let text = text.into();
        let id = FileId(u32::try_from(self.sources.len()).unwrap_or(u32::MAX));
        self.sources.push(Source {
            name: name.into(),
            line_index: LineIndex::new(&text),
            text,
            kind,
        });
        id
    }

    /// The source `id`; `None` for an id of another map.
    pub fn get(&self, id: FileId) -> Option<&Source> {
        self.sources.get(id.0 as usize)
    }

    /// The name of source `id`, or `?` for an id of another map.
    pub fn name(&self, id: FileId) -> &str {
        self.get(id).map_or("?", |source| source.name.as_str())
    }

    /// The text of source `id`, or the empty string for an id of another map.
    pub fn text(&self, id: FileId) -> &str {
        self.get(id).map_or("", |source| source.text.as_str())
    }

    /// Every source with its id, in the order they were added.
    pub fn iter(&self) -> impl Iterator<Item = (FileId, &Source)> {
        self.sources
            .iter()
            .enumerate()
            .map(|(idx, source)| (FileId(idx as u32), source))
    }

    /// The ids of the sources of one kind, in the order they were added.
    pub fn of_kind(&self, kind: SourceKind) -> Vec<FileId> {
        self.iter()
            .filter(|(_, source)| source.kind == kind)
            .map(|(id, _)| id)
            .collect()
    }

    pub fn len(&self) -> usize {
        self.sources.len()
    }

    pub fn is_empty(&self) -> bool {
        self.sources.is_empty()
    }
}
