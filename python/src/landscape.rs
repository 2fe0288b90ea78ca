//! Landscapes from Python: the map options, the grid, the StaR Map and the batch evaluation of
//! `coco eval`, as one function that runs without the GIL, and the `tile_rows` / `write_landscape`
//! helpers for fanning tiles out and stitching them.
//!
//! The chain is the CLI's: the map is loaded with its config layered as defaults < the GeoJSON's `coco`
//! member < `map_config` file < keyword options (`tag_property`, `frame`, `pixel_scale`, `image_height`,
//! `sigma={tag: metres}`), the grid covers the map's bounding box unless `bbox` is given, the StaR Map
//! samples `samples` copies under `seed` for exactly the relations the program reads, and the circuit is
//! evaluated over every cell. A `tile=(i, n)` evaluates only row band `i` of `n` (1-based, from the
//! south; `Grid::tile_rows`), sampled for those rows alone, which equals the same rows of the whole
//! landscape bit for bit. A saved StaR Map (a `.star` path or a `coco.StarMap`) skips the sampling.

use coco_eval::grid::{Grid, MAX_CELLS};
use coco_eval::landscape::{self, Prepared};
use coco_eval::landscape_output::{self, LandscapeMeta, Overlay};
use coco_eval::map::{self, Map, MapConfig, TagUncertainty};
use coco_eval::starmap::{self, RelationKey, SampleConfig, StarMap};
use numpy::{PyArray2, PyReadonlyArray2};
use pyo3::exceptions::{PyFileNotFoundError, PyValueError};
use pyo3::prelude::*;
use std::collections::BTreeMap;
use std::ops::Range;
use std::path::{Path, PathBuf};

/// The grid when none is given, as for `coco eval`.
pub const DEFAULT_GRID: (usize, usize) = (300, 300);

/// Cell-samples (cells x samples) above which sampling is refused without `force`, as for `coco eval`.
pub const MAX_WORK: usize = 2_000_000_000;

/// Why a landscape could not be made, sorted by the Python exception it becomes.
#[derive(Debug)]
pub enum Failure {
    /// A file that is not there: `FileNotFoundError`.
    NotFound(String),
    /// An argument out of range: `ValueError`.
    Argument(String),
    /// The map or StaR Map has errors: `coco.CocoError`.
    Input(String),
}

impl Failure {
    pub fn into_py_err(self, py: Python<'_>) -> PyErr {
        match self {
            Failure::NotFound(message) => PyFileNotFoundError::new_err(message),
            Failure::Argument(message) => PyValueError::new_err(message),
            Failure::Input(message) => crate::diagnostics::plain_error(py, message),
        }
    }
}

/// How to read a map: the keyword options of `landscape` and `StarMap.sample`.
#[derive(Clone, Debug, Default)]
pub struct MapOptions {
    pub map_config: Option<PathBuf>,
    pub tag_property: Option<String>,
    pub frame: Option<String>,
    pub pixel_scale: Option<[f64; 2]>,
    pub image_height: Option<f64>,
    pub sigma: BTreeMap<String, f64>,
}

/// The grid and sampling of one landscape or StaR Map.
#[derive(Clone, Debug)]
pub struct GridRequest {
    pub grid: Option<(usize, usize)>,
    pub bbox: Option<[f64; 4]>,
    pub samples: usize,
    pub seed: u64,
    /// 1-based tile and tile count.
    pub tile: Option<(usize, usize)>,
    pub force: bool,
}

/// A map given to `landscape`: a map file, or a StaR Map already sampled.
pub enum MapSource<'a> {
    File(PathBuf),
    Star(&'a StarMap),
}

/// The config from the file and the options, validated.
fn config_of(options: &MapOptions) -> Result<MapConfig, Failure> {
    let file_config = match &options.map_config {
        Some(path) if !path.is_file() => {
            return Err(Failure::NotFound(format!(
                "no such map config: '{}'",
                path.display()
            )))
        }
        Some(path) => MapConfig::from_file(path).map_err(|error| Failure::Input(error.message))?,
        None => MapConfig::default(),
    };
    let uncertainty = options
        .sigma
        .iter()
        .map(|(tag, sigma)| {
            let tag_uncertainty = TagUncertainty {
                sigma: Some(*sigma),
                ..TagUncertainty::default()
            };
            (tag.clone(), tag_uncertainty)
        })
        .collect();
    let flags = MapConfig {
        tag_property: options.tag_property.clone(),
        frame: options.frame.clone(),
        origin: None,
        osm_tags: None,
        depth_property: None,
        pixel_scale: options.pixel_scale,
        image_height: options.image_height,
        uncertainty,
    };
    let config = file_config.overlay(&flags);
    config
        .validate()
        .map_err(|error| Failure::Argument(error.message))?;
    Ok(config)
}

