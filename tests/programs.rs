//! The ProbLog corpus: programs in `tests/programs/` whose answers ProbLog 2 computed, checked against
//! exact inference (`coco_eval::query`), and the circuit of each checked for its structural properties.
//!
//! Every `tests/programs/*.pl` (or `*.coco`) has a sibling `.out` file written by
//! `bench/problog_reference.py` (ProbLog 2 is the oracle; our own output is never blessed into a `.out`).
//! The `.out` format is one of:
//!
//! - answer lines `ATOM: PROBABILITY`, in CoCo's output order (the queries in file order, the instances of
//!   a non-ground query sorted by their text). A trial passes when the program compiles without errors
//!   (warnings are allowed) and gives the same atoms in the same order, each probability within `1e-9`;
//! - a single line `error: CODE` (e.g. `error: E0403`, evidence with probability 0): compiling or
//!   answering must fail with an error diagnostic of that code.
//!
//! A second trial per program (`.../circuit`) checks that the compiled circuit passes
//! `Circuit::check_properties` and that the compiled-program file format round-trips: answering
//! `CompiledProgram::from_text(to_text())` gives bit-for-bit the same answers (or the same error).
//!
//! Programs outside the supported fragment (`tests/programs/unsupported/`) and programs ProbLog answers but
//! CoCo does not yet (`tests/programs/fixme/`, each with ProbLog's answer in its header) carry inline
//! expectations (`% error[E0103]`, see `expectations.rs`) matched against the check pipeline.

use coco_compiler::CompiledProgram;
use coco_eval::query::{self, Answer, QueryRequest};
use coco_eval::render::render_text;
use std::path::{Path, PathBuf};

/// How far a probability may be from ProbLog's (and, below 1e-6, relatively: see `close_enough`).
const TOLERANCE: f64 = 1e-9;

/// What a `.out` file expects.
#[derive(Debug, PartialEq)]
pub enum Expected {
    Answers(Vec<(String, f64)>),
    Error(String),
}

/// The program files directly in `dir` (`.pl` and `.coco`), sorted.
pub fn program_files(dir: &Path) -> Vec<PathBuf> {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return Vec::new();
    };
    let mut found: Vec<PathBuf> = entries
        .flatten()
        .map(|entry| entry.path())
        .filter(|path| {
            path.is_file()
                && path
                    .extension()
                    .is_some_and(|extension| extension == "pl" || extension == "coco")
        })
        .collect();
    found.sort();
    found
}

/// Reads a `.out` file's text.
pub fn parse_expected(text: &str) -> Result<Expected, String> {
    let lines: Vec<&str> = text
        .lines()
        .filter(|line| !line.trim().is_empty())
        .collect();
    if let [only] = lines.as_slice() {
        if let Some(code) = only.strip_prefix("error: ") {
            return Ok(Expected::Error(code.trim().to_string()));
        }
    }
    let mut answers = Vec::new();
    for (idx, line) in lines.iter().enumerate() {
        let parsed = line
            .rsplit_once(": ")
            .and_then(|(atom, value)| Some((atom.to_string(), value.trim().parse::<f64>().ok()?)));
        match parsed {
            Some(answer) => answers.push(answer),
            None => {
                return Err(format!(
                    "line {}: expected `ATOM: PROBABILITY`, found `{line}`",
                    idx + 1
                ))
            }
        }
    }
    Ok(Expected::Answers(answers))
}

/// What our pipeline produced: answers, or the code of the first error.
#[derive(Debug, PartialEq)]
enum Outcome {
    Answers(Vec<Answer>),
    Error(String, String),
}

/// Compiles and answers the program; `Err` is a failure unrelated to the expectation (an unreadable file).
fn run(path: &Path, name: &str) -> Result<(Outcome, Option<CompiledProgram>), String> {
    let text = crate::files::read(path)?;
    let mut sources = coco_grammar::SourceMap::single(name, text);
    coco_eval::load::load_files(&mut sources, path);
    let (compiled, diagnostics) = query::compile(&sources, &QueryRequest::default());
    let errors: Vec<_> = diagnostics
        .iter()
        .filter(|diagnostic| diagnostic.severity == coco_grammar::Severity::Error)
        .cloned()
        .collect();
    if let Some(first) = errors.first() {
        let report = render_text(&errors, &sources, false);
        return Ok((
            Outcome::Error(first.code.as_str().to_string(), report),
            None,
        ));
    }
    let Some(compiled) = compiled else {
        return Err("compilation produced no program and no error".to_string());
    };
    Ok((answer(&compiled), Some(compiled)))
}

