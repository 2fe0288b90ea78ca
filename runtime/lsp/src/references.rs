//! Find references and rename for the predicates a file defines.
//!
//! Both start from the checker's symbol table, which records the name token of every defining head and of
//! every use (a body goal, a random variable inside a comparison, a `query` or `evidence` atom). The
//! references of a predicate are those tokens in file order (with the heads when the client asks for the
//! declaration too); a rename replaces each of them with the new name, so `p/1` renamed to `q` changes
//! `p(X) :- ...`, `r :- p(a)` and `query(p(_))` and leaves `p/2` and an atom `p` used as data alone.
//!
//! Only predicates defined by the file can be renamed: a builtin is the runtime's, and a doubt feature is
//! named by the doubt model as well. The new name is written as an atom: quoted when it needs quotes
//! (`'no fly'`). A rename to a name another predicate of the same arity already has is refused, since it
//! would merge the two.

use super::document::Document;
use coco_compiler::{PredicateKey, SymbolAt};
use coco_grammar::Span;
use lsp_types::{Location, Position, Range, TextEdit, WorkspaceEdit};
use std::collections::HashMap;

/// The file-defined predicate whose name token (a head or a use) contains the cursor (or ends at it).
fn predicate_at(document: &Document, position: Position) -> Option<&PredicateKey> {
    let offset = u32::try_from(document.offset(position)).ok()?;
    let symbols = &document.symbols;
    let found = symbols.symbol_at(offset).or_else(|| {
        let before = offset.checked_sub(1)?;
        symbols.symbol_at(before)
    })?;
    match found {
        SymbolAt::Predicate(key) => Some(key),
        _ => None,
    }
}

/// The name tokens of a predicate: its heads (when asked) and its uses, in file order, without repeats.
fn name_spans(document: &Document, key: &PredicateKey, with_heads: bool) -> Vec<Span> {
    let Some(predicate) = document.symbols.predicates.get(key) else {
        return Vec::new();
    };
    let heads = predicate.heads.iter().filter(|_| with_heads).copied();
    let mut spans: Vec<Span> = heads
        .chain(predicate.uses.iter().map(|used| used.span))
        .collect();
    spans.sort();
    spans.dedup();
    spans
}

/// `textDocument/references`: every use of the predicate under the cursor (and its heads when
/// `include_declaration`).
pub fn references(
    document: &Document,
    position: Position,
    include_declaration: bool,
) -> Option<Vec<Location>> {
    let key = predicate_at(document, position)?;
    Some(
        name_spans(document, key, include_declaration)
            .into_iter()
            .map(|span| Location::new(document.uri.clone(), document.range(span)))
            .collect(),
    )
}

/// `textDocument/prepareRename`: the name token under the cursor, when it is a predicate the file defines.
pub fn prepare_rename(document: &Document, position: Position) -> Option<Range> {
    let key = predicate_at(document, position)?;
    let offset = u32::try_from(document.offset(position)).ok()?;
    name_spans(document, key, true)
        .into_iter()
        .find(|span| span.start <= offset && offset <= span.end)
        .map(|span| document.range(span))
}

/// `textDocument/rename`: the edits that rename the predicate under the cursor, or why not.
// lsp-types keys `WorkspaceEdit::changes` by `Uri`, whose cache of its parsed parts is a `Cell`; the
// hash and equality are of the text, which never changes.
#[allow(clippy::mutable_key_type)]
pub fn rename(
    document: &Document,
    position: Position,
    new_name: &str,
) -> Result<WorkspaceEdit, String> {
    let key = predicate_at(document, position).ok_or_else(|| {
        "only a predicate defined in this file can be renamed (not a builtin, a doubt feature or data)"
            .to_string()
    })?;
    let new_name = new_name.trim();
    if new_name.is_empty() || new_name.contains(['\n', '\r']) {
        return Err("the new name must be a non-empty atom on one line".to_string());
    }
    let target = PredicateKey::new(new_name, key.arity);
    if target != *key && document.symbols.is_defined(&target) {
        return Err(format!(
            "`{target}` is already defined: renaming `{key}` to it would merge the two"
        ));
    }
    let text = coco_grammar::print::atom_text(new_name);
    let edits: Vec<TextEdit> = name_spans(document, key, true)
        .into_iter()
        .map(|span| TextEdit::new(document.range(span), text.clone()))
        .collect();
    let mut changes = HashMap::new();
    changes.insert(document.uri.clone(), edits);
    Ok(WorkspaceEdit::new(changes))
}

