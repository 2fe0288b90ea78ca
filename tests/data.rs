//! The data-driven test suite: one trial per data file, run by libtest-mimic (`harness = false`).
//!
//! - `tests/parse/ok/*.coco`: parse without diagnostics; the tree dump (`coco_grammar::print::dump`) equals
//!   the sibling `.tree` file; and the canonical re-printing (`print::program`) parses back to the same dump.
//! - `tests/parse/err/*.coco`: the syntax diagnostics equal the file's inline expectations
//!   (`% error[E0010]`, see `expectations.rs`).
//! - `tests/diagnostics/*.coco`: the same, for all diagnostics of the check pipeline.
//! - `examples/**/*.coco` and `stdlib/*.coco`: the check pipeline reports nothing, not even a warning.
//! - `tests/programs/*.pl|*.coco`: exact inference gives ProbLog 2's answers (the sibling `.out`), and the
//!   circuit is well formed and survives the compiled-program file format (`programs.rs`);
//!   `tests/programs/unsupported/` and `tests/programs/fixme/`: inline expectations, as for diagnostics.
//! - `tests/arithmetic/problog.tsv`: ProbLog's arithmetic table, every row against CoCo (`arithmetic.rs`).
//! - `tests/repl/*.session`: typed lines and the exact text the REPL session prints (`repl.rs`).
//! - `reliability/...`: generated inputs that used to abort or run away (deep nesting, diagnostic floods,
//!   and the grounding and compilation budgets of `reliability.rs`), each with its expected diagnostic;
//! - `harness/...`: checks of the expectation matcher itself, and a property trial that checking and
//!   rendering never panic (`render_fuzz.rs`).
//!
//! The trial list comes from the file system, so a new data file joins the suite by existing. Expected files
//! are blessed with `UPDATE_EXPECT=1 cargo test -p coco-tests` (the expect-test convention). The CLI runs
//! (`tests/cli/*.case`) live in `runtime/tests/cli.rs`, where Cargo builds the `coco` binary for them.

mod arithmetic;
mod expectations;
mod files;
mod programs;
mod reliability;
mod render_fuzz;
mod repl;

use coco_compiler::FrontConfig;
use coco_eval::render::render_text;
use coco_grammar::{FileId, SourceMap};
use libtest_mimic::{Arguments, Failed, Trial};
use std::path::{Path, PathBuf};

fn main() {
    let arguments = Arguments::from_args();
    let root = files::workspace_root();
    let mut trials = Vec::new();
    for path in files::coco_files(&root.join("tests/parse/ok"), false) {
        trials.push(trial(&path, parse_ok));
    }
    for path in files::coco_files(&root.join("tests/parse/err"), false) {
        trials.push(trial(&path, parse_err));
    }
    for path in files::coco_files(&root.join("tests/diagnostics"), false) {
        trials.push(trial(&path, diagnostics));
    }
    let programs = files::coco_files(&root.join("examples"), true)
        .into_iter()
        .chain(files::coco_files(&root.join("stdlib"), false));
    for path in programs {
        trials.push(trial(&path, checks_clean));
    }
    for path in programs::program_files(&root.join("tests/programs")) {
        trials.push(trial(&path, program_answers));
        let name = format!("{}/circuit", files::trial_name(&path));
        trials.push(Trial::test(name, move || {
            programs::circuit(&path, &display_name(&path)).map_err(Failed::from)
        }));
    }
    for folder in ["tests/programs/unsupported", "tests/programs/fixme"] {
        for path in programs::program_files(&root.join(folder)) {
            trials.push(trial(&path, diagnostics));
        }
    }
    for path in files::files_with_extension(&root.join("tests/repl"), "session") {
        let name = files::trial_name(&path);
        trials.push(Trial::test(name, move || {
            repl::run(&path).map_err(Failed::from)
        }));
    }
    let folders_root = root.clone();
    trials.push(Trial::test("harness/data_folders_have_files", move || {
        data_folders_have_files(&folders_root).map_err(Failed::from)
    }));
    let arithmetic_root = root.clone();
    trials.push(Trial::test("arithmetic/problog", move || {
        arithmetic::check(&arithmetic_root).map_err(Failed::from)
    }));
    trials.push(Trial::test("harness/programs/out_format", || {
        programs::self_check().map_err(Failed::from)
    }));
    for (name, check) in expectations::self_checks() {
        trials.push(Trial::test(
            format!("harness/expectations/{name}"),
            move || check().map_err(Failed::from),
        ));
    }
    trials.push(Trial::test("reliability/deep_terms", || {
        deep_terms().map_err(Failed::from)
    }));
    for case in reliability::cases() {
        let name = format!("reliability/budget/{}", case.name);
        trials.push(Trial::test(name, move || {
            reliability::run(&case).map_err(Failed::from)
        }));
    }
    for depth in reliability::depth::DEPTHS {
        let doors: [(&str, DepthDoor); 3] = [
            ("compiled", reliability::depth::compiled),
            ("repl", reliability::depth::repl),
            ("language_server", reliability::depth::language_server),
        ];
        for (door, check) in doors {
            trials.push(Trial::test(
                format!("reliability/depth/{door}/{depth}"),
                move || check(depth).map_err(Failed::from),
            ));
        }
    }
    trials.push(Trial::test("reliability/diagnostic_flood", || {
        diagnostic_flood().map_err(Failed::from)
    }));
    trials.push(Trial::test("architecture/light_core_crates", || {
        light_core_crates().map_err(Failed::from)
    }));
    trials.push(Trial::test("architecture/one_front_end_path", || {
        one_front_end_path().map_err(Failed::from)
    }));
    trials.push(Trial::test("harness/render_never_panics", || {
        render_fuzz::render_never_panics().map_err(Failed::from)
    }));
    libtest_mimic::run(&arguments, trials).exit();
}

