//! The editor grammars agree with the toolchain: every keyword and operator of the lexer
//! (`coco_grammar::token::{KEYWORDS, SYMBOLS}`), every stdlib builtin, argument type and builtin kind is
//! known to the TextMate grammar (VS Code), the tree-sitter grammar and its highlight queries, and the Vim
//! syntax file; and no editor lists a builtin that the stdlib does not declare.
//!
//! The TextMate grammar is read as JSON and its regexes (`match`, `begin`) are searched for each name as a
//! whole word; the tree-sitter grammar is searched for each operator as a JavaScript string literal, the
//! highlight queries for each as a query string. Text search cannot tell whether an operator is matched by
//! a character class, so the last test runs the real TextMate engine: it tokenises a sample built from the
//! same lists with `editors/vscode/test/tokenize.js` (vscode-textmate and Oniguruma, as VS Code does) and
//! checks the scope of every token. That one needs node and the packages `editors/vscode/test/install.sh`
//! installs; without them it says why it is skipped and passes.

use coco_compiler::stdlib::{self, BuiltinKind, ParamType};
use coco_grammar::token::{KEYWORDS, SYMBOLS};
use serde_json::Value;
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::process::Command;

fn repo_path(relative: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .join(relative)
}

fn read(relative: &str) -> Result<String, String> {
    std::fs::read_to_string(repo_path(relative)).map_err(|error| format!("{relative}: {error}"))
}

/// Every `match` and `begin` regex of the TextMate grammar, with the repository entry it belongs to.
fn textmate_regexes() -> Result<Vec<(String, String)>, String> {
    let text = read("editors/vscode/syntaxes/coco.tmLanguage.json")?;
    let grammar: Value = serde_json::from_str(&text).map_err(|error| error.to_string())?;
    let mut regexes = Vec::new();
    collect_regexes(&grammar, "", &mut regexes);
    Ok(regexes)
}

fn collect_regexes(value: &Value, entry: &str, out: &mut Vec<(String, String)>) {
    match value {
        Value::Object(object) => {
            for (key, child) in object {
                match (key.as_str(), child) {
                    ("match" | "begin", Value::String(regex)) => {
                        out.push((entry.to_string(), regex.clone()))
                    }
                    ("repository", Value::Object(entries)) => {
                        for (name, rule) in entries {
                            collect_regexes(rule, name, out);
                        }
                    }
                    _ => collect_regexes(child, entry, out),
                }
            }
        }
        Value::Array(items) => items
            .iter()
            .for_each(|item| collect_regexes(item, entry, out)),
        _ => {}
    }
}

/// True when `word` occurs in `text` not preceded or followed by an identifier character.
fn contains_word(text: &str, word: &str) -> bool {
    let is_ident = |c: char| c.is_ascii_alphanumeric() || c == '_';
    text.match_indices(word).any(|(start, _)| {
        let before = text.get(..start).and_then(|head| head.chars().next_back());
        let after = text
            .get(start + word.len()..)
            .and_then(|tail| tail.chars().next());
        !before.is_some_and(is_ident) && !after.is_some_and(is_ident)
    })
}

/// True when a regex mentions `word` as a whole word (a `\b` before it is a boundary, not a `b`).
fn regex_mentions(regex: &str, word: &str) -> bool {
    contains_word(&regex.replace("\\b", " "), word)
}

/// The stdlib builtin names, sorted.
fn builtin_names() -> BTreeSet<String> {
    stdlib::builtins()
        .decls
        .keys()
        .map(|key| key.name.clone())
        .collect()
}

/// The builtins that are language constants (`true`, ...) rather than callable predicates in the grammars.
const CONSTANTS: &[&str] = &["true", "fail", "false"];

/// Predicates of a library module (`stdlib/cut.pl`, loaded by `:- use_module(library(cut)).`) that the
/// grammars highlight as builtins although the prelude does not declare them: the reverse check lets
/// these be listed.
const LIBRARY_PREDICATES: &[&str] = &["cut"];

