//! ProbLog's arithmetic table, row by row: `tests/arithmetic/problog.tsv` holds expressions and goals with
//! the answers ProbLog 2 gave (written by `bench/problog_arithmetic.py`, never by CoCo), and every row runs
//! through CoCo's whole pipeline (`coco_eval::query`) as a program of its own.
//!
//! An `is` row is the program `r(X) :- X is EXPR. query(r(_)).`; its answer is the value of `X` with its
//! type (`int 8`, `float 2.0`) or `error`. Integers must be equal; floats equal up to a relative 1e-12
//! (libm and Python's `math` may differ in the last bit); `nan` and the infinities exactly. A `goal` row is
//! `t :- GOAL. query(t).`, answered `true`, `false` or `error`.

use coco_eval::query::{self, QueryRequest};
use coco_grammar::{Severity, SourceMap};
use std::path::Path;

/// One row's answer.
#[derive(Debug, PartialEq)]
enum Value {
    Int(i64),
    Float(f64),
    True,
    False,
    Error,
}

fn parse_value(text: &str) -> Result<Value, String> {
    let text = text.trim();
    Ok(match text.split_once(' ') {
        Some(("int", number)) => {
            Value::Int(number.parse().map_err(|_| format!("bad int `{text}`"))?)
        }
        Some(("float", number)) => {
            Value::Float(number.parse().map_err(|_| format!("bad float `{text}`"))?)
        }
        _ => match text {
            "true" => Value::True,
            "false" => Value::False,
            "error" => Value::Error,
            _ => return Err(format!("unknown answer `{text}`")),
        },
    })
}

/// The answers of a program (atom and probability), or `None` when CoCo reports an error.
fn answers(program: &str) -> Option<Vec<(String, f64)>> {
    let sources = SourceMap::single("row", program.to_string());
    let (compiled, diagnostics) = query::compile(&sources, &QueryRequest::default());
    if diagnostics.iter().any(|d| d.severity == Severity::Error) {
        return None;
    }
    let answers = query::answer(&compiled?).ok()?;
    Some(
        answers
            .into_iter()
            .map(|a| (a.atom, a.probability))
            .collect(),
    )
}

fn run_is(expression: &str) -> Value {
    let Some(answers) = answers(&format!("r(X) :- X is {expression}.\nquery(r(_)).\n")) else {
        return Value::Error;
    };
    let found: Vec<&String> = answers
        .iter()
        .filter(|(_, p)| *p > 0.5)
        .map(|(a, _)| a)
        .collect();
    let [atom] = found.as_slice() else {
        return Value::Error;
    };
    let text = atom.trim_start_matches("r(").trim_end_matches(')');
    match text.parse::<i64>() {
        Ok(int) => Value::Int(int),
        Err(_) => text.parse::<f64>().map_or(Value::Error, Value::Float),
    }
}

fn run_goal(goal: &str) -> Value {
    match answers(&format!("t :- {goal}.\nquery(t).\n")) {
        None => Value::Error,
        Some(answers) if answers.iter().any(|(atom, p)| atom == "t" && *p > 0.5) => Value::True,
        Some(_) => Value::False,
    }
}

fn agrees(expected: &Value, got: &Value) -> bool {
    match (expected, got) {
        (Value::Float(a), Value::Float(b)) => {
            (a.is_nan() && b.is_nan())
                || a == b
                || (a.is_finite() && (a - b).abs() <= 1e-12 * a.abs().max(1e-300))
        }
        _ => expected == got,
    }
}

/// Every row of the table: the rows that disagree, with both answers.
pub fn check(root: &Path) -> Result<(), String> {
    let path = root.join("tests/arithmetic/problog.tsv");
    let text = crate::files::read(&path)?;
    let mut failures = Vec::new();
    let mut rows = 0;
    for (idx, line) in text.lines().enumerate() {
        if line.starts_with('#') || line.trim().is_empty() {
            continue;
        }
        let fields: Vec<&str> = line.split('\t').collect();
        let [kind, term, answer] = fields.as_slice() else {
            return Err(format!(
                "{}:{}: expected three tab-separated fields",
                path.display(),
                idx + 1
            ));
        };
        let expected =
            parse_value(answer).map_err(|e| format!("{}:{}: {e}", path.display(), idx + 1))?;
        let got = match *kind {
            "is" => run_is(term),
            "goal" => run_goal(term),
            other => {
                return Err(format!(
                    "{}:{}: unknown kind `{other}`",
                    path.display(),
                    idx + 1
                ))
            }
        };
        rows += 1;
        if !agrees(&expected, &got) {
            failures.push(format!(
                "line {}: {kind} {term}: ProbLog {expected:?}, CoCo {got:?}",
                idx + 1
            ));
        }
    }
    if rows < 100 {
        return Err(format!("only {rows} rows in {}", path.display()));
    }
    if failures.is_empty() {
        Ok(())
    } else {
        Err(format!(
            "{} of {rows} rows differ from ProbLog:\n{}",
            failures.len(),
            failures.join("\n")
        ))
    }
}