/// Loads a map file with its layered config.
pub fn load_map(path: &Path, options: &MapOptions) -> Result<(Map, MapConfig), Failure> {
    if !path.is_file() {
        return Err(Failure::NotFound(format!(
            "no such map: '{}'",
            path.display()
        )));
    }
    let config = config_of(options)?;
    map::load(path, &config).map_err(|error| Failure::Input(error.message))
}

/// Reads a `.star` file.
pub fn read_star(path: &Path) -> Result<StarMap, Failure> {
    let bytes = std::fs::read(path).map_err(|error| match error.kind() {
        std::io::ErrorKind::NotFound => {
            Failure::NotFound(format!("no such StaR Map: '{}'", path.display()))
        }
        _ => Failure::Input(format!("cannot read '{}': {error}", path.display())),
    })?;
    starmap::file::from_bytes(&bytes)
        .map_err(|reason| Failure::Input(format!("'{}': {reason}", path.display())))
}

/// Whether a path names a saved StaR Map.
pub fn is_star(path: &Path) -> bool {
    path.extension()
        .is_some_and(|extension| extension.eq_ignore_ascii_case("star"))
}

/// The grid of the request over a map, within the size limit.
pub fn grid_of(map: &Map, request: &GridRequest) -> Result<Grid, Failure> {
    let (n_x, n_y) = request.grid.unwrap_or(DEFAULT_GRID);
    let bbox = match request.bbox {
        Some(bbox) => bbox,
        None => map
            .bbox()
            .ok_or_else(|| Failure::Input("the map has no coordinates".to_string()))?,
    };
    let grid = Grid::new(bbox, n_x, n_y).map_err(|error| Failure::Argument(error.to_string()))?;
    if grid.n_cells() > MAX_CELLS && !request.force {
        return Err(Failure::Argument(format!(
            "a {n_x}x{n_y} grid has {} cells, more than the limit of {MAX_CELLS}; pass force=True, or evaluate it in tiles",
            grid.n_cells()
        )));
    }
    Ok(grid)
}

/// The rows of the request's tile (all rows without one).
fn rows_of(grid: &Grid, tile: Option<(usize, usize)>) -> Result<Range<usize>, Failure> {
    match tile {
        None => Ok(0..grid.n_y),
        Some((index, count)) => grid.tile_rows(index, count).ok_or_else(|| {
            Failure::Argument(format!(
                "tile ({index}, {count}) is not a band of a grid of {} rows: it needs 1 <= i <= n <= {}",
                grid.n_y, grid.n_y
            ))
        }),
    }
}

/// Samples the StaR Map of `keys` for the request's rows over a loaded map.
pub fn sample(
    map: &Map,
    config: &MapConfig,
    keys: &[RelationKey],
    request: &GridRequest,
) -> Result<StarMap, Failure> {
    if request.samples == 0 {
        return Err(Failure::Argument("samples must be at least 1".to_string()));
    }
    let grid = grid_of(map, request)?;
    let rows = rows_of(&grid, request.tile)?;
    let work = rows
        .len()
        .saturating_mul(grid.n_x)
        .saturating_mul(request.samples);
    if work > MAX_WORK && !request.force {
        return Err(Failure::Argument(format!(
            "{} cells x {} samples is more than the limit of {MAX_WORK} cell-samples; pass force=True to sample anyway",
            rows.len().saturating_mul(grid.n_x),
            request.samples
        )));
    }
    let sample_config = SampleConfig {
        n_samples: request.samples,
        seed: request.seed,
    };
    starmap::build_rows(map, config, &grid, rows, keys, &sample_config, &|| {})
        .map_err(|error| Failure::Input(error.message))
}

/// What a landscape evaluation gives: the values of the band it covered, that band's grid, and the
/// relations the map has no feature for.
pub struct Evaluated {
    pub values: Vec<f64>,
    pub grid: Grid,
    pub missing: Vec<String>,
}