#[test]
fn the_keywords_are_in_every_grammar() -> Result<(), String> {
    let regexes = textmate_regexes()?;
    let grammar_js = read("editors/tree-sitter-coco/grammar.js")?;
    let highlights = read("editors/tree-sitter-coco/queries/highlights.scm")?;
    let vim = read("editors/vim/syntax/coco.vim")?;
    let mut missing = Vec::new();
    for keyword in KEYWORDS {
        if !regexes
            .iter()
            .any(|(_, regex)| regex_mentions(regex, keyword))
        {
            missing.push(format!("`{keyword}` in coco.tmLanguage.json"));
        }
        let quoted = [format!("'{keyword}'"), format!("\"{keyword}\"")];
        if !quoted
            .iter()
            .any(|quoted| grammar_js.contains(quoted) || highlights.contains(quoted))
        {
            missing.push(format!("`{keyword}` in grammar.js or highlights.scm"));
        }
        if !contains_word(&vim, keyword) {
            missing.push(format!("`{keyword}` in coco.vim"));
        }
    }
    assert!(missing.is_empty(), "missing: {}", missing.join(", "));
    Ok(())
}

#[test]
fn the_operators_are_in_the_tree_sitter_grammar() -> Result<(), String> {
    let grammar_js = read("editors/tree-sitter-coco/grammar.js")?;
    let highlights = read("editors/tree-sitter-coco/queries/highlights.scm")?;
    let mut missing = Vec::new();
    for symbol in SYMBOLS {
        let escaped = symbol.replace('\\', "\\\\");
        if !grammar_js.contains(&format!("'{escaped}'")) {
            missing.push(format!("'{escaped}' in grammar.js"));
        }
        // The cut is a node of its own in the tree, highlighted as `(cut)`.
        let in_highlights = match *symbol {
            "!" => highlights.contains("(cut)"),
            _ => highlights.contains(&format!("\"{escaped}\"")),
        };
        if !in_highlights {
            missing.push(format!("\"{escaped}\" in highlights.scm"));
        }
    }
    assert!(missing.is_empty(), "missing: {}", missing.join(", "));
    Ok(())
}

#[test]
fn the_builtins_are_in_every_grammar_and_no_grammar_has_others() -> Result<(), String> {
    let names = builtin_names();
    assert!(
        names.contains("over") && names.contains("member"),
        "{names:?}"
    );
    let regexes = textmate_regexes()?;
    let highlights = read("editors/tree-sitter-coco/queries/highlights.scm")?;
    let vim = read("editors/vim/syntax/coco.vim")?;
    let builtin_regexes: Vec<&str> = regexes
        .iter()
        .filter(|(entry, _)| entry == "builtins" || entry == "language-constants")
        .map(|(_, regex)| regex.as_str())
        .collect();
    let mut missing = Vec::new();
    for name in &names {
        if !builtin_regexes
            .iter()
            .any(|regex| regex_mentions(regex, name))
        {
            missing.push(format!("`{name}` in the TextMate builtins"));
        }
        if !highlights.contains(&format!("\"{name}\"")) {
            missing.push(format!("`{name}` in highlights.scm"));
        }
        if !contains_word(&vim, name) {
            missing.push(format!("`{name}` in coco.vim"));
        }
    }
    assert!(missing.is_empty(), "missing: {}", missing.join(", "));

    // The reverse: the TextMate alternation `\b(over|distance|...)` names nothing the stdlib lacks.
    let listed: Vec<&str> = regexes
        .iter()
        .filter(|(entry, _)| entry == "builtins")
        .filter_map(|(_, regex)| {
            let start = regex.find('(')? + 1;
            let end = start + regex.get(start..)?.find(')')?;
            regex.get(start..end)
        })
        .flat_map(|alternation| alternation.split('|'))
        .collect();
    assert!(listed.len() > 3, "no alternation found: {listed:?}");
    let stale: Vec<&&str> = listed
        .iter()
        .filter(|name| !names.contains(**name) && !LIBRARY_PREDICATES.contains(name))
        .collect();
    assert!(
        stale.is_empty(),
        "the TextMate grammar lists builtins the stdlib lacks: {stale:?}"
    );
    assert!(
        CONSTANTS.iter().all(|constant| names.contains(*constant)),
        "the stdlib lost a constant"
    );
    Ok(())
}