#[cfg(test)]
mod tests {
    use super::*;
    use lsp_types::Uri;
    use std::str::FromStr;

    const PROGRAM: &str = "p(X) :- q(X).\np(a, b).\nq(a).\nr :- p(a), \\+ p(b).\nquery(p(_)).\n";

    fn document() -> Result<Document, String> {
        let uri = Uri::from_str("file:///t.coco").map_err(|error| error.to_string())?;
        Ok(Document::analyse(uri, PROGRAM.to_string()))
    }

    /// The text a range covers.
    fn text_at(document: &Document, range: Range) -> String {
        let start = document.offset(range.start);
        let end = document.offset(range.end);
        document.text[start..end].to_string()
    }

    /// Applies edits (non-overlapping) to a text.
    fn apply(document: &Document, mut edits: Vec<TextEdit>) -> String {
        edits.sort_by_key(|edit| std::cmp::Reverse(document.offset(edit.range.start)));
        let mut text = document.text.clone();
        for edit in edits {
            let start = document.offset(edit.range.start);
            let end = document.offset(edit.range.end);
            text.replace_range(start..end, &edit.new_text);
        }
        text
    }

    #[test]
    fn references_are_the_uses_of_one_arity() -> Result<(), String> {
        let document = document()?;
        // On the `p` of `r :- p(a)`.
        let uses = references(&document, Position::new(3, 5), false).ok_or("no references")?;
        let lines: Vec<u32> = uses.iter().map(|l| l.range.start.line).collect();
        assert_eq!(lines, [3, 3, 4]);
        assert!(uses.iter().all(|l| text_at(&document, l.range) == "p"));
        let with_heads = references(&document, Position::new(0, 0), true).ok_or("none")?;
        assert_eq!(with_heads.len(), 4);
        assert_eq!(with_heads[0].range.start, Position::new(0, 0));
        Ok(())
    }

    #[test]
    fn rename_changes_heads_and_uses_and_refuses_a_merge() -> Result<(), String> {
        let document = document()?;
        let edit = rename(&document, Position::new(4, 6), "allowed")?;
        let edits = edit
            .changes
            .and_then(|mut changes| changes.remove(&document.uri))
            .ok_or("no edits")?;
        assert_eq!(
            apply(&document, edits),
            "allowed(X) :- q(X).\np(a, b).\nq(a).\nr :- allowed(a), \\+ allowed(b).\nquery(allowed(_)).\n"
        );
        let quoted = rename(&document, Position::new(2, 0), "no fly")?;
        let edits = quoted
            .changes
            .and_then(|mut changes| changes.remove(&document.uri))
            .ok_or("no changes")?;
        assert!(edits.iter().all(|edit| edit.new_text == "'no fly'"));
        assert!(rename(&document, Position::new(0, 0), "q").is_err());
        // `\+` is not a predicate of the file.
        assert!(rename(&document, Position::new(3, 12), "x").is_err());
        Ok(())
    }

    #[test]
    fn prepare_rename_gives_the_name_token() -> Result<(), String> {
        let document = document()?;
        // Just after the `p` of `\+ p(b)`.
        let range = prepare_rename(&document, Position::new(3, 15)).ok_or("none")?;
        assert_eq!(text_at(&document, range), "p");
        // The data atom `a` of `q(a)`.
        assert_eq!(prepare_rename(&document, Position::new(2, 2)), None);
        Ok(())
    }
}
