//! Diagnostics for Python: the `coco.Diagnostic` record and the `coco.CocoError` exception.
//!
//! A `Diagnostic` is the JSON record of `coco check --format json` as a frozen Python object (1-based
//! line and column, the end exclusive, the name of the source it points into: the file, `--set`,
//! `--query #2`, ...), made by `coco_eval::render::json_diagnostics`, so Python and the CLI agree on
//! every position. A `CocoError` is raised when a program has errors; its message is the rendered text
//! of all diagnostics (as `coco check` prints them, without colour) and its `diagnostics` attribute the
//! list of records, errors and warnings alike.

use coco_eval::render::{json_diagnostics, render_text};
use coco_grammar::{Diagnostic as CoreDiagnostic, SourceMap};
use pyo3::exceptions::PyException;
use pyo3::prelude::*;
use pyo3::types::PyList;

pyo3::create_exception!(
    coco,
    CocoError,
    PyException,
    "A program, query or map has errors; `diagnostics` holds every problem found (a list of Diagnostic)."
);

/// One problem found in a program: where it is, what it is, and how to fix it.
#[pyclass(frozen, get_all, module = "coco")]
#[derive(Clone, Debug)]
pub struct Diagnostic {
    /// The source the problem is in: the file name, `<string>`, `--set`, `--query #2`, ...
    pub file: String,
    /// The stable code, e.g. `E0201`.
    pub code: String,
    /// `"error"` or `"warning"`.
    pub severity: String,
    pub message: String,
    /// 1-based line of the start.
    pub line: usize,
    /// 1-based column of the start, in characters.
    pub column: usize,
    pub end_line: usize,
    /// Exclusive.
    pub end_column: usize,
    pub help: Option<String>,
    pub notes: Vec<String>,
}

#[pymethods]
impl Diagnostic {
    fn __repr__(&self) -> String {
        format!(
            "Diagnostic({} {} at {}:{}:{}: {})",
            self.severity, self.code, self.file, self.line, self.column, self.message
        )
    }

    fn __str__(&self) -> String {
        format!(
            "{}:{}:{}: {}[{}]: {}",
            self.file, self.line, self.column, self.severity, self.code, self.message
        )
    }
}

/// The Python records of `diagnostics`, positioned in `sources`.
pub fn records(diagnostics: &[CoreDiagnostic], sources: &SourceMap) -> Vec<Diagnostic> {
    json_diagnostics(diagnostics, sources)
        .into_iter()
        .map(|record| Diagnostic {
            file: record.file,
            code: record.code,
            severity: record.severity.as_str().to_string(),
            message: record.message,
            line: record.line,
            column: record.column,
            end_line: record.end_line,
            end_column: record.end_column,
            help: record.help,
            notes: record.notes,
        })
        .collect()
}

/// A `CocoError` whose message is the rendered diagnostics and whose `diagnostics` are their records.
pub fn error(py: Python<'_>, diagnostics: &[CoreDiagnostic], sources: &SourceMap) -> PyErr {
    let text = render_text(diagnostics, sources, false);
    let message = if text.trim().is_empty() {
        "the program has errors".to_string()
    } else {
        text.trim_end().to_string()
    };
    let error = CocoError::new_err(message);
    let list = records(diagnostics, sources)
        .into_iter()
        .map(|record| Py::new(py, record))
        .collect::<PyResult<Vec<_>>>()
        .and_then(|records| PyList::new(py, records));
    match list {
        Ok(list) => match error.value(py).setattr("diagnostics", list) {
            Ok(()) => error,
            Err(setattr_error) => setattr_error,
        },
        Err(list_error) => list_error,
    }
}

/// A `CocoError` with a message and no source position (a map that cannot be read, an empty grid).
pub fn plain_error(py: Python<'_>, message: impl Into<String>) -> PyErr {
    let error = CocoError::new_err(message.into());
    match error.value(py).setattr("diagnostics", PyList::empty(py)) {
        Ok(()) => error,
        Err(setattr_error) => setattr_error,
    }
}