#[test]
fn the_declaration_types_and_kinds_are_in_every_grammar() -> Result<(), String> {
    let regexes = textmate_regexes()?;
    let highlights = read("editors/tree-sitter-coco/queries/highlights.scm")?;
    let declaration: Vec<&str> = regexes
        .iter()
        .filter(|(entry, _)| entry == "builtin-declaration")
        .map(|(_, regex)| regex.as_str())
        .collect();
    let kinds = [
        BuiltinKind::Deterministic,
        BuiltinKind::Probability,
        BuiltinKind::Normal,
    ];
    let words = ParamType::ALL
        .iter()
        .map(|param_type| param_type.as_str())
        .chain(kinds.iter().map(|kind| kind.as_str()));
    let mut missing = Vec::new();
    for word in words {
        if !declaration.iter().any(|regex| regex_mentions(regex, word)) {
            missing.push(format!("`{word}` in the TextMate builtin declaration"));
        }
        if !highlights.contains(&format!("\"{word}\"")) {
            missing.push(format!("`{word}` in highlights.scm"));
        }
    }
    assert!(missing.is_empty(), "missing: {}", missing.join(", "));
    Ok(())
}

/// One expectation of the tokenisation test: the token at `line`, `start..end` has a scope starting with
/// one of `scopes`.
struct Expect {
    line: usize,
    start: usize,
    text: String,
    scopes: &'static [&'static str],
}

/// A line of the sample and its tokens: (text, scope prefixes), in order along the line.
type SampleLine = (
    &'static str,
    &'static [(&'static str, &'static [&'static str])],
);

/// A sample of the language built from the lexer's and stdlib's lists, and what each token must be.
fn textmate_sample() -> (String, Vec<Expect>) {
    let mut lines: Vec<String> = Vec::new();
    let mut expects = Vec::new();
    let mut expect_on = |lines: &[String], text: &str, column: usize, scopes: &'static [&str]| {
        expects.push(Expect {
            line: lines.len(),
            start: column,
            text: text.to_string(),
            scopes,
        })
    };

    let fixed: &[SampleLine] = &[
        (
            "%! A doc comment.",
            &[("%!", &["comment.line.documentation"])],
        ),
        ("% A comment.", &[("%", &["comment.line.percentage"])]),
        ("/* block */", &[("/*", &["comment.block"])]),
        (
            "safe(X) :- cell(X), \\+ hazard(X), not(Y).",
            &[
                ("safe", &["entity.name.function"]),
                ("X", &["variable.other"]),
                (":-", &["keyword.operator.neck"]),
                ("\\+", &["keyword.operator.negation"]),
                ("not", &["keyword.operator.negation"]),
                (".", &["punctuation.terminator"]),
            ],
        ),
        (
            "0.3::heads(C) ; 0.7::tails(C) :- coin(C).",
            &[
                ("0.3", &["constant.numeric.float"]),
                ("::", &["keyword.operator.probability"]),
                ("heads", &["entity.name.function"]),
            ],
        ),
        (
            "velocity(z) ~ normal(0.3, 0.1).",
            &[
                ("~", &["keyword.operator.distribution"]),
                ("normal", &["support.function.distribution"]),
            ],
        ),
        (
            "query(safe(a)). evidence(safe(b), true).",
            &[
                ("query", &["keyword.control.directive"]),
                ("evidence", &["keyword.control.directive"]),
                ("true", &["constant.language"]),
            ],
        ),
        (
            "doubt_feature(controller, {tuning_0, tuning_1}).",
            &[("doubt_feature", &["keyword.control.directive"])],
        ),
        (
            ":- builtin(over(location, tag), probability).",
            &[
                ("builtin", &["keyword.control.directive.builtin"]),
                ("over", &["entity.name.function.builtin"]),
                ("location", &["storage.type.argument"]),
                ("probability", &["storage.modifier.kind"]),
            ],
        ),
        (
            "n(X, Y) :- Y is X mod 3.",
            &[
                ("is", &["keyword.operator.word"]),
                ("mod", &["keyword.operator.word"]),
            ],
        ),
    ];
    for (line, tokens) in fixed {
        let mut from = 0;
        for (text, scopes) in *tokens {
            let column = line
                .get(from..)
                .and_then(|rest| rest.find(text))
                .map_or(usize::MAX, |found| from + found);
            expect_on(&lines, text, column, scopes);
            from = column.saturating_add(text.len());
        }
        lines.push(line.to_string());
    }

    // Every builtin called in a body.
    for name in builtin_names() {
        let line = if CONSTANTS.contains(&name.as_str()) {
            format!("r :- {name}.")
        } else {
            format!("r :- {name}(A).")
        };
        let scopes: &'static [&str] = if CONSTANTS.contains(&name.as_str()) {
            &["constant.language"]
        } else {
            &["support.function.builtin"]
        };
        expect_on(&lines, &name, 5, scopes);
        lines.push(line);
    }

    // Every operator and punctuation symbol of the lexer, two spaces apart.
    let mut line = String::from("x :- ");
    for symbol in SYMBOLS {
        let scopes: &'static [&str] = match *symbol {
            "->" | "*->" | "!" => &["invalid.illegal.unsupported"],
            _ => &["keyword.operator", "punctuation"],
        };
        expect_on(&lines, symbol, line.len(), scopes);
        line.push_str(symbol);
        line.push_str("  ");
    }
    lines.push(line);
    (lines.join("\n") + "\n", expects)
}