/// The folders the trials above come from hold data files: the trial list comes from the file system, so
/// a renamed or emptied folder would otherwise drop its trials without a word (`tests/programs/fixme/`
/// may be empty: it holds what CoCo does not answer yet).
fn data_folders_have_files(root: &Path) -> Result<(), String> {
    let coco =
        |folder: &str, recursive: bool| files::coco_files(&root.join(folder), recursive).len();
    let counts = [
        ("tests/parse/ok", coco("tests/parse/ok", false)),
        ("tests/parse/err", coco("tests/parse/err", false)),
        ("tests/diagnostics", coco("tests/diagnostics", false)),
        ("examples", coco("examples", true)),
        ("stdlib", coco("stdlib", false)),
        (
            "tests/programs",
            programs::program_files(&root.join("tests/programs")).len(),
        ),
        (
            "tests/programs/unsupported",
            programs::program_files(&root.join("tests/programs/unsupported")).len(),
        ),
        (
            "tests/repl",
            files::files_with_extension(&root.join("tests/repl"), "session").len(),
        ),
    ];
    let empty: Vec<&str> = counts
        .iter()
        .filter(|(_, count)| *count == 0)
        .map(|(folder, _)| *folder)
        .collect();
    if empty.is_empty() {
        Ok(())
    } else {
        Err(format!(
            "no data files in {} (under {})",
            empty.join(", "),
            root.display()
        ))
    }
}

fn trial(path: &Path, run: fn(&Path) -> Result<(), String>) -> Trial {
    let path: PathBuf = path.to_path_buf();
    Trial::test(files::trial_name(&path), move || {
        run(&path).map_err(Failed::from)
    })
}

fn display_name(path: &Path) -> String {
    let root = files::workspace_root();
    path.strip_prefix(&root)
        .unwrap_or(path)
        .display()
        .to_string()
}

/// A well-formed file: no syntax diagnostics, the expected tree, and a re-printing that parses back to it.
fn parse_ok(path: &Path) -> Result<(), String> {
    let source = files::read(path)?;
    let (source_file, diagnostics) = coco_grammar::parse(FileId::default(), &source);
    if !diagnostics.is_empty() {
        return Err(render_text(
            &diagnostics,
            &SourceMap::single(display_name(path), source),
            false,
        ));
    }
    let tree = coco_grammar::print::dump(&source_file);
    let tree_path = path.with_extension("tree");
    let tree_file = expect_test::ExpectFile {
        path: tree_path,
        position: file!(),
    };
    tree_file.assert_eq(&tree);

    let printed = coco_grammar::print::program(&source_file);
    let (reparsed, diagnostics) = coco_grammar::parse(FileId::default(), &printed);
    if !diagnostics.is_empty() {
        let report = render_text(
            &diagnostics,
            &SourceMap::single("(re-printed)", printed.clone()),
            false,
        );
        return Err(format!(
            "the re-printed program does not parse:\n{printed}\n{report}"
        ));
    }
    let reprinted = coco_grammar::print::program(&reparsed);
    if reprinted != printed {
        return Err(format!(
            "printing is not stable:\nfirst:\n{printed}\nsecond:\n{reprinted}"
        ));
    }
    Ok(())
}

/// A file with syntax errors: exactly the expected syntax diagnostics.
fn parse_err(path: &Path) -> Result<(), String> {
    let source = files::read(path)?;
    let (_, diagnostics) = coco_grammar::parse(FileId::default(), &source);
    if diagnostics.is_empty() {
        return Err(
            "the parser reported nothing for a file meant to have syntax errors".to_string(),
        );
    }
    expectations::match_expectations(&display_name(path), &source, &diagnostics)
}