/// The landscape of a prepared program over a map (or a band of it). Runs without the GIL.
pub fn evaluate(
    prepared: &Prepared,
    source: &MapSource<'_>,
    request: &GridRequest,
    options: &MapOptions,
    min_sigma: f64,
) -> Result<Evaluated, Failure> {
    if !(min_sigma.is_finite() && min_sigma > 0.0) {
        return Err(Failure::Argument(
            "min_sigma must be a positive number".to_string(),
        ));
    }
    let loaded;
    let (star_map, missing) = match source {
        MapSource::File(path) if is_star(path) => {
            loaded = read_star(path)?;
            (band_of_saved(&loaded, request)?, Vec::new())
        }
        MapSource::Star(star_map) => (band_of_saved(star_map, request)?, Vec::new()),
        MapSource::File(path) => {
            let (map, config) = load_map(path, options)?;
            let missing = landscape::missing_tags(prepared, &map.tags())
                .iter()
                .map(|key| format!("the map has no feature tagged `{}`, so `{key}` is 0 or infinitely far everywhere", key.tag))
                .collect();
            (sample(&map, &config, &prepared.keys, request)?, missing)
        }
    };
    let values = landscape::evaluate(prepared, &star_map, min_sigma).map_err(Failure::Input)?;
    Ok(Evaluated {
        values,
        grid: star_map.grid,
        missing,
    })
}

/// The request's band of a saved StaR Map; its grid is fixed, so a grid or bbox must agree with it.
fn band_of_saved(star_map: &StarMap, request: &GridRequest) -> Result<StarMap, Failure> {
    let grid = &star_map.grid;
    if request
        .grid
        .is_some_and(|size| size != (grid.n_x, grid.n_y))
        || request.bbox.is_some()
    {
        return Err(Failure::Argument(format!(
            "a saved StaR Map has its own {}x{} grid; grid and bbox cannot change it (sample a new one)",
            grid.n_x, grid.n_y
        )));
    }
    let rows = rows_of(grid, request.tile)?;
    star_map.row_band(rows).ok_or_else(|| {
        Failure::Input("internal error: a band outside its StaR Map, please report".to_string())
    })
}

/// `(start, end)`: the rows of tile `tile` of `tiles` (1-based, from the south) of a grid of `n_y` rows,
/// the band `Program.landscape(tile=(tile, tiles))` and `coco eval --tile I/N` evaluate.
#[pyfunction]
#[pyo3(signature = (n_y, tile, tiles))]
pub fn tile_rows(n_y: usize, tile: usize, tiles: usize) -> PyResult<(usize, usize)> {
    let grid = Grid::new([0.0, 0.0, 1.0, 1.0], 1, n_y.max(1))
        .map_err(|error| PyValueError::new_err(error.to_string()))?;
    if n_y == 0 {
        return Err(PyValueError::new_err("a grid has at least one row"));
    }
    grid.tile_rows(tile, tiles)
        .map(|rows| (rows.start, rows.end))
        .ok_or_else(|| {
            PyValueError::new_err(format!(
                "tile ({tile}, {tiles}) is not a band of a grid of {n_y} rows: it needs 1 <= tile <= tiles <= {n_y}"
            ))
        })
}

/// Writes a landscape array (shape `(n_y, n_x)`, row 0 south) over `bbox` as `.npy`, `.tif`
/// (GeoTIFF), `.csv` or `.png`, atomically, with the writers of `coco eval`.
#[pyfunction]
#[pyo3(signature = (path, values, bbox, title = String::new(), query = String::new()))]
pub fn write_landscape(
    py: Python<'_>,
    path: PathBuf,
    values: PyReadonlyArray2<'_, f64>,
    bbox: [f64; 4],
    title: String,
    query: String,
) -> PyResult<()> {
    let array = values.as_array();
    let (n_y, n_x) = array.dim();
    let grid =
        Grid::new(bbox, n_x, n_y).map_err(|error| PyValueError::new_err(error.to_string()))?;
    let flat: Vec<f64> = array.iter().copied().collect();
    let meta = LandscapeMeta { title, query };
    py.detach(|| landscape_output::write_landscape(&path, &grid, &flat, &Overlay::default(), &meta))
        .map_err(|error| PyValueError::new_err(error.to_string()))
}

/// A landscape's values as a `(n_y, n_x)` numpy array, handing the buffer over without a copy.
pub fn to_array<'py>(
    py: Python<'py>,
    values: Vec<f64>,
    grid: &Grid,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    use numpy::PyArrayMethods;
    numpy::PyArray1::from_vec(py, values).reshape([grid.n_y, grid.n_x])
}