#[test]
fn the_textmate_grammar_tokenises_every_construct() -> Result<(), String> {
    let script = repo_path("editors/vscode/test/tokenize.js");
    if Command::new("node").arg("--version").output().is_err() {
        println!("skipped: node is not installed (the TextMate tokenisation check needs it)");
        return Ok(());
    }
    if !repo_path("editors/vscode/test/node_modules/vscode-textmate").is_dir() {
        println!(
            "skipped: vscode-textmate is not installed; run editors/vscode/test/install.sh first"
        );
        return Ok(());
    }
    let (sample, expects) = textmate_sample();
    let sample_path =
        std::env::temp_dir().join(format!("coco-textmate-{}.coco", std::process::id()));
    std::fs::write(&sample_path, &sample).map_err(|error| error.to_string())?;
    let output = Command::new("node")
        .arg(&script)
        .arg(&sample_path)
        .output()
        .map_err(|error| format!("cannot run node: {error}"));
    let _ = std::fs::remove_file(&sample_path);
    let output = output?;
    assert!(
        output.status.success(),
        "tokenize.js failed: {}",
        String::from_utf8_lossy(&output.stderr)
    );
    let tokens: Value =
        serde_json::from_slice(&output.stdout).map_err(|error| error.to_string())?;
    let tokens = tokens.as_array().ok_or("tokenize.js printed no array")?;
    let lines: Vec<&str> = sample.lines().collect();

    let mut wrong = Vec::new();
    for expect in &expects {
        let token = tokens.iter().find(|token| {
            token["line"].as_u64() == Some(expect.line as u64)
                && token["start"].as_u64() == Some(expect.start as u64)
        });
        let Some(token) = token else {
            wrong.push(format!(
                "line {}: no token starts at column {} (`{}`)",
                expect.line + 1,
                expect.start,
                expect.text
            ));
            continue;
        };
        let end = token["end"].as_u64().unwrap_or(0) as usize;
        let token_text = lines
            .get(expect.line)
            .and_then(|line| line.get(expect.start..end))
            .unwrap_or("");
        let scopes: Vec<&str> = token["scopes"]
            .as_array()
            .map(|scopes| scopes.iter().filter_map(Value::as_str).collect())
            .unwrap_or_default();
        let scoped = scopes
            .iter()
            .any(|scope| expect.scopes.iter().any(|wanted| scope.starts_with(wanted)));
        if token_text != expect.text || !scoped {
            wrong.push(format!(
                "line {}: `{token_text}` has scopes {scopes:?}, expected `{}` as {:?}",
                expect.line + 1,
                expect.text,
                expect.scopes
            ));
        }
    }
    assert!(
        wrong.is_empty(),
        "{} of {} tokens are wrong:\n{}\n\nsample:\n{sample}",
        wrong.len(),
        expects.len(),
        wrong.join("\n")
    );
    println!("checked {} tokens with vscode-textmate", expects.len());
    Ok(())
}