/// A file with inline expectations for the whole check pipeline.
fn diagnostics(path: &Path) -> Result<(), String> {
    let source = files::read(path)?;
    let name = display_name(path);
    let diagnostics = check_source(&name, &source);
    expectations::match_expectations(&name, &source, &diagnostics)
}

/// A corpus program: the answers of its `.out` file.
fn program_answers(path: &Path) -> Result<(), String> {
    programs::answers(path, &display_name(path))
}

/// One way into the toolchain that the depth reliability cases go through (compiled, REPL, server).
type DepthDoor = fn(usize) -> Result<(), String>;

/// An example or stdlib file: checks without any diagnostic.
fn checks_clean(path: &Path) -> Result<(), String> {
    let source = files::read(path)?;
    let name = display_name(path);
    let diagnostics = check_source(&name, &source);
    if diagnostics.is_empty() {
        Ok(())
    } else {
        Err(render_text(
            &diagnostics,
            &SourceMap::single(name, source),
            false,
        ))
    }
}

/// Every diagnostic of one file, through the compiler's driver (as `coco check` reports them).
fn check_source(name: &str, source: &str) -> Vec<coco_grammar::Diagnostic> {
    let sources = SourceMap::single(name, source);
    coco_compiler::analyse(&sources, &FrontConfig::default()).diagnostics
}

/// Architecture invariant: only the compiler's driver parses and checks a program (the stdlib table parses
/// its own embedded declarations; tests may parse). Any other caller of the parser or the checker in the
/// compiler, the runtime or the CLI is a second front-end path, and so is any non-test use of the
/// compiler's `testing` internals.
fn one_front_end_path() -> Result<(), String> {
    let root = files::workspace_root();
    let allowed = ["compiler/src/driver.rs", "compiler/src/stdlib.rs"];
    let mut offenders = Vec::new();
    let mut checked_any = false;
    for folder in ["compiler/src", "runtime"] {
        for path in rust_files_under(&root.join(folder)) {
            let relative = display_name(&path);
            let is_test = relative.ends_with("/tests.rs")
                || relative.contains("/tests/")
                || relative.contains("/benches/");
            if allowed.contains(&relative.as_str()) || is_test {
                continue;
            }
            let text = files::read(&path)?;
            checked_any = true;
            // Inline test modules come last in a file; only the code before them counts.
            let code = text.split("#[cfg(test)]").next().unwrap_or("");
            // `coco_compiler::testing` (compiler/src/lib.rs) is support for the differential tests, kept
            // out of every crate's non-test code by the `coco_compiler::testing` pattern below: its
            // `compile_source` parses and compiles without the checker on purpose.
            let code = without_testing_module(code);
            for (line_idx, line) in code.lines().enumerate() {
                let calls_front_end = line.contains("coco_grammar::parse(")
                    || line.contains("check::check(")
                    || line.contains("check_with_builtins(")
                    || line.contains("coco_compiler::testing");
                if calls_front_end && !line.trim_start().starts_with("//") {
                    offenders.push(format!("{relative}:{}: {}", line_idx + 1, line.trim()));
                }
            }
        }
    }
    if offenders.is_empty() && checked_any {
        Ok(())
    } else {
        Err(format!(
            "a second front-end path (call coco_compiler::analyse instead):\n{}",
            offenders.join("\n")
        ))
    }
}

/// `code` without the body of a top-level `pub mod testing { ... }` (up to the first line that is `}`).
fn without_testing_module(code: &str) -> String {
    let mut kept = Vec::new();
    let mut inside = false;
    for line in code.lines() {
        if line.starts_with("pub mod testing {") {
            inside = true;
        }
        // Blank lines keep the line numbers of what follows.
        kept.push(if inside { "" } else { line });
        if inside && line == "}" {
            inside = false;
        }
    }
    kept.join("\n")
}

/// Every `.rs` file below `dir`, sorted.
fn rust_files_under(dir: &Path) -> Vec<PathBuf> {
    let mut found = files::files_with_extension(dir, "rs");
    let mut folders: Vec<PathBuf> = std::fs::read_dir(dir)
        .map(|entries| {
            entries
                .flatten()
                .map(|entry| entry.path())
                .filter(|path| path.is_dir())
                .collect()
        })
        .unwrap_or_default();
    folders.sort();
    for folder in folders {
        found.extend(rust_files_under(&folder));
    }
    found
}

