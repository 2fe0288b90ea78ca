//! Runs `test/corpus/*.txt` with the tree-sitter runtime, as `tree-sitter test` does without the CLI:
//! each case (a `===` title, the input, `---`, the expected tree) must parse to exactly the expected
//! S-expression, field names left out as the corpus writes it.

use std::path::{Path, PathBuf};
use tree_sitter::Parser;

fn corpus_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../test/corpus")
}

/// One corpus case: its title, input and expected tree.
struct Case {
    title: String,
    input: String,
    expected: String,
}

/// The cases of one corpus file: a title between two lines of `=`, the input, a line of `-`, the tree.
fn cases(text: &str) -> Vec<Case> {
    let is_rule = |line: &str, c: char| line.len() >= 3 && line.chars().all(|x| x == c);
    let lines: Vec<&str> = text.lines().collect();
    let mut cases = Vec::new();
    let mut at = 0;
    while at + 2 < lines.len() {
        if !(is_rule(lines[at], '=') && is_rule(lines[at + 2], '=')) {
            at += 1;
            continue;
        }
        let title = lines[at + 1].trim().to_string();
        let body_start = at + 3;
        let next = (body_start..lines.len())
            .find(|&i| i + 2 < lines.len() && is_rule(lines[i], '=') && is_rule(lines[i + 2], '='))
            .unwrap_or(lines.len());
        let body = &lines[body_start..next];
        let Some(split) = body.iter().position(|line| is_rule(line, '-')) else {
            at = next;
            continue;
        };
        cases.push(Case {
            title,
            input: body[..split].join("\n"),
            expected: body[split + 1..].join("\n"),
        });
        at = next;
    }
    cases
}

/// The tree's words and brackets, one space apart, without field names (`head: `).
fn normalized(sexp: &str) -> String {
    let spaced = sexp.replace('(', " ( ").replace(')', " ) ");
    spaced
        .split_whitespace()
        .filter(|word| !(word.ends_with(':') && word.len() > 1))
        .collect::<Vec<_>>()
        .join(" ")
}

#[test]
fn every_corpus_case_parses_to_its_tree() -> Result<(), String> {
    let mut parser = Parser::new();
    parser
        .set_language(&tree_sitter_coco::LANGUAGE.into())
        .map_err(|error| error.to_string())?;
    let mut files: Vec<PathBuf> = std::fs::read_dir(corpus_dir())
        .map_err(|error| error.to_string())?
        .flatten()
        .map(|entry| entry.path())
        .filter(|path| path.extension().is_some_and(|extension| extension == "txt"))
        .collect();
    files.sort();
    let mut n_cases = 0;
    let mut failures = Vec::new();
    for file in &files {
        let text = std::fs::read_to_string(file).map_err(|error| error.to_string())?;
        for case in cases(&text) {
            n_cases += 1;
            let tree = parser
                .parse(&case.input, None)
                .ok_or_else(|| format!("{}: no tree", case.title))?;
            let actual = normalized(&tree.root_node().to_sexp());
            let expected = normalized(&case.expected);
            if actual != expected {
                failures.push(format!(
                    "{}:\n  expected {expected}\n  actual   {actual}",
                    case.title
                ));
            }
        }
    }
    assert!(
        n_cases >= 10,
        "only {n_cases} corpus cases found in {files:?}"
    );
    assert!(failures.is_empty(), "{}", failures.join("\n"));
    Ok(())
}