/// A snippet body with every placeholder replaced by its default (`${1:x}` by `x`, `${2|a,b|}` by `a`,
/// `$0` by nothing), as the editor inserts it before the user types.
fn snippet_defaults(body: &str) -> String {
    let mut out = String::new();
    let mut rest = body;
    while let Some(start) = rest.find('$') {
        out.push_str(&rest[..start]);
        let after = &rest[start + 1..];
        if let Some(inner) = after.strip_prefix('{') {
            let end = inner.find('}').unwrap_or(inner.len());
            let placeholder = &inner[..end];
            let default = match placeholder.split_once(['|', ':']) {
                Some((_, choices)) if placeholder.contains('|') => choices
                    .trim_end_matches('|')
                    .split(',')
                    .next()
                    .unwrap_or(""),
                Some((_, default)) => default,
                None => "",
            };
            out.push_str(default);
            rest = inner.get(end + 1..).unwrap_or("");
        } else {
            let digits = after.chars().take_while(char::is_ascii_digit).count();
            rest = &after[digits..];
        }
    }
    out.push_str(rest);
    out
}

/// Every VS Code snippet, with its defaults filled in, is a clause the parser reads without an error (the
/// language server's own snippets are checked the same way in its `language_words` module).
#[test]
fn the_snippets_are_valid_constitution_text() -> Result<(), String> {
    let text = read("editors/vscode/snippets/coco.json")?;
    let snippets: Value = serde_json::from_str(&text).map_err(|error| error.to_string())?;
    let snippets = snippets.as_object().ok_or("not an object")?;
    assert!(snippets.len() >= 6, "{} snippets", snippets.len());
    for (name, snippet) in snippets {
        let body: Vec<&str> = snippet["body"]
            .as_array()
            .ok_or(format!("{name}: no body"))?
            .iter()
            .filter_map(Value::as_str)
            .collect();
        let source = snippet_defaults(&body.join("\n"));
        let (_, diagnostics) = coco_grammar::parse(coco_grammar::FileId::default(), &source);
        assert!(
            diagnostics.iter().all(|d| !d.is_error()),
            "snippet `{name}` reads as `{source}`: {diagnostics:?}"
        );
    }
    let manifest: Value = serde_json::from_str(&read("editors/vscode/package.json")?)
        .map_err(|error| error.to_string())?;
    assert_eq!(
        manifest["contributes"]["snippets"][0]["path"],
        "./snippets/coco.json"
    );
    assert_eq!(snippet_defaults("${1:0.5}::${2:a}.$0"), "0.5::a.");
    assert_eq!(
        snippet_defaults("x ~ ${3|normal,beta|}(1)"),
        "x ~ normal(1)"
    );
    Ok(())
}

