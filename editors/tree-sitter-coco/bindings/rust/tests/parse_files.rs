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

/// Every construct the highlight queries name, in one file: heads of each clause kind, calls, builtins,
/// `not/1`, distributions (one not a distribution), directives, `_`, the constants `true`/`fail`, atoms in
/// parentheses, lists, sets and expressions, and the stdlib's declarations.
const PRECEDENCE_SAMPLE: &str = r#"%! A sample of every highlighted construct.
:- builtin(over(location, tag), probability).
0.3 :: rain.
0.2 :: wet(X) :- rain, \+ dry(X), not(sunny), true.
0.4 :: a ; 0.5 :: b.
speed(z) ~ normal(0.3, 0.1).
speed(w) ~ gamma(1, 2).
hot ~ uniform(0, 1).
safe(X) :- over(X, park), distance(X, road) > 0.5, member(Y, [a, b | T]), Y = {c, d}, (fail ; e).
count(N) :- findall(Z, p(Z), L), length(L, N), N is 2 * 3 mod 2, _ = 'quoted', S = "text".
p(1.5). p(-2).
query(safe(_)).
evidence(rain, true).
doubt_feature(speed, 1).
/* block */
"#;

/// Per captured node (its start and end byte): the capture name of the first and of the last pattern
/// capturing it, the colours under the two precedence rules.
fn colours<'q>(
    query: &'q Query,
    text: &str,
    tree: &tree_sitter::Tree,
) -> std::collections::BTreeMap<(usize, usize), (&'q str, &'q str)> {
    use tree_sitter::{QueryCursor, StreamingIterator};
    let names = query.capture_names();
    // The (pattern index, capture name) of the first and of the last pattern capturing a node.
    type FirstAndLast<'a> = ((usize, &'a str), (usize, &'a str));
    let mut by_node: std::collections::BTreeMap<(usize, usize), FirstAndLast> =
        std::collections::BTreeMap::new();
    let mut cursor = QueryCursor::new();
    let mut matches = cursor.matches(query, tree.root_node(), text.as_bytes());
    while let Some(found) = matches.next() {
        for capture in found.captures() {
            let node = capture.node;
            let named = (found.pattern_index, names[capture.index as usize]);
            let winners = by_node
                .entry((node.start_byte(), node.end_byte()))
                .or_insert((named, named));
            if named.0 < winners.0 .0 {
                winners.0 = named;
            }
            if named.0 > winners.1 .0 {
                winners.1 = named;
            }
        }
    }
    by_node
        .into_iter()
        .map(|(node, ((_, first), (_, last)))| (node, (first, last)))
        .collect()
}

/// `line:column` of byte `at` in `text`, both from 1.
fn line_column(text: &str, at: usize) -> (usize, usize) {
    let line = text[..at].matches('\n').count() + 1;
    let column = at - text[..at].rfind('\n').map_or(0, |start| start + 1) + 1;
    (line, column)
}

#[test]
fn both_precedence_rules_give_every_node_the_same_colour() -> Result<(), String> {
    // Helix before 25.07 lets the FIRST matching pattern win, Neovim, Zed, the tree-sitter CLI and Helix
    // 25.07 the LAST. The queries capture a node by one pattern only, or (the stdlib's declaration types)
    // by the same name first and last, so both rules highlight alike.
    let query = Query::new(&language(), tree_sitter_coco::HIGHLIGHTS_QUERY)
        .map_err(|error| format!("highlights.scm: {error}"))?;
    let root = repo_root();
    let mut paths = files_below(&root.join("examples"), &["coco", "pl"], true);
    let stdlib = files_below(&root.join("stdlib"), &["coco"], false);
    // The sample calls every builtin the stdlib declares (`:- builtin(name(...), kind).`), so a name the
    // builtin pattern knows and the call pattern does not exclude is caught.
    let mut calls = Vec::new();
    for path in &stdlib {
        let text = std::fs::read_to_string(path)
            .map_err(|error| format!("cannot read {}: {error}", path.display()))?;
        for line in text.lines() {
            let Some(declared) = line.strip_prefix(":- builtin(") else {
                continue;
            };
            let name: String = declared
                .chars()
                .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
                .collect();
            if name.starts_with(|c: char| c.is_ascii_lowercase())
                && declared[name.len()..].starts_with('(')
            {
                calls.push(format!("{name}(a)"));
            }
        }
    }
    assert!(calls.len() > 20, "few builtins found: {calls:?}");
    let sample = format!(
        "{PRECEDENCE_SAMPLE}every_builtin :- {}.\n",
        calls.join(", ")
    );
    let mut texts = vec![("sample".to_string(), sample)];
    paths.extend(stdlib);
    for path in paths {
        let text = std::fs::read_to_string(&path)
            .map_err(|error| format!("cannot read {}: {error}", path.display()))?;
        texts.push((path.display().to_string(), text));
    }
    let mut parser = parser()?;
    let mut failures = Vec::new();
    let mut captured_sample = 0;
    for (name, text) in &texts {
        let tree = parser
            .parse(text, None)
            .ok_or_else(|| format!("{name}: no tree"))?;
        let colours = colours(&query, text, &tree);
        if name == "sample" {
            let mut found = Vec::new();
            problems(tree.root_node(), text, &mut found);
            assert!(found.is_empty(), "the sample does not parse: {found:?}");
            // The colours are the intended ones, not merely the same under both rules.
            let colour_at = |line: usize, column: usize| {
                colours
                    .iter()
                    .find(|((start, _), _)| line_column(text, *start) == (line, column))
                    .map(|(_, (_, last))| *last)
            };
            for (line, column, expected) in [
                (2, 4, "keyword.directive"),  // builtin
                (2, 12, "function.builtin"),  // over
                (2, 17, "type"),              // location
                (2, 33, "type.qualifier"),    // probability
                (3, 8, "function"),           // rain, a head
                (4, 8, "function"),           // wet(X), a head
                (4, 18, "constant"),          // rain, a goal
                (4, 27, "function.call"),     // dry(X)
                (4, 47, "constant.builtin"),  // true
                (6, 12, "function.builtin"),  // normal
                (7, 12, "error"),             // gamma
                (9, 52, "function.builtin"),  // member
                (12, 1, "keyword.directive"), // query
                (12, 7, "function.call"),     // safe(_)
                (12, 12, "variable.builtin"), // _
            ] {
                assert_eq!(
                    colour_at(line, column),
                    Some(expected),
                    "sample {line}:{column}"
                );
            }
            captured_sample = colours.len();
        }
        failures.extend(
            colours
                .iter()
                .filter(|(_, (first, last))| first != last)
                .map(|((start, end), (first, last))| {
                    let (line, column) = line_column(text, *start);
                    format!(
                        "{name}:{line}:{column} `{}`: {first} / {last}",
                        &text[*start..*end]
                    )
                }),
        );
    }
    assert!(
        captured_sample > 100,
        "the sample gets only {captured_sample} captured nodes"
    );
    assert!(
        failures.is_empty(),
        "{} nodes get one colour when the first pattern wins and another when the last wins (first / last):\n{}",
        failures.len(),
        failures.join("\n")
    );
    Ok(())
}
