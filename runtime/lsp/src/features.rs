//! The answers to the language requests, each a pure function of an analysed [`Document`]: hover, go to
//! definition, completion and the document outline.
//!
//! All of them start from the checker's symbol table. Hover and definition find the symbol whose name token
//! (a definition or a use) contains the cursor with `Symbols::symbol_at`, as a byte offset converted from
//! the UTF-16 position; a cursor just past the end of a name (where editors put it after typing one) is
//! looked up one byte earlier too. Hover shows a predicate's doc comment and its defining clauses as
//! written, a builtin's signature, kind and doc, a doubt feature's domain. Definition goes to the head of
//! the first defining clause, to a declaration in the file, or, for a stdlib builtin, to its declaration in
//! the embedded stdlib file, written to the user's cache directory (`workspace`). Completion offers every
//! predicate and builtin the file can see, the directive keywords, the distributions (first after a `~`),
//! the tags of the workspace's map and clause snippets; the outline has one entry per predicate (at its
//! first clause), doubt feature, query and evidence, in file order.

use super::document::Document;
use coco_compiler::stdlib;
use coco_compiler::{PredicateKey, PredicateKind, SymbolAt};
use coco_grammar::{ast, Span};
use lsp_types::{
    CompletionItem, CompletionItemKind, CompletionItemLabelDetails, DocumentSymbol, Documentation,
    Hover, HoverContents, Location, MarkupContent, MarkupKind, Position, SymbolKind, Uri,
};
use std::path::{Path, PathBuf};
use std::str::FromStr;

/// At most this many defining clauses are shown in a hover; the rest are counted.
const MAX_HOVER_CLAUSES: usize = 5;

/// The symbol under the cursor and the span of its name token there.
fn symbol_at(document: &Document, position: Position) -> Option<(SymbolAt<'_>, Span)> {
    let offset = u32::try_from(document.offset(position)).ok()?;
    let symbols = &document.symbols;
    let found = symbols
        .symbol_at(offset)
        .map(|symbol| (symbol, offset))
        .or_else(|| {
            let before = offset.checked_sub(1)?;
            symbols.symbol_at(before).map(|symbol| (symbol, before))
        })?;
    let (symbol, offset) = found;
    let covers = |span: &Span| span.start <= offset && offset < span.end;
    let span = match symbol {
        SymbolAt::Predicate(key) => symbols.predicates.get(key).and_then(|predicate| {
            let heads = predicate.heads.iter();
            let uses = predicate.uses.iter().map(|used| &used.span);
            heads.chain(uses).find(|span| covers(span)).copied()
        }),
        SymbolAt::Builtin(key) => symbols.builtins.get(key).and_then(|builtin| {
            let uses = builtin.uses.iter().map(|used| &used.span);
            uses.into_iter().find(|span| covers(span)).copied()
        }),
        SymbolAt::DoubtFeature(name) => symbols
            .doubt_features
            .get(name)
            .map(|feature| feature.name_span),
    }?;
    Some((symbol, span))
}

