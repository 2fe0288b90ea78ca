//! The `coco._native` extension module: CoCo's driver for Python (PyO3), re-exported by `coco/__init__.py`.
//!
//! Every entry point goes through the same calls as the `coco` command: `coco_compiler::flag_sources`
//! puts the program and each `set`, `queries` and `evidence` value into a source of its own,
//! `coco_compiler::analyse` checks them, `coco_eval::query` answers point queries, and
//! `coco_eval::landscape` with `coco_eval::starmap` evaluates landscapes, so a number from Python is the
//! number `coco query` or `coco eval` prints. Problems in the input become a `coco.CocoError` carrying the
//! diagnostics (or the usual `FileNotFoundError` / `ValueError`); nothing the caller passes can panic the
//! interpreter. Long work (compilation, StaR Map sampling, batch evaluation) runs with the GIL released,
//! so threads and Dask workers evaluate in parallel.

mod diagnostics;
mod landscape;
mod program;
mod source;
mod star_map;

use pyo3::prelude::*;

/// The extension module; `coco/__init__.py` re-exports its names.
#[pymodule]
#[pyo3(name = "_native")]
fn coco_native(module: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = module.py();
    module.add("CocoError", py.get_type::<diagnostics::CocoError>())?;
    module.add_class::<diagnostics::Diagnostic>()?;
    module.add_class::<program::Program>()?;
    module.add_class::<star_map::StarMap>()?;
    module.add_class::<landscape::Landscape>()?;
    module.add_function(wrap_pyfunction!(program::check, module)?)?;
    module.add_function(wrap_pyfunction!(program::query, module)?)?;
    module.add_function(wrap_pyfunction!(landscape::tile_rows, module)?)?;
    module.add_function(wrap_pyfunction!(landscape::write_landscape, module)?)?;
    module.add_function(wrap_pyfunction!(landscape::map_bbox, module)?)?;
    module.add("DEFAULT_MIN_SIGMA", coco_eval::starmap::DEFAULT_MIN_SIGMA)?;
    module.add("MAX_CELLS", coco_eval::grid::MAX_CELLS)?;
    Ok(())
}
