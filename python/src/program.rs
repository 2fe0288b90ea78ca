//! `coco.check`, `coco.query` and `coco.Program`: a program checked, answered at a point, or compiled
//! once for landscapes.
//!
//! `check` returns every diagnostic of a program (it raises only when the program cannot be read).
//! `query` compiles the program for its queries (or the `queries` given) with the `evidence` given and
//! answers them exactly, as `coco query` does (`coco_eval::query::compile` then `answer`). A `Program`
//! is prepared for landscapes when it is made (`coco_eval::landscape::prepare`: `constitution/2`
//! required, the query's first argument the location) and keeps that compilation; `landscape` reuses it,
//! and compiles anew only for a call with its own `set`, `query` or `evidence`. All compilation and
//! evaluation runs with the GIL released.

use crate::diagnostics::{error, records, Diagnostic};
use crate::landscape::{self, GridRequest, MapSource};
use crate::source::{self, ProgramText};
use crate::star_map::{map_options, StarMap};
use coco_compiler::{Flags, FrontConfig};
use coco_eval::landscape::Prepared;
use coco_eval::query::QueryRequest;
use coco_grammar::{Diagnostic as CoreDiagnostic, SourceMap};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;

/// Every problem in a program (a str of program text, or a path), errors and warnings, in source order.
#[pyfunction]
#[pyo3(signature = (program, /))]
pub fn check(py: Python<'_>, program: &Bound<'_, PyAny>) -> PyResult<Vec<Diagnostic>> {
    let program = program_argument(program)?;
    let sources = coco_compiler::flag_sources(&program.name, &program.text, &Flags::default());
    let diagnostics =
        py.detach(|| coco_compiler::analyse(&sources, &FrontConfig::default()).diagnostics);
    Ok(records(&diagnostics, &sources))
}

/// The exact probability of each query instance, `{atom: probability}` in the order `coco query`
/// prints them. `queries` replaces the program's queries; `evidence` is `{atom: bool}`.
#[pyfunction]
#[pyo3(signature = (program, queries = None, evidence = None, *, samples = None, seed = None))]
pub fn query<'py>(
    py: Python<'py>,
    program: &Bound<'py, PyAny>,
    queries: Option<&Bound<'py, PyAny>>,
    evidence: Option<&Bound<'py, PyAny>>,
    samples: Option<usize>,
    seed: Option<u64>,
) -> PyResult<Bound<'py, PyDict>> {
    let program = program_argument(program)?;
    let flags = source::flags(None, queries, evidence)?;
    let sources = coco_compiler::flag_sources(&program.name, &program.text, &flags);
    let request = QueryRequest {
        samples,
        seed,
        ..QueryRequest::default()
    };
    let result = py.detach(|| {
        let (compiled, mut diagnostics) = coco_eval::query::compile(&sources, &request);
        let Some(compiled) = compiled else {
            return Err(Some(diagnostics));
        };
        if compiled.queries.is_empty() {
            return Err(None);
        }
        coco_eval::query::answer(&compiled).map_err(|diagnostic| {
            diagnostics.push(*diagnostic);
            Some(diagnostics)
        })
    });
    let answers = result.map_err(|diagnostics| match diagnostics {
        Some(diagnostics) => error(py, &diagnostics, &sources),
        None => PyValueError::new_err(format!(
            "'{}' has no `query/1` directive and no queries were given (e.g. queries='constitution(x, z)')",
            program.name
        )),
    })?;
    let dict = PyDict::new(py);
    for answer in answers {
        dict.set_item(answer.atom, answer.probability)?;
    }
    Ok(dict)
}

/// A program argument: a `coco.Program` (its text), a str of text, or a path.
fn program_argument(argument: &Bound<'_, PyAny>) -> PyResult<ProgramText> {
    if let Ok(program) = argument.cast::<Program>() {
        return Ok(program.get().program.clone());
    }
    source::program_text(argument)
}

/// A constitution compiled once for landscapes.
#[pyclass(frozen, module = "coco")]
pub struct Program {
    program: ProgramText,
    prepared: Prepared,
    warnings: Vec<Diagnostic>,
}

/// Compiles a program for landscapes, raising `CocoError` with the diagnostics when it has errors.
fn prepare(py: Python<'_>, sources: &SourceMap) -> PyResult<(Prepared, Vec<CoreDiagnostic>)> {
    let (prepared, diagnostics) = py.detach(|| coco_eval::landscape::prepare(sources));
    match prepared {
        Some(prepared) => Ok((prepared, diagnostics)),
        None => Err(error(py, &diagnostics, sources)),
    }
}

#[pymethods]
impl Program {
    /// Checks and compiles `program` (a str of program text, or a path) for landscapes of `query`
    /// (default: the file's query, else `constitution(X, z)`); raises `CocoError` on errors.
    #[new]
    #[pyo3(signature = (program, /, *, query = None))]
    fn new(py: Python<'_>, program: &Bound<'_, PyAny>, query: Option<String>) -> PyResult<Program> {
        let program = source::program_text(program)?;
        let flags = Flags {
            queries: query.into_iter().collect(),
            ..Flags::default()
        };
        let sources = coco_compiler::flag_sources(&program.name, &program.text, &flags);
        let (prepared, diagnostics) = prepare(py, &sources)?;
        Ok(Program {
            program,
            prepared,
            warnings: records(&diagnostics, &sources),
        })
    }