pub fn hover(document: &Document, position: Position) -> Option<Hover> {
    let (symbol, span) = symbol_at(document, position)?;
    let symbols = &document.symbols;
    let markdown = match symbol {
        SymbolAt::Predicate(key) => {
            let predicate = symbols.predicates.get(key)?;
            let mut text = match rule_directive(&key.name) {
                Some(directive) => format!("**{directive}** rule\n\n"),
                None => format!("**{key}** ({})\n\n", kind_text(predicate.kind)),
            };
            if let Some(doc) = &predicate.doc {
                text.push_str(doc.trim());
                text.push_str("\n\n");
            }
            text.push_str("```coco\n");
            for clause_span in predicate.clauses.iter().take(MAX_HOVER_CLAUSES) {
                // A clause's span ends before its full stop.
                let clause_text = document.slice(*clause_span).trim();
                text.push_str(clause_text);
                text.push_str(if clause_text.ends_with('.') {
                    "\n"
                } else {
                    ".\n"
                });
            }
            text.push_str("```");
            let n_more = predicate.clauses.len().saturating_sub(MAX_HOVER_CLAUSES);
            if n_more > 0 {
                text.push_str(&format!("\n\n... and {n_more} more clauses"));
            }
            text
        }
        SymbolAt::Builtin(key) => {
            let builtin = &symbols.builtins.get(key)?.builtin;
            let origin = if builtin.file.is_empty() {
                "declared in this file".to_string()
            } else {
                format!("builtin from `{}`", builtin.file)
            };
            let mut text = format!(
                "```coco\n{}\n```\n\n**{key}**, {}, {origin}",
                builtin.signature(),
                builtin.kind.as_str()
            );
            if let Some(doc) = &builtin.doc {
                text.push_str("\n\n");
                text.push_str(doc.trim());
            }
            text
        }
        SymbolAt::DoubtFeature(name) => {
            let feature = symbols.doubt_features.get(name)?;
            format!(
                "```coco\ndoubt_feature({name}, {}).\n```\n\ndoubt feature",
                feature.domain
            )
        }
    };
    Some(Hover {
        contents: HoverContents::Markup(MarkupContent {
            kind: MarkupKind::Markdown,
            value: markdown,
        }),
        range: Some(document.range(span)),
    })
}

pub fn definition(
    document: &Document,
    position: Position,
    stdlib_dir: Option<&Path>,
) -> Option<Location> {
    let (symbol, _) = symbol_at(document, position)?;
    let symbols = &document.symbols;
    match symbol {
        SymbolAt::Predicate(key) => {
            let head = symbols.predicates.get(key)?.heads.first()?;
            Some(Location::new(document.uri.clone(), document.range(*head)))
        }
        SymbolAt::Builtin(key) => {
            let builtin = &symbols.builtins.get(key)?.builtin;
            if builtin.file.is_empty() {
                return Some(Location::new(
                    document.uri.clone(),
                    document.range(builtin.name_span),
                ));
            }
            stdlib_location(stdlib_dir?, &builtin.file, builtin.name_span)
        }
        SymbolAt::DoubtFeature(name) => {
            let feature = symbols.doubt_features.get(name)?;
            Some(Location::new(
                document.uri.clone(),
                document.range(feature.name_span),
            ))
        }
    }
}

/// The location of a span in a stdlib file: the text this binary embeds, written under `stdlib_dir` (so
/// the range is right whatever checkout, if any, the binary was built from).
fn stdlib_location(stdlib_dir: &Path, file: &str, span: Span) -> Option<Location> {
    let (_, embedded) = stdlib::FILES.iter().find(|(path, _)| *path == file)?;
    let path = super::workspace::stdlib_file(stdlib_dir, file, embedded)?;
    let path = path.canonicalize().unwrap_or(path);
    let uri = file_uri(&path)?;
    let index = super::position::PositionIndex::new(embedded);
    Some(Location::new(uri, index.range(embedded, span)))
}

/// The folder of a `file://` document (percent-decoded), where its workspace's `coco.toml` is looked for.
pub fn document_folder(uri: &Uri) -> Option<PathBuf> {
    document_path(uri)?.parent().map(Path::to_path_buf)
}

/// The path of a `file://` document, percent-decoded; `None` for another scheme.
pub fn document_path(uri: &Uri) -> Option<PathBuf> {
    let path = uri.as_str().strip_prefix("file://")?;
    let bytes = path.as_bytes();
    let mut decoded = Vec::with_capacity(bytes.len());
    let mut idx = 0;
    while idx < bytes.len() {
        let hex = bytes
            .get(idx + 1..idx + 3)
            .and_then(|pair| std::str::from_utf8(pair).ok())
            .and_then(|pair| u8::from_str_radix(pair, 16).ok());
        match (bytes[idx], hex) {
            (b'%', Some(byte)) => {
                decoded.push(byte);
                idx += 3;
            }
            (byte, _) => {
                decoded.push(byte);
                idx += 1;
            }
        }
    }
    Some(PathBuf::from(String::from_utf8(decoded).ok()?))
}

