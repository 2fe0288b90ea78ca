//! Parses every example (`examples/**/*.coco`, `examples/**/*.pl`) and stdlib file (`stdlib/*.coco`) with
//! the generated tree-sitter parser and fails on any `ERROR` or `MISSING` node, naming the file, the line
//! and the text around it. It also loads the parser into the `tree-sitter` runtime crate, which refuses a
//! parser of an ABI it does not support, and compiles `queries/highlights.scm` against the grammar, which
//! fails on a node type or field the grammar does not have.

use std::path::{Path, PathBuf};
use tree_sitter::{Language, Node, Parser, Query};

fn repo_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../..")
}

fn language() -> Language {
    tree_sitter_coco::LANGUAGE.into()
}

/// Every file below `dir` (recursively) whose extension is one of `extensions`, sorted.
fn files_below(dir: &Path, extensions: &[&str], recursive: bool) -> Vec<PathBuf> {
    let mut found = Vec::new();
    let Ok(entries) = std::fs::read_dir(dir) else {
        return found;
    };
    for entry in entries.flatten() {
        let path = entry.path();
        if path.is_dir() {
            if recursive {
                found.extend(files_below(&path, extensions, recursive));
            }
        } else if path
            .extension()
            .and_then(|extension| extension.to_str())
            .is_some_and(|extension| extensions.contains(&extension))
        {
            found.push(path);
        }
    }
    found.sort();
    found
}

/// `line:column: ERROR near `text``, for every error or missing node below `node`.
fn problems(node: Node<'_>, text: &str, out: &mut Vec<String>) {
    if node.is_error() || node.is_missing() {
        let position = node.start_position();
        let snippet: String = text
            .get(node.start_byte()..node.end_byte())
            .unwrap_or("")
            .chars()
            .take(40)
            .collect();
        let what = if node.is_missing() {
            format!("MISSING {}", node.kind())
        } else {
            "ERROR".to_string()
        };
        out.push(format!(
            "{}:{}: {what} at `{snippet}`",
            position.row + 1,
            position.column + 1
        ));
        return;
    }
    let mut cursor = node.walk();
    for child in node.children(&mut cursor) {
        problems(child, text, out);
    }
}

fn parser() -> Result<Parser, String> {
    let mut parser = Parser::new();
    parser
        .set_language(&language())
        .map_err(|error| format!("the tree-sitter runtime refuses the parser: {error}"))?;
    Ok(parser)
}

#[test]
fn every_example_and_stdlib_file_parses_without_errors() -> Result<(), String> {
    let root = repo_root();
    let mut paths = files_below(&root.join("examples"), &["coco", "pl"], true);
    paths.extend(files_below(&root.join("stdlib"), &["coco"], false));
    assert!(
        paths.len() >= 5,
        "expected the examples and stdlib files, found {paths:?}"
    );

    let mut parser = parser()?;
    let mut failures = Vec::new();
    for path in &paths {
        let text = std::fs::read_to_string(path)
            .map_err(|error| format!("cannot read {}: {error}", path.display()))?;
        let Some(tree) = parser.parse(&text, None) else {
            failures.push(format!("{}: no tree", path.display()));
            continue;
        };
        let mut found = Vec::new();
        problems(tree.root_node(), &text, &mut found);
        let shown = path
            .strip_prefix(&root)
            .unwrap_or(path)
            .display()
            .to_string();
        failures.extend(
            found
                .into_iter()
                .map(|problem| format!("{shown}:{problem}")),
        );
    }
    assert!(
        failures.is_empty(),
        "tree-sitter-coco fails on {} places:\n{}",
        failures.len(),
        failures.join("\n")
    );
    Ok(())
}

#[test]
fn a_broken_clause_is_an_error_node() -> Result<(), String> {
    // The check above is only worth something if the parser does report errors.
    let mut parser = parser()?;
    let text = "a :- b(.\n";
    let tree = parser.parse(text, None);
    let mut found = Vec::new();
    if let Some(tree) = &tree {
        problems(tree.root_node(), text, &mut found);
    }
    assert!(!found.is_empty(), "no error node in {text:?}");
    Ok(())
}

#[test]
fn the_highlight_queries_compile_against_the_grammar() -> Result<(), String> {
    let query = Query::new(&language(), tree_sitter_coco::HIGHLIGHTS_QUERY)
        .map_err(|error| format!("highlights.scm: {error}"))?;
    let names = query.capture_names();
    for expected in [
        "function",
        "function.builtin",
        "keyword.directive",
        "comment",
    ] {
        assert!(
            names.contains(&expected),
            "no @{expected} capture in {names:?}"
        );
    }
    Ok(())
}

#[test]
fn the_node_types_name_the_clause_kinds() {
    for kind in [
        "clause",
        "directive",
        "distributional_head",
        "annotated_disjunction",
    ] {
        assert!(
            tree_sitter_coco::NODE_TYPES.contains(&format!("\"{kind}\"")),
            "node-types.json lacks {kind}"
        );
    }
}
