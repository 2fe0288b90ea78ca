//! Runs the built `coco` binary on the cases in `tests/cli/*.case` and checks exit code, stdout and stderr.
//!
//! The cases live beside the other data files of the suite, but the runner lives here, in the runtime
//! crate, because only a package's own integration tests get its binary built and its path in
//! `CARGO_BIN_EXE_coco`; this way `cargo test --workspace` and `cargo test -p coco-cli` always run
//! the binary they just built.
//!
//! A case file is a list of lines `directive: value` (`#` starts a comment line); the program runs with
//! `tests/cli/` as its working directory and `NO_COLOR` unset, its output a pipe:
//!
//! - `args: check --format json files/a.coco`: the arguments, split at whitespace (required);
//! - `exit: 1`: the exit code (required);
//! - `stdout: text` / `stderr: text`: the stream contains the text (`\e` stands for ESC);
//! - `stdout-lacks: text` / `stderr-lacks: text`: it does not;
//! - `stdout-empty` / `stderr-empty`: nothing was written there;
//! - `json-length: 3`: stdout is one JSON array of that length;
//! - `json-fields: file code ...`: every element of that array is an object with these fields.
//!
//! `$SCRATCH` in any value is a folder of this run's own (under the system's temporary folder, named by
//! the test process's id), so two runs at once on one machine never write each other's files. The cases
//! share it and run in name order, so one case may read what an earlier one wrote (`starmap_1_save`,
//! then `starmap_2_eval`). It is removed when every case passed and kept, named in the report, otherwise.
//!
//! All cases run in one test, which reports every failing case, each with what the program printed.

use std::path::{Path, PathBuf};
use std::process::Command;

#[test]
fn cli_cases() {
    let cases_dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/cli");
    let mut case_paths: Vec<PathBuf> = std::fs::read_dir(&cases_dir)
        .map(|entries| entries.flatten().map(|entry| entry.path()).collect())
        .unwrap_or_default();
    case_paths.retain(|path| {
        path.extension()
            .is_some_and(|extension| extension == "case")
    });
    case_paths.sort();
    assert!(
        !case_paths.is_empty(),
        "no cases found in {}",
        cases_dir.display()
    );

    let scratch = std::env::temp_dir().join(format!("coco-cli-cases-{}", std::process::id()));
    let made = std::fs::create_dir_all(&scratch);
    assert!(made.is_ok(), "cannot make {}: {made:?}", scratch.display());
    let failures: Vec<String> = case_paths
        .iter()
        .filter_map(|path| run_case(path, &cases_dir, &scratch).err())
        .collect();
    assert!(
        failures.is_empty(),
        "{} of {} CLI cases failed (their files are in {}):\n\n{}",
        failures.len(),
        case_paths.len(),
        scratch.display(),
        failures.join("\n\n")
    );
    let removed = std::fs::remove_dir_all(&scratch);
    assert!(
        removed.is_ok(),
        "cannot remove {}: {removed:?}",
        scratch.display()
    );
}