/// Architecture invariant: the grammar, the compiler and the evaluator build without the heavy or
/// front-end dependencies (the language server's types, the terminal, the doubt model's tensors, Python).
fn light_core_crates() -> Result<(), String> {
    let root = files::workspace_root();
    let heavy = [
        "lsp-types",
        "lsp-server",
        "rustyline",
        "clap",
        "candle-core",
        "candle-nn",
        "pyo3",
    ];
    let mut problems = Vec::new();
    for manifest in [
        "grammar/Cargo.toml",
        "compiler/Cargo.toml",
        "runtime/eval/Cargo.toml",
    ] {
        let text = files::read(&root.join(manifest))?;
        for line in text.lines() {
            let name = line.split(['.', '=', ' ']).next().unwrap_or("").trim();
            if heavy.contains(&name) {
                problems.push(format!("{manifest}: depends on `{name}`"));
            }
        }
    }
    if problems.is_empty() {
        Ok(())
    } else {
        Err(problems.join("\n"))
    }
}

/// No nesting a user can write makes the front end overflow its stack: each shape, 10^5 levels deep and
/// generated here (not committed), is one E0018 at its clause; a 10^5-goal body and 10^5 parentheses are
/// not nesting and check clean. Runs on the test harness's ordinary thread, with no big stack.
fn deep_terms() -> Result<(), String> {
    let n = 100_000;
    let nested = |open: &str, leaf: &str, close: &str| {
        format!("{}{leaf}{}", open.repeat(n), close.repeat(n))
    };
    let too_deep = [
        (
            "not",
            format!("a :- {}.\nquery(a).\n", nested("not(", "b", ")")),
        ),
        (
            "negation",
            format!("a :- {}b.\nb.\nquery(a).\n", "\\+ ".repeat(n)),
        ),
        (
            "compound",
            format!("a(X) :- X = {}.\nquery(a(_)).\n", nested("f(", "b", ")")),
        ),
        (
            "list",
            format!("a(X) :- X = {}.\nquery(a(_)).\n", nested("[", "", "]")),
        ),
        (
            "sum",
            format!("a(X) :- X is {}.\nquery(a(_)).\n", vec!["1"; n].join("+")),
        ),
    ];
    for (shape, text) in &too_deep {
        let sources = SourceMap::single(format!("{shape}.coco"), text.as_str());
        let diagnostics = coco_compiler::analyse(&sources, &FrontConfig::default()).diagnostics;
        let errors: Vec<&str> = diagnostics
            .iter()
            .filter(|d| d.is_error())
            .map(|d| d.code.as_str())
            .collect();
        if errors != ["E0018"] {
            return Err(format!(
                "{shape} nested {n} deep: errors {errors:?}, expected [E0018]"
            ));
        }
    }
    let fine = [
        (
            "long body",
            format!("a :- {}.\nb.\nquery(a).\n", vec!["b"; n].join(", ")),
        ),
        (
            "parentheses",
            format!("a :- {}.\nb.\nquery(a).\n", nested("(", "b", ")")),
        ),
    ];
    for (shape, text) in &fine {
        let sources = SourceMap::single(format!("{shape}.coco"), text.as_str());
        let diagnostics = coco_compiler::analyse(&sources, &FrontConfig::default()).diagnostics;
        if !diagnostics.is_empty() {
            let codes: Vec<&str> = diagnostics.iter().map(|d| d.code.as_str()).collect();
            return Err(format!("{shape} ({n}): unexpected diagnostics {codes:?}"));
        }
    }
    Ok(())
}

/// A flood of problems stays small: a 10,000-character run of stray characters is one E0001, and 9,000
/// problems in one source are the first 200 plus one E0019 that counts the rest (and is an error, since
/// errors were left out).
fn diagnostic_flood() -> Result<(), String> {
    let stray = format!("a :- {}.\nquery(a).\n", "#".repeat(10_000));
    let sources = SourceMap::single("stray.coco", stray.as_str());
    let diagnostics = coco_compiler::analyse(&sources, &FrontConfig::default()).diagnostics;
    let n_unexpected = diagnostics
        .iter()
        .filter(|d| d.code.as_str() == "E0001")
        .count();
    if n_unexpected != 1 {
        return Err(format!(
            "{n_unexpected} E0001 for one run of stray characters"
        ));
    }
    let many: String = (0..3_000)
        .map(|i| format!("p{i}(X) :- q(Y). "))
        .collect::<String>()
        + "\nq(a).\n";
    let sources = SourceMap::single("many.coco", many.as_str());
    let diagnostics = coco_compiler::analyse(&sources, &FrontConfig::default()).diagnostics;
    let summary = diagnostics.last().ok_or("no diagnostics")?;
    if diagnostics.len() != 201 || summary.code.as_str() != "E0019" || !summary.is_error() {
        return Err(format!(
            "{} diagnostics, the last {} ({:?})",
            diagnostics.len(),
            summary.code.as_str(),
            summary.severity
        ));
    }
    if !summary.message.contains("more errors") {
        return Err(format!("summary: {}", summary.message));
    }
    Ok(())
}