/// A `file://` URI for an absolute path, percent-encoding every byte outside the unreserved set and `/`.
fn file_uri(path: &Path) -> Option<Uri> {
    let text = path.to_str()?;
    let mut encoded = String::from("file://");
    for byte in text.bytes() {
        if byte.is_ascii_alphanumeric() || b"-._~/".contains(&byte) {
            encoded.push(char::from(byte));
        } else {
            encoded.push_str(&format!("%{byte:02X}"));
        }
    }
    Uri::from_str(&encoded).ok()
}

/// The directive keywords offered besides the predicates.
const DIRECTIVE_KEYWORDS: &[(&str, &str)] = &[
    ("query", "query(Atom): ask for the probability of Atom"),
    ("evidence", "evidence(Atom, true): condition on Atom"),
    (
        "doubt_feature",
        "doubt_feature(Name, Domain): a feature the agent is unsure of",
    ),
    ("not", "not(Goal): negation as failure"),
];

/// Completion at a position: after a `~` the distributions come first; everywhere the predicates, the
/// builtins, the keywords, the map's tags and the clause snippets.
pub fn completion_at(
    document: &Document,
    position: Position,
    tags: &[String],
) -> Vec<CompletionItem> {
    let after_tilde = super::language_words::after_tilde(document, document.offset(position));
    let mut items = completion(document);
    items.extend(super::language_words::distribution_items(after_tilde));
    items.extend(tags.iter().map(|tag| CompletionItem {
        label: tag.clone(),
        kind: Some(CompletionItemKind::ENUM_MEMBER),
        detail: Some("map tag (coco.toml)".to_string()),
        sort_text: Some(format!("3 {tag}")),
        ..CompletionItem::default()
    }));
    items.extend(super::language_words::clause_snippets());
    items
}

pub fn completion(document: &Document) -> Vec<CompletionItem> {
    let symbols = &document.symbols;
    let mut items = Vec::new();
    for (key, predicate) in &symbols.predicates {
        items.push(CompletionItem {
            label: key.name.clone(),
            label_details: Some(arity_details(key, kind_text(predicate.kind))),
            kind: Some(CompletionItemKind::FUNCTION),
            detail: Some(format!("{key} ({})", kind_text(predicate.kind))),
            documentation: predicate.doc.as_ref().map(|doc| markdown(doc.trim())),
            sort_text: Some(format!("0 {key}")),
            ..CompletionItem::default()
        });
    }
    for (key, symbol) in &symbols.builtins {
        let builtin = &symbol.builtin;
        items.push(CompletionItem {
            label: key.name.clone(),
            label_details: Some(arity_details(key, builtin.kind.as_str())),
            kind: Some(CompletionItemKind::FUNCTION),
            detail: Some(format!(
                "{} ({})",
                builtin.signature(),
                builtin.kind.as_str()
            )),
            documentation: builtin.doc.as_ref().map(|doc| markdown(doc.trim())),
            sort_text: Some(format!("1 {key}")),
            ..CompletionItem::default()
        });
    }
    for (keyword, detail) in DIRECTIVE_KEYWORDS {
        items.push(CompletionItem {
            label: keyword.to_string(),
            kind: Some(CompletionItemKind::KEYWORD),
            detail: Some(detail.to_string()),
            sort_text: Some(format!("2 {keyword}")),
            ..CompletionItem::default()
        });
    }
    items
}

fn arity_details(key: &PredicateKey, description: &str) -> CompletionItemLabelDetails {
    CompletionItemLabelDetails {
        detail: Some(format!("/{}", key.arity)),
        description: Some(description.to_string()),
    }
}

fn markdown(text: &str) -> Documentation {
    Documentation::MarkupContent(MarkupContent {
        kind: MarkupKind::Markdown,
        value: text.to_string(),
    })
}

fn kind_text(kind: PredicateKind) -> &'static str {
    match kind {
        PredicateKind::Logical => "logical",
        PredicateKind::Probabilistic => "probabilistic",
        PredicateKind::Distributional => "distributional",
    }
}