#[derive(Debug)]
enum Check {
    Contains(Stream, String),
    Lacks(Stream, String),
    Empty(Stream),
    JsonLength(usize),
    JsonFields(Vec<String>),
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Stream {
    Stdout,
    Stderr,
}

struct Case {
    args: Vec<String>,
    exit: i32,
    checks: Vec<Check>,
}

fn parse_case(text: &str, scratch: &Path) -> Result<Case, String> {
    let scratch = scratch
        .to_str()
        .ok_or_else(|| format!("the scratch folder {} is not UTF-8", scratch.display()))?;
    let mut args = None;
    let mut exit = None;
    let mut checks = Vec::new();
    for line in text.lines() {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let (directive, value) = line
            .split_once(':')
            .map_or((line, ""), |(d, v)| (d.trim(), v.trim()));
        let value = value.replace("\\e", "\x1b").replace("$SCRATCH", scratch);
        match directive {
            "args" => args = Some(value.split_whitespace().map(str::to_string).collect()),
            "exit" => {
                exit = Some(
                    value
                        .parse::<i32>()
                        .map_err(|_| format!("bad exit code `{value}`"))?,
                )
            }
            "stdout" => checks.push(Check::Contains(Stream::Stdout, value)),
            "stderr" => checks.push(Check::Contains(Stream::Stderr, value)),
            "stdout-lacks" => checks.push(Check::Lacks(Stream::Stdout, value)),
            "stderr-lacks" => checks.push(Check::Lacks(Stream::Stderr, value)),
            "stdout-empty" => checks.push(Check::Empty(Stream::Stdout)),
            "stderr-empty" => checks.push(Check::Empty(Stream::Stderr)),
            "json-length" => checks.push(Check::JsonLength(
                value
                    .parse()
                    .map_err(|_| format!("bad json-length `{value}`"))?,
            )),
            "json-fields" => checks.push(Check::JsonFields(
                value.split_whitespace().map(str::to_string).collect(),
            )),
            other => return Err(format!("unknown directive `{other}`")),
        }
    }
    Ok(Case {
        args: args.ok_or("missing `args:`")?,
        exit: exit.ok_or("missing `exit:`")?,
        checks,
    })
}

fn run_case(path: &Path, cases_dir: &Path, scratch: &Path) -> Result<(), String> {
    let name = path
        .file_name()
        .map_or_else(String::new, |name| name.to_string_lossy().into_owned());
    let text =
        std::fs::read_to_string(path).map_err(|error| format!("{name}: cannot read: {error}"))?;
    let case = parse_case(&text, scratch).map_err(|error| format!("{name}: {error}"))?;
    let output = Command::new(env!("CARGO_BIN_EXE_coco"))
        .args(&case.args)
        .current_dir(cases_dir)
        .env_remove("NO_COLOR")
        .output()
        .map_err(|error| format!("{name}: cannot run coco: {error}"))?;
    let stdout = String::from_utf8_lossy(&output.stdout).into_owned();
    let stderr = String::from_utf8_lossy(&output.stderr).into_owned();

    let mut problems = Vec::new();
    match output.status.code() {
        Some(code) if code == case.exit => {}
        other => problems.push(format!("exit code {other:?}, expected {}", case.exit)),
    }
    for check in &case.checks {
        if let Err(problem) = apply(check, &stdout, &stderr) {
            problems.push(problem);
        }
    }
    if problems.is_empty() {
        return Ok(());
    }
    Err(format!(
        "{name} (coco {}):\n  {}\n--- stdout ---\n{stdout}--- stderr ---\n{stderr}",
        case.args.join(" "),
        problems.join("\n  ")
    ))
}

fn apply(check: &Check, stdout: &str, stderr: &str) -> Result<(), String> {
    let stream_text = |stream: Stream| {
        if stream == Stream::Stdout {
            stdout
        } else {
            stderr
        }
    };
    match check {
        Check::Contains(stream, text) if !stream_text(*stream).contains(text.as_str()) => {
            Err(format!("{stream:?} lacks {text:?}"))
        }
        Check::Lacks(stream, text) if stream_text(*stream).contains(text.as_str()) => {
            Err(format!("{stream:?} contains {text:?}"))
        }
        Check::Empty(stream) if !stream_text(*stream).is_empty() => {
            Err(format!("{stream:?} is not empty"))
        }
        Check::JsonLength(length) => {
            let records = json_records(stdout)?;
            if records.len() == *length {
                Ok(())
            } else {
                Err(format!(
                    "the JSON array has {} elements, expected {length}",
                    records.len()
                ))
            }
        }
        Check::JsonFields(fields) => {
            for (record_idx, record) in json_records(stdout)?.iter().enumerate() {
                for field in fields {
                    if record.get(field).is_none() {
                        return Err(format!("JSON element {record_idx} has no field `{field}`"));
                    }
                }
            }
            Ok(())
        }
        _ => Ok(()),
    }
}

fn json_records(stdout: &str) -> Result<Vec<serde_json::Value>, String> {
    match serde_json::from_str::<serde_json::Value>(stdout) {
        Ok(serde_json::Value::Array(records)) => Ok(records),
        Ok(other) => Err(format!("stdout is JSON but not an array: {other}")),
        Err(error) => Err(format!("stdout is not JSON: {error}")),
    }
}
