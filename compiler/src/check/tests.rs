//! Data-driven tests of the checker: every `tests/diagnostics/*.coco` file carries its expected diagnostics
//! as trailing comments (`% error[E0101]`, `% warning[W0502]`), and each must match exactly what the parser
//! and the checker report, by line and code. Also: the stdlib checks clean, and every code is documented.

use super::{check, CheckConfig};
use crate::stdlib;
use coco_grammar::{Code, LineIndex};
use std::path::{Path, PathBuf};

fn repo_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// (line, "error"/"warning", code) of every expectation, sorted.
fn expectations(text: &str) -> Vec<(usize, String, String)> {
    let mut expected = Vec::new();
    for (line_idx, line) in text.lines().enumerate() {
        let Some(comment_start) = line.find('%') else {
            continue;
        };
        for word in line[comment_start..].split_whitespace() {
            for severity in ["error", "warning"] {
                if let Some(code) = word
                    .strip_prefix(severity)
                    .and_then(|rest| rest.strip_prefix('['))
                {
                    if let Some(code) = code.split(']').next() {
                        expected.push((line_idx + 1, severity.to_string(), code.to_string()));
                    }
                }
            }
        }
    }
    expected.sort();
    expected
}

/// (line, severity, code) of what the toolchain reports, sorted, each with its message for failures.
fn actual(text: &str) -> Vec<(usize, String, String, String)> {
    let (file, mut diagnostics) = coco_grammar::parse(coco_grammar::FileId::default(), text);
    diagnostics.extend(check(&file, &CheckConfig::default()).diagnostics);
    let line_index = LineIndex::new(text);
    let mut found: Vec<_> = diagnostics
        .iter()
        .map(|diagnostic| {
            let (line, _) = line_index.line_col(diagnostic.span.start);
            (
                line,
                diagnostic.severity.as_str().to_string(),
                diagnostic.code.to_string(),
                diagnostic.message.clone(),
            )
        })
        .collect();
    found.sort();
    found
}