/// `(x_min, y_min, x_max, y_max)` of a map in the metric frame its landscapes use: the default grid
/// extent of `Program.landscape`, and the `bbox` to write stitched tiles with.
#[pyfunction]
#[pyo3(signature = (
    map, *, map_config = None, sigma = None, frame = None, tag_property = None, pixel_scale = None,
    image_height = None
))]
#[allow(clippy::too_many_arguments)]
pub fn map_bbox(
    py: Python<'_>,
    map: PathBuf,
    map_config: Option<PathBuf>,
    sigma: Option<BTreeMap<String, f64>>,
    frame: Option<String>,
    tag_property: Option<String>,
    pixel_scale: Option<(f64, f64)>,
    image_height: Option<f64>,
) -> PyResult<(f64, f64, f64, f64)> {
    let options = crate::star_map::map_options(
        map_config,
        sigma,
        frame,
        tag_property,
        pixel_scale,
        image_height,
    );
    let bbox = py.detach(|| {
        let (map, _) = load_map(&map, &options)?;
        map.bbox()
            .ok_or_else(|| Failure::Input("the map has no coordinates".to_string()))
    });
    let [x_min, y_min, x_max, y_max] = bbox.map_err(|failure| failure.into_py_err(py))?;
    Ok((x_min, y_min, x_max, y_max))
}

/// `coco.Landscape(program, star_map, min_sigma=...)`: a landscape kept with its compiled program and
/// StaR Map, so that `update(input, values)` re-evaluates only what depends on the changed input
/// (`coco_eval::landscape::Landscape`). `values` is a distribution text for a perception atom
/// (`update("velocity(z)", "normal(0.5, 0.1)")`), a probability for a probabilistic fact, or a
/// `(mean, variance)` pair of `(n_y, n_x)` arrays for a map relation (`update("over(x, red)", (m, v))`).
/// `update` returns a dict: `incremental`, `recomputed_ops`, `total_ops`, `compile_seconds`,
/// `evaluate_seconds`.
#[pyclass(module = "coco")]
pub struct Landscape {
    inner: landscape::Landscape,
}

#[pymethods]
impl Landscape {
    #[new]
    #[pyo3(signature = (program, star_map, min_sigma = coco_eval::starmap::DEFAULT_MIN_SIGMA))]
    fn new(
        py: Python<'_>,
        program: &Bound<'_, crate::program::Program>,
        star_map: &Bound<'_, crate::star_map::StarMap>,
        min_sigma: f64,
    ) -> PyResult<Landscape> {
        if !(min_sigma.is_finite() && min_sigma > 0.0) {
            return Err(
                Failure::Argument("min_sigma must be a positive number".into()).into_py_err(py),
            );
        }
        let text = program.get().program_text();
        let sources = coco_grammar::SourceMap::single(&text.name, &text.text);
        let star_map = star_map.get().star_map.clone();
        py.detach(|| landscape::Landscape::new(sources, star_map, min_sigma))
            .map(|inner| Landscape { inner })
            .map_err(|message| Failure::Input(message).into_py_err(py))
    }

    /// `P(query | evidence)` per cell as an `(n_y, n_x)` array.
    #[getter]
    fn values<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        to_array(
            py,
            self.inner.values().to_vec(),
            &self.inner.star_map().grid,
        )
    }

    /// Gives `input` new values and re-evaluates what depends on it.
    fn update<'py>(
        &mut self,
        py: Python<'py>,
        input: &str,
        values: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, pyo3::types::PyDict>> {
        use pyo3::types::PyDictMethods;
        let values = if let Ok(text) = values.extract::<String>() {
            landscape::UpdateValues::Distribution(text)
        } else if let Ok(p) = values.extract::<f64>() {
            landscape::UpdateValues::Probability(p)
        } else if let Ok((mean, variance)) =
            values.extract::<(PyReadonlyArray2<'py, f64>, PyReadonlyArray2<'py, f64>)>()
        {
            let flat =
                |array: PyReadonlyArray2<'py, f64>| array.as_array().iter().copied().collect();
            landscape::UpdateValues::Layer {
                mean: flat(mean),
                variance: flat(variance),
            }
        } else {
            return Err(pyo3::exceptions::PyTypeError::new_err(
                "values is a distribution (str), a probability (float) or a (mean, variance) pair of arrays",
            ));
        };
        let inner = &mut self.inner;
        let report = py
            .detach(|| inner.update(input, values))
            .map_err(|message| Failure::Input(message).into_py_err(py))?;
        let dict = pyo3::types::PyDict::new(py);
        dict.set_item("incremental", report.incremental)?;
        dict.set_item("recomputed_ops", report.recomputed_ops)?;
        dict.set_item("total_ops", report.total_ops)?;
        dict.set_item("compile_seconds", report.compile_time.as_secs_f64())?;
        dict.set_item("evaluate_seconds", report.evaluate_time.as_secs_f64())?;
        Ok(dict)
    }
}