/// The Zed extension (editors/zed) serves the same language as the other editors: its highlight queries
/// are the tree-sitter grammar's (a copy, since Zed reads them from the extension's own folder), its
/// language server is declared for the language its config names, under the name its code looks up in
/// the user's settings, and its grammar entry points at the tree-sitter folder. (Building its
/// WebAssembly needs the wasm32-wasip1 target; see editors/README.md.)
#[test]
fn the_zed_extension_matches_the_tree_sitter_grammar() -> Result<(), String> {
    let queries = "editors/tree-sitter-coco/queries/highlights.scm";
    assert!(
        read("editors/zed/languages/coco/highlights.scm")? == read(queries)?,
        "editors/zed/languages/coco/highlights.scm differs from {queries}: copy it over"
    );
    let parse = |relative: &str| -> Result<toml::Table, String> {
        read(relative)?
            .parse::<toml::Table>()
            .map_err(|error| format!("{relative}: {error}"))
    };
    let manifest = parse("editors/zed/extension.toml")?;
    let config = parse("editors/zed/languages/coco/config.toml")?;
    let language = config.get("name").and_then(toml::Value::as_str);
    assert_eq!(language, Some("CoCo"));
    let server_languages = manifest
        .get("language_servers")
        .and_then(|servers| servers.get("coco"))
        .and_then(|server| server.get("languages"))
        .and_then(toml::Value::as_array)
        .ok_or("extension.toml declares no language server `coco`")?;
    assert!(server_languages
        .iter()
        .any(|name| name.as_str() == language));
    assert!(read("editors/zed/src/lib.rs")?.contains("const SERVER_NAME: &str = \"coco\";"));
    let grammar_name = config
        .get("grammar")
        .and_then(toml::Value::as_str)
        .ok_or("config.toml names no grammar")?;
    let grammar_path = manifest
        .get("grammars")
        .and_then(|grammars| grammars.get(grammar_name))
        .and_then(|grammar| grammar.get("path"))
        .and_then(toml::Value::as_str)
        .ok_or("extension.toml has no path for the grammar")?;
    assert!(repo_path(grammar_path).join("grammar.js").is_file());
    let suffixes = config
        .get("path_suffixes")
        .and_then(toml::Value::as_array)
        .ok_or("config.toml has no path_suffixes")?;
    assert!(suffixes
        .iter()
        .any(|suffix| suffix.as_str() == Some("coco")));
    Ok(())
}

/// The Vim files as Vim loads them (`editors/vim` first on the runtime path, `filetype plugin indent
/// on`): a `.coco` file gets the `coco` filetype, `%` comments (`commentstring`, `comments`) and
/// four-space indentation, and `gg=G` re-indents a clause typed flush left: its body one level in,
/// the next clause back at column 0. Without vim the test says it is skipped.
#[test]
fn vim_detects_comments_and_indents_a_constitution() -> Result<(), String> {
    if Command::new("vim").arg("--version").output().is_err() {
        println!("skipped: vim is not installed (the ftplugin and indent check needs it)");
        return Ok(());
    }
    let folder = std::env::temp_dir().join(format!("coco-vim-{}", std::process::id()));
    std::fs::create_dir_all(&folder).map_err(|error| error.to_string())?;
    let typed = folder.join("typed.coco");
    let indented = folder.join("indented.coco");
    let settings = folder.join("settings.txt");
    std::fs::write(
        &typed,
        "safe(X) :-\ndistance(X, road) > 0.5,\n% a comment\nover(X, park).\nnext(a).\n",
    )
    .map_err(|error| error.to_string())?;
    let output = Command::new("vim")
        .args(["-N", "-u", "NONE", "-i", "NONE", "-es", "--cmd"])
        .arg(format!("set rtp^={}", repo_path("editors/vim").display()))
        .args(["--cmd", "filetype plugin indent on", "-c"])
        .arg(format!("edit {}", typed.display()))
        .args(["-c", "normal gg=G", "-c"])
        .arg(format!("redir! > {}", settings.display()))
        .args([
            "-c",
            "silent echo &filetype '|' &commentstring '|' &comments '|' &shiftwidth '|' &expandtab",
            "-c",
            "redir END",
            "-c",
        ])
        .arg(format!("write! {}", indented.display()))
        .args(["-c", "qa!"])
        .output()
        .map_err(|error| format!("cannot run vim: {error}"))?;
    let read_back = |path: &Path| std::fs::read_to_string(path).map_err(|error| error.to_string());
    let (settings_text, indented_text) = (read_back(&settings), read_back(&indented));
    let _ = std::fs::remove_dir_all(&folder);
    let settings_text = settings_text.map_err(|error| {
        format!(
            "vim wrote no settings ({error}): {}",
            String::from_utf8_lossy(&output.stderr)
        )
    })?;
    let fields: Vec<&str> = settings_text.trim().split(" | ").collect();
    assert_eq!(
        fields,
        ["coco", "% %s", ":%!,:%,s1:/*,mb:*,ex:*/", "4", "1"],
        "filetype | commentstring | comments | shiftwidth | expandtab"
    );
    assert_eq!(
        indented_text?,
        "safe(X) :-\n    distance(X, road) > 0.5,\n    % a comment\n    over(X, park).\nnext(a).\n"
    );
    Ok(())
}