#[test]
fn diagnostics_files_match_their_expectations() {
    let dir = repo_root().join("tests/diagnostics");
    let mut paths: Vec<PathBuf> = std::fs::read_dir(&dir)
        .map(|entries| {
            entries
                .filter_map(|entry| entry.ok().map(|entry| entry.path()))
                .collect()
        })
        .unwrap_or_default();
    paths.retain(|path| path.extension().is_some_and(|ext| ext == "coco"));
    paths.sort();
    assert!(
        paths.len() >= 10,
        "expected the diagnostics test files in {}",
        dir.display()
    );
    let mut failures = Vec::new();
    for path in &paths {
        let text = std::fs::read_to_string(path).unwrap_or_default();
        let expected = expectations(&text);
        let found = actual(&text);
        let found_keys: Vec<(usize, String, String)> = found
            .iter()
            .map(|(line, severity, code, _)| (*line, severity.clone(), code.clone()))
            .collect();
        if expected != found_keys {
            let shown: Vec<String> = found
                .iter()
                .map(|(line, severity, code, message)| {
                    format!("  {line}: {severity}[{code}] {message}")
                })
                .collect();
            let wanted: Vec<String> = expected
                .iter()
                .map(|(line, severity, code)| format!("  {line}: {severity}[{code}]"))
                .collect();
            failures.push(format!(
                "{}\nexpected:\n{}\nfound:\n{}",
                path.display(),
                wanted.join("\n"),
                shown.join("\n")
            ));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n\n"));
}

#[test]
fn every_code_from_the_brief_has_a_test_file() {
    let dir = repo_root().join("tests/diagnostics");
    let mut all_text = String::new();
    for entry in std::fs::read_dir(&dir).into_iter().flatten().flatten() {
        all_text.push_str(&std::fs::read_to_string(entry.path()).unwrap_or_default());
    }
    let checker_codes = [
        "E0101", "E0102", "E0103", "E0104", "E0201", "E0202", "E0203", "E0204", "E0205", "E0206",
        "E0207", "E0208", "E0209", "E0301", "E0302", "E0303", "W0401", "E0402", "W0412", "E0407",
        "W0501", "W0502",
    ];
    for code in checker_codes {
        assert!(
            all_text.contains(&format!("[{code}]")),
            "no test expects {code}"
        );
    }
}

#[test]
fn stdlib_parses_and_checks_clean() {
    let builtins = stdlib::builtins();
    assert_eq!(builtins.diagnostics, Vec::new());
    for name in [
        "true", "fail", "false", "between", "succ", "plus", "member", "append", "length", "over",
        "distance", "depth",
    ] {
        assert!(
            builtins.decls.keys().any(|key| key.name == name),
            "stdlib lacks `{name}`"
        );
    }
    for (path, text) in stdlib::FILES {
        let (file, parse_diagnostics) = coco_grammar::parse(coco_grammar::FileId::default(), text);
        assert_eq!(parse_diagnostics, Vec::new(), "{path} does not parse");
        let report = check(
            &file,
            &CheckConfig {
                require_constitution: true,
            },
        );
        assert_eq!(report.diagnostics, Vec::new(), "{path} does not check");
        for item in &file.items {
            if let coco_grammar::ast::Item::Builtin(decl) = item {
                assert!(
                    decl.doc
                        .as_deref()
                        .is_some_and(|doc| !doc.trim().is_empty()),
                    "{path}: `{}` has no doc",
                    decl.name
                );
            }
        }
    }
}

#[test]
fn every_code_is_documented() {
    let docs = std::fs::read_to_string(repo_root().join("docs/diagnostics.md")).unwrap_or_default();
    for code in Code::ALL {
        assert!(
            docs.contains(&format!("## {code}")),
            "docs/diagnostics.md has no section `## {code}`"
        );
    }
}

#[test]
fn expectation_comments_are_read() {
    let text = "p(X).  % error[E0201] warning[W0502]\nq.\n% a comment error[E0101]\n";
    let expected = expectations(text);
    assert_eq!(
        expected,
        vec![
            (1, "error".to_string(), "E0201".to_string()),
            (1, "warning".to_string(), "W0502".to_string()),
            (3, "error".to_string(), "E0101".to_string()),
        ]
    );
}

fn check_text(text: &str, config: &CheckConfig) -> super::CheckReport {
    let (file, parse_diagnostics) = coco_grammar::parse(coco_grammar::FileId::default(), text);
    assert_eq!(parse_diagnostics, Vec::new(), "test source does not parse");
    check(&file, config)
}

fn find(report: &super::CheckReport, code: Code) -> Option<&coco_grammar::Diagnostic> {
    report
        .diagnostics
        .iter()
        .find(|diagnostic| diagnostic.code == code)
}

#[test]
fn unknown_predicate_suggests_the_closest_name() {
    let text = "safe(x).\nconstitution(X, Z) :- saef(X), safe(Z).\n";
    let report = check_text(text, &CheckConfig::default());
    let diagnostic = find(&report, Code::UnknownPredicate);
    assert_eq!(
        diagnostic.and_then(|d| d.help.clone()),
        Some("did you mean `safe/1`?".to_string())
    );
    // The primary span is the name token only.
    let span = diagnostic.map(|d| d.span.range()).unwrap_or_default();
    assert_eq!(text.get(span), Some("saef"));
}

#[test]
fn arity_mismatch_lists_the_defined_arities() {
    let text = "p(x).\np(x, y).\nconstitution(X, Z) :- p(X, Z, Z).\n";
    let report = check_text(text, &CheckConfig::default());
    let help = find(&report, Code::ArityMismatch).and_then(|d| d.help.clone());
    assert_eq!(help, Some("defined as `p/1` and `p/2`".to_string()));
}

#[test]
fn redeclared_feature_points_at_the_first() {
    let text = "doubt_feature(mode, {a}).\ndoubt_feature(mode, {b}).\nconstitution(x, z).\n";
    let report = check_text(text, &CheckConfig::default());
    let diagnostic = find(&report, Code::DoubtFeatureRedeclared);
    let secondary = diagnostic
        .and_then(|d| d.secondary.first())
        .map(|label| label.span.range());
    assert_eq!(secondary, Some(14..18));
}

#[test]
fn missing_constitution_is_an_error_when_required() {
    // Without queries (a file with queries is a plain ProbLog program and needs no entry clause).
    let text = "a.\nb :- a.\n";
    let warned = check_text(
        text,
        &CheckConfig {
            require_constitution: false,
        },
    );
    let required = check_text(
        text,
        &CheckConfig {
            require_constitution: true,
        },
    );
    assert_eq!(
        find(&warned, Code::MissingConstitution).map(|d| d.severity),
        Some(coco_grammar::Severity::Warning)
    );
    assert_eq!(
        find(&required, Code::MissingConstitution).map(|d| d.severity),
        Some(coco_grammar::Severity::Error)
    );
    // With a query: neither `coco check` nor a landscape needs the entry (the landscape evaluates the
    // query).
    let with_query = "a.\nquery(a).\n";
    for required in [false, true] {
        let config = CheckConfig {
            require_constitution: required,
        };
        assert!(find(&check_text(with_query, &config), Code::MissingConstitution).is_none());
    }
}

#[test]
fn negative_cycle_notes_the_cycle() {
    let text = "s(x).\np(X) :- s(X), \\+ q(X).\nq(X) :- s(X), p(X).\nconstitution(X, X) :- p(X).\n";
    let report = check_text(text, &CheckConfig::default());
    let notes = find(&report, Code::NegationCycleUndecided).map(|d| d.notes.clone());
    assert_eq!(
        notes,
        Some(vec![
            "cycle: p/1 -> \\+ q/1 -> p/1".to_string(),
            "answered only if no ground atom depends on its own negation (the grounder checks, E0402)"
                .to_string()
        ])
    );
    // Without arguments the predicates are the ground atoms: the cycle is real, and an error.
    let propositional = "a :- \\+ b.\nb :- a.\nquery(a).\n";
    let report = check_text(propositional, &CheckConfig::default());
    let notes = find(&report, Code::NegativeCycle).map(|d| d.notes.clone());
    assert_eq!(
        notes,
        Some(vec!["cycle: a/0 -> \\+ b/0 -> a/0".to_string()])
    );
}

#[test]
fn diagnostics_are_sorted_and_all_collected() {
    let text = "2::a.\nconstitution(X, Z) :- nope(X), a, X > Y, Z = 1.\n";
    let report = check_text(text, &CheckConfig::default());
    let codes: Vec<Code> = report.diagnostics.iter().map(|d| d.code).collect();
    assert_eq!(
        codes,
        vec![
            Code::ProbabilityOutOfRange,
            Code::UnknownPredicate,
            Code::NonGroundQuery
        ]
    );
    let starts: Vec<u32> = report.diagnostics.iter().map(|d| d.span.start).collect();
    assert!(starts.windows(2).all(|pair| pair[0] <= pair[1]));
}

#[test]
fn symbols_record_definitions_uses_docs_and_builtins() {
    let text = "%! Red cells.\nbad(X) :- over(X, red).\nconstitution(X, _Z) :- \\+ bad(X).\nquery(bad(x)).\n";
    let report = check_text(text, &CheckConfig::default());
    assert_eq!(report.diagnostics, Vec::new());
    let symbols = &report.symbols;
    let bad = symbols.predicates.get(&super::PredicateKey::new("bad", 1));
    assert_eq!(
        bad.and_then(|symbol| symbol.doc.clone()),
        Some("Red cells.".to_string())
    );
    assert_eq!(bad.map(|symbol| symbol.heads.len()), Some(1));
    let sites: Vec<(super::UseSite, bool)> = bad
        .map(|symbol| {
            symbol
                .uses
                .iter()
                .map(|used| (used.site.clone(), used.negated))
                .collect()
        })
        .unwrap_or_default();
    assert_eq!(
        sites,
        vec![
            (
                super::UseSite::Clause(super::PredicateKey::new("constitution", 2)),
                true
            ),
            (super::UseSite::Query, false)
        ]
    );
    let over = symbols.builtins.get(&super::PredicateKey::new("over", 2));
    assert_eq!(
        over.map(|symbol| symbol.builtin.kind),
        Some(stdlib::BuiltinKind::Probability)
    );
    assert_eq!(over.map(|symbol| symbol.uses.len()), Some(1));
    assert!(over
        .and_then(|symbol| symbol.builtin.doc.as_deref())
        .is_some_and(|doc| doc.contains("fraction of")));
    let use_offset = text.find(", red)").map_or(0, |offset| offset as u32);
    assert_eq!(symbols.symbol_at(use_offset + 2), None);
    let negated_use = text.find("\\+ bad").map_or(0, |offset| offset as u32 + 3);
    assert_eq!(
        symbols.symbol_at(negated_use),
        Some(super::SymbolAt::Predicate(&super::PredicateKey::new(
            "bad", 1
        )))
    );
}