    /// The program's name: its path, or `<string>`.
    #[getter]
    fn name(&self) -> String {
        self.program.name.clone()
    }

    /// The program's text.
    #[getter]
    fn text(&self) -> String {
        self.program.text.clone()
    }

    /// The ground query a landscape evaluates, e.g. `constitution(x,z)`.
    #[getter]
    fn query(&self) -> String {
        self.prepared.query.clone()
    }

    /// The map relations the program reads, e.g. `["distance(X, yellow)", "over(X, red)"]`.
    #[getter]
    fn relations(&self) -> Vec<String> {
        self.prepared.keys.iter().map(ToString::to_string).collect()
    }

    /// The warnings found when the program was compiled.
    #[getter]
    fn warnings(&self) -> Vec<Diagnostic> {
        self.warnings.clone()
    }

    /// The compliance landscape P(query | x) over a grid of `map` as a float64 array of shape
    /// `(n_y, n_x)`, row 0 in the south, equal to the `.npy` of `coco eval`.
    #[pyo3(signature = (
        map, grid = None, bbox = None, samples = 25, seed = 0, set = None, evidence = None, *,
        query = None, min_sigma = coco_eval::starmap::DEFAULT_MIN_SIGMA, tile = None, force = false,
        map_config = None, sigma = None, frame = None, tag_property = None, pixel_scale = None,
        image_height = None
    ))]
    #[allow(clippy::too_many_arguments)]
    fn landscape<'py>(
        &self,
        py: Python<'py>,
        map: &Bound<'py, PyAny>,
        grid: Option<(usize, usize)>,
        bbox: Option<[f64; 4]>,
        samples: usize,
        seed: u64,
        set: Option<&Bound<'py, PyAny>>,
        evidence: Option<&Bound<'py, PyAny>>,
        query: Option<&Bound<'py, PyAny>>,
        min_sigma: f64,
        tile: Option<(usize, usize)>,
        force: bool,
        map_config: Option<PathBuf>,
        sigma: Option<std::collections::BTreeMap<String, f64>>,
        frame: Option<String>,
        tag_property: Option<String>,
        pixel_scale: Option<(f64, f64)>,
        image_height: Option<f64>,
    ) -> PyResult<Bound<'py, numpy::PyArray2<f64>>> {
        let flags = source::flags(set, query, evidence)?;
        let own;
        let no_flags =
            flags.set.is_empty() && flags.queries.is_empty() && flags.evidence.is_empty();
        let prepared = if no_flags {
            &self.prepared
        } else {
            let sources =
                coco_compiler::flag_sources(&self.program.name, &self.program.text, &flags);
            own = prepare(py, &sources)?.0;
            &own
        };
        let options = map_options(
            map_config,
            sigma,
            frame,
            tag_property,
            pixel_scale,
            image_height,
        );
        let request = GridRequest {
            grid,
            bbox,
            samples,
            seed,
            tile,
            force,
        };
        let star_map;
        let source = if let Ok(star) = map.cast::<StarMap>() {
            star_map = star.clone().unbind();
            MapSource::Star(&star_map.get().star_map)
        } else {
            let path: PathBuf = map.extract().map_err(|_| {
                PyTypeError::new_err(format!(
                    "a map is a path (GeoJSON, box CSV or .star) or a coco.StarMap, not {}",
                    source::type_name(map)
                ))
            })?;
            MapSource::File(path)
        };
        let evaluated = py
            .detach(|| landscape::evaluate(prepared, &source, &request, &options, min_sigma))
            .map_err(|failure| failure.into_py_err(py))?;
        warn_all(py, &evaluated.missing)?;
        landscape::to_array(py, evaluated.values, &evaluated.grid)
    }

    /// `coco.query` on this program's text.
    #[pyo3(signature = (queries = None, evidence = None))]
    fn answer<'py>(
        slf: &Bound<'py, Self>,
        queries: Option<&Bound<'py, PyAny>>,
        evidence: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        query(slf.py(), slf.as_any(), queries, evidence, None, None)
    }

    fn __repr__(&self) -> String {
        format!(
            "Program({:?}, query={:?})",
            self.program.name, self.prepared.query
        )
    }
}

/// Issues each message as a Python `UserWarning`.
pub fn warn_all(py: Python<'_>, messages: &[String]) -> PyResult<()> {
    if messages.is_empty() {
        return Ok(());
    }
    let warnings = py.import("warnings")?;
    for message in messages {
        warnings.call_method1("warn", (message.as_str(),))?;
    }
    Ok(())
}

impl Program {
    /// The relations the compiled query reads.
    pub fn keys(&self) -> Vec<coco_eval::starmap::RelationKey> {
        self.prepared.keys.clone()
    }

    /// The program's name and text.
    pub fn program_text(&self) -> ProgramText {
        self.program.clone()
    }
}