/// `query` for the predicate `'$query'` that query rules (`query(Q) :- Body.`) define, `evidence` for
/// `'$evidence'`: the front end's names for them, which the editor does not show.
fn rule_directive(name: &str) -> Option<&'static str> {
    match name {
        ast::QUERY_RULE_HEAD => Some("query"),
        ast::EVIDENCE_RULE_HEAD => Some("evidence"),
        _ => None,
    }
}

pub fn document_symbols(document: &Document) -> Vec<DocumentSymbol> {
    let symbols = &document.symbols;
    // (start, symbol): sorted by position at the end, so the outline follows the file.
    let mut outline: Vec<(u32, DocumentSymbol)> = Vec::new();
    // The clauses of query and evidence rules are in the outline as the queries and evidence below.
    let written = symbols
        .predicates
        .iter()
        .filter(|(key, _)| rule_directive(&key.name).is_none());
    for (key, predicate) in written {
        let (Some(clause), Some(head)) = (predicate.clauses.first(), predicate.heads.first())
        else {
            continue;
        };
        let n_clauses = predicate.clauses.len();
        let detail = format!(
            "{}, {n_clauses} clause{}",
            kind_text(predicate.kind),
            if n_clauses == 1 { "" } else { "s" }
        );
        outline.push((
            clause.start,
            outline_entry(
                document,
                key.to_string(),
                detail,
                SymbolKind::FUNCTION,
                *clause,
                *head,
            ),
        ));
    }
    for (name, feature) in &symbols.doubt_features {
        outline.push((
            feature.span.start,
            outline_entry(
                document,
                name.clone(),
                format!("doubt feature {}", feature.domain),
                SymbolKind::ENUM,
                feature.span,
                feature.name_span,
            ),
        ));
    }
    for item in &document.file.items {
        let (atom, what) = match item {
            ast::Item::Query(query) => (&query.atom, "query"),
            ast::Item::Evidence(evidence) => (&evidence.atom, "evidence"),
            _ => continue,
        };
        let span = item.span();
        outline.push((
            span.start,
            outline_entry(
                document,
                format!("{what}({})", coco_grammar::print::term(atom)),
                what.to_string(),
                SymbolKind::EVENT,
                span,
                atom.span,
            ),
        ));
    }
    outline.sort_by(|a, b| (a.0, &a.1.name).cmp(&(b.0, &b.1.name)));
    outline.into_iter().map(|(_, symbol)| symbol).collect()
}