fn answer(compiled: &CompiledProgram) -> Outcome {
    match query::answer(compiled) {
        Ok(answers) => Outcome::Answers(answers),
        Err(diagnostic) => Outcome::Error(
            diagnostic.code.as_str().to_string(),
            diagnostic.message.clone(),
        ),
    }
}

/// The answer trial: our answers equal ProbLog's.
pub fn answers(path: &Path, name: &str) -> Result<(), String> {
    let out_path = path.with_extension("out");
    let out_text = crate::files::read(&out_path)?;
    let expected =
        parse_expected(&out_text).map_err(|error| format!("{}: {error}", out_path.display()))?;
    let (outcome, _) = run(path, name)?;
    match (expected, outcome) {
        (Expected::Error(code), Outcome::Error(got, _)) if code == got => Ok(()),
        (Expected::Error(code), Outcome::Error(got, report)) => {
            Err(format!("expected error {code}, got {got}:\n{report}"))
        }
        (Expected::Error(code), Outcome::Answers(answers)) => Err(format!(
            "expected error {code}, got answers:\n{}",
            format_answers(&answers)
        )),
        (Expected::Answers(_), Outcome::Error(_, report)) => {
            Err(format!("expected answers, got errors:\n{report}"))
        }
        (Expected::Answers(expected), Outcome::Answers(answers)) => compare(&expected, &answers),
    }
}

fn compare(expected: &[(String, f64)], answers: &[Answer]) -> Result<(), String> {
    let agrees = expected.len() == answers.len()
        && expected
            .iter()
            .zip(answers)
            .all(|((atom, probability), answer)| {
                *atom == answer.atom && close_enough(*probability, answer.probability)
            });
    if agrees {
        return Ok(());
    }
    let expected_text: String = expected
        .iter()
        .map(|(atom, probability)| format!("{atom}: {probability:.12}\n"))
        .collect();
    Err(format!(
        "answers differ from ProbLog's\nexpected (ProbLog):\n{expected_text}got:\n{}",
        format_answers(answers)
    ))
}

/// Within [`TOLERANCE`] of ProbLog's answer, and below 1e-6 also within a relative 1e-9 of it: an answer
/// of 1e-24 must not pass as 0.
fn close_enough(expected: f64, got: f64) -> bool {
    let difference = (expected - got).abs();
    difference <= TOLERANCE && (expected.abs() >= 1e-6 || difference <= 1e-9 * expected.abs())
}

fn format_answers(answers: &[Answer]) -> String {
    answers.iter().map(|answer| format!("{answer}\n")).collect()
}

/// The circuit trial: structural properties, and the file format round-trips with equal answers.
pub fn circuit(path: &Path, name: &str) -> Result<(), String> {
    let (outcome, compiled) = run(path, name)?;
    let Some(compiled) = compiled else {
        // A program rejected before compilation has no circuit; the answer trial checks the error.
        return match outcome {
            Outcome::Error(..) => Ok(()),
            Outcome::Answers(_) => Err("answers without a compiled program".to_string()),
        };
    };
    compiled
        .circuit
        .check_properties()
        .map_err(|error| format!("the circuit violates a property: {error}"))?;
    let text = compiled.to_text();
    let reloaded = CompiledProgram::from_text(&text)
        .map_err(|error| format!("the compiled program does not read back: {error}\n{text}"))?;
    let again = answer(&reloaded);
    if again != outcome {
        return Err(format!(
            "answers change through the file format:\nbefore: {outcome:?}\nafter: {again:?}"
        ));
    }
    Ok(())
}

/// Checks of the `.out` reader itself.
pub fn self_check() -> Result<(), String> {
    let answers = parse_expected("a: 0.5\nf(x,[1,2]): 1.000000000000\n")?;
    let expected = Expected::Answers(vec![
        ("a".to_string(), 0.5),
        ("f(x,[1,2])".to_string(), 1.0),
    ]);
    if answers != expected {
        return Err(format!("read {answers:?}, expected {expected:?}"));
    }
    if parse_expected("error: E0403\n")? != Expected::Error("E0403".to_string()) {
        return Err("`error: E0403` is not read as an expected error".to_string());
    }
    if parse_expected("a 0.5\n").is_ok() {
        return Err("a line without `: ` was accepted".to_string());
    }
    compare(
        &[("a".to_string(), 0.5)],
        &[Answer {
            atom: "a".to_string(),
            probability: 0.5 + 2e-9,
            estimate_samples: None,
        }],
    )
    .err()
    .map(|_| ())
    .ok_or_else(|| "a difference of 2e-9 was accepted".to_string())
}
