//! Turning Python arguments into the driver's inputs: a program given as text or as a path, and the
//! `set`, `queries` and `evidence` values that become sources of their own (`coco_compiler::Flags`).
//!
//! A program argument is a path when it is an `os.PathLike` (`pathlib.Path`), or a `str` without a
//! newline that names an existing file or ends in `.coco` / `.pl` (then a missing file is a
//! `FileNotFoundError`, not a program of one odd clause); any other `str` is the program's text, named
//! `<string>` in diagnostics. `set` and `queries` take one string or a list of them; `evidence` takes a
//! mapping `{atom: bool}` (kept in its order) or a list of `(atom, bool)` pairs. Files are read as UTF-8;
//! a directory, a missing file or bytes that are not UTF-8 are the matching Python exceptions.

use coco_compiler::Flags;
use pyo3::exceptions::{PyFileNotFoundError, PyIsADirectoryError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};
use std::path::{Path, PathBuf};

/// The name diagnostics give a program passed as text.
pub const TEXT_NAME: &str = "<string>";

/// A program's name (its path, or `<string>`) and text.
#[derive(Clone, Debug)]
pub struct ProgramText {
    pub name: String,
    pub text: String,
}

/// Reads a program argument (text or path).
pub fn program_text(argument: &Bound<'_, PyAny>) -> PyResult<ProgramText> {
    if let Ok(string) = argument.cast::<PyString>() {
        let text = string.to_cow()?.into_owned();
        let trimmed = text.trim();
        let looks_like_path = !trimmed.contains('\n')
            && (Path::new(trimmed).is_file()
                || [".coco", ".pl"]
                    .iter()
                    .any(|extension| trimmed.ends_with(extension)));
        if looks_like_path {
            return read_program(Path::new(trimmed));
        }
        return Ok(ProgramText {
            name: TEXT_NAME.to_string(),
            text,
        });
    }
    match argument.extract::<PathBuf>() {
        Ok(path) => read_program(&path),
        Err(_) => Err(PyTypeError::new_err(format!(
            "a program is a str (its text or a path) or an os.PathLike, not {}",
            type_name(argument)
        ))),
    }
}

/// Reads a file as UTF-8 text, raising the Python exception that fits when it cannot be read.
pub fn read_text(path: &Path) -> PyResult<String> {
    if path.is_dir() {
        return Err(PyIsADirectoryError::new_err(format!(
            "'{}' is a directory",
            path.display()
        )));
    }
    let bytes = std::fs::read(path).map_err(|error| match error.kind() {
        std::io::ErrorKind::NotFound => {
            PyFileNotFoundError::new_err(format!("no such file: '{}'", path.display()))
        }
        _ => PyErr::from(error),
    })?;
    String::from_utf8(bytes).map_err(|error| {
        let valid = error
            .as_bytes()
            .get(..error.utf8_error().valid_up_to())
            .unwrap_or_default();
        let line = valid.iter().filter(|&&byte| byte == b'\n').count() + 1;
        PyValueError::new_err(format!(
            "'{}' is not UTF-8 text (invalid byte on line {line})",
            path.display()
        ))
    })
}

fn read_program(path: &Path) -> PyResult<ProgramText> {
    Ok(ProgramText {
        name: path.display().to_string(),
        text: read_text(path)?,
    })
}

/// `None`, one string, or a sequence of strings, as a list.
pub fn strings(argument: Option<&Bound<'_, PyAny>>, what: &str) -> PyResult<Vec<String>> {
    let Some(argument) = argument.filter(|argument| !argument.is_none()) else {
        return Ok(Vec::new());
    };
    if let Ok(string) = argument.cast::<PyString>() {
        return Ok(vec![string.to_cow()?.into_owned()]);
    }
    argument.extract::<Vec<String>>().map_err(|_| {
        PyTypeError::new_err(format!(
            "{what} is a str or a list of str, not {}",
            type_name(argument)
        ))
    })
}

/// `None`, `{atom: bool}` or `[(atom, bool), ...]`, as evidence pairs in the caller's order.
pub fn evidence(argument: Option<&Bound<'_, PyAny>>) -> PyResult<Vec<(String, bool)>> {
    let Some(argument) = argument.filter(|argument| !argument.is_none()) else {
        return Ok(Vec::new());
    };
    let bad = || {
        PyTypeError::new_err(format!(
            "evidence is a dict {{atom: bool}} or a list of (atom, bool) pairs, not {}",
            type_name(argument)
        ))
    };
    if let Ok(dict) = argument.cast::<PyDict>() {
        return dict
            .iter()
            .map(|(atom, value)| Ok((atom.extract::<String>()?, value.extract::<bool>()?)))
            .collect::<PyResult<Vec<_>>>()
            .map_err(|_| bad());
    }
    argument.extract::<Vec<(String, bool)>>().map_err(|_| bad())
}

/// The flags of one call.
pub fn flags(
    set: Option<&Bound<'_, PyAny>>,
    queries: Option<&Bound<'_, PyAny>>,
    evidence_argument: Option<&Bound<'_, PyAny>>,
) -> PyResult<Flags> {
    Ok(Flags {
        set: strings(set, "set")?,
        queries: strings(queries, "queries")?,
        evidence: evidence(evidence_argument)?,
    })
}

/// The Python type name of a value, for messages.
pub fn type_name(value: &Bound<'_, PyAny>) -> String {
    value
        .get_type()
        .name()
        .map(|name| name.to_string())
        .unwrap_or_else(|_| "this value".to_string())
}