fn outline_entry(
    document: &Document,
    name: String,
    detail: String,
    kind: SymbolKind,
    span: Span,
    name_span: Span,
) -> DocumentSymbol {
    // The selection range must lie inside the range; a span that does not (a quirk of a recovered
    // parse) selects the whole entry instead of giving the client a malformed symbol.
    let name_span = if span.start <= name_span.start && name_span.end <= span.end {
        name_span
    } else {
        span
    };
    #[allow(deprecated)]
    DocumentSymbol {
        name,
        detail: Some(detail),
        kind,
        tags: None,
        // Deprecated in the protocol in favour of `tags`, but still a field of the struct.
        deprecated: None,
        range: document.range(span),
        selection_range: document.range(name_span),
        children: None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn example_documents() -> Result<Vec<Document>, String> {
        let examples = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples");
        let mut paths = Vec::new();
        for dir in std::fs::read_dir(&examples).map_err(|error| error.to_string())? {
            let dir = dir.map_err(|error| error.to_string())?.path();
            for file in std::fs::read_dir(&dir).map_err(|error| error.to_string())? {
                let path = file.map_err(|error| error.to_string())?.path();
                if path
                    .extension()
                    .is_some_and(|extension| extension == "coco" || extension == "pl")
                {
                    paths.push(path);
                }
            }
        }
        paths.sort();
        let mut documents = Vec::new();
        for (idx, path) in paths.iter().enumerate() {
            let text = std::fs::read_to_string(path).map_err(|error| error.to_string())?;
            let uri = Uri::from_str(&format!("file:///example/{idx}.coco"))
                .map_err(|error| error.to_string())?;
            documents.push(Document::analyse(uri, text));
        }
        Ok(documents)
    }

    /// Hover and definition at every character of every example: no panic, every range inside the file,
    /// and a hover on every name the symbol table knows.
    #[test]
    fn every_position_of_every_example_answers() -> Result<(), String> {
        let documents = example_documents()?;
        assert!(documents.len() >= 5, "found {} examples", documents.len());
        let mut n_hovers = 0;
        for document in &documents {
            let end = document.index.position(&document.text, u32::MAX);
            for (offset, _) in document.text.char_indices() {
                let position = document.index.position(&document.text, offset as u32);
                if let Some(hover) = hover(document, position) {
                    n_hovers += 1;
                    let range = hover.range.ok_or("a hover without a range")?;
                    assert!(range.start <= position && position <= range.end && range.end <= end);
                }
                if let Some(location) = definition(document, position, None) {
                    if location.uri == document.uri {
                        assert!(location.range.end <= end, "{location:?}");
                    }
                }
            }
            for symbol in document_symbols(document) {
                assert!(symbol.range.start <= symbol.selection_range.start);
                assert!(symbol.selection_range.end <= symbol.range.end);
            }
            assert!(completion(document).len() > stdlib::builtins().decls.len());
        }
        assert!(n_hovers > 100, "only {n_hovers} hovers");
        Ok(())
    }

    /// The rules the front end rewrites (an aggregate head into a call of `aggregate/5`, evidence and
    /// query rules into clauses of `'$evidence'` and `'$query'`) are shown as written: the hover quotes
    /// the clause's text, and the outline names no internal predicate.
    #[test]
    fn rewritten_rules_are_shown_as_written() -> Result<(), String> {
        let uri = Uri::from_str("file:///t.pl").map_err(|error| error.to_string())?;
        let text = "person(ann).\n0.5::salary(ann, 10).\n\
            total(sum<S>) :- person(P), salary(P, S), S > 5.\n\
            evidence(person(X)) :- salary(X, _).\n\
            query(total(T)) :- salary(_, T).\n";
        let document = Document::analyse(uri, text.to_string());
        assert!(
            document.diagnostics.is_empty(),
            "{:?}",
            document.diagnostics
        );
        let hover = hover(&document, Position::new(2, 1)).ok_or("no hover")?;
        let HoverContents::Markup(contents) = hover.contents else {
            return Err("not markup".to_string());
        };
        assert!(
            contents
                .value
                .contains("total(sum<S>) :- person(P), salary(P, S), S > 5.\n"),
            "{}",
            contents.value
        );
        let hover = super::hover(&document, Position::new(4, 1)).ok_or("no hover")?;
        let HoverContents::Markup(contents) = hover.contents else {
            return Err("not markup".to_string());
        };
        assert!(
            contents.value.starts_with("**query** rule")
                && contents
                    .value
                    .contains("query(total(T)) :- salary(_, T).\n"),
            "{}",
            contents.value
        );
        let names: Vec<String> = document_symbols(&document)
            .into_iter()
            .map(|symbol| symbol.name)
            .collect();
        assert_eq!(
            names,
            [
                "person/1",
                "salary/2",
                "total/1",
                "evidence(person(X))",
                "query(total(T))",
            ],
            "{names:?}"
        );
        Ok(())
    }

    #[test]
    fn hover_works_with_the_cursor_just_after_a_name() -> Result<(), String> {
        let uri = Uri::from_str("file:///t.coco").map_err(|error| error.to_string())?;
        let document = Document::analyse(uri, "a.\nb :- a.\nquery(b).\n".to_string());
        // `b :- a.`: the cursor after `a`, on the full stop.
        let hover = hover(&document, Position::new(1, 6)).ok_or("no hover")?;
        let HoverContents::Markup(contents) = hover.contents else {
            return Err("not markup".to_string());
        };
        assert!(contents.value.starts_with("**a/0**"), "{}", contents.value);
        let location = definition(&document, Position::new(1, 6), None).ok_or("no definition")?;
        assert_eq!(location.range, document.range(Span::new(0, 1)));
        Ok(())
    }
}
