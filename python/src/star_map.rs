//! `coco.StarMap`: a StaR Map sampled from a map, saved to and loaded from `.star` files (the format of
//! `coco starmap`), and handed to `Program.landscape` to skip the sampling.
//!
//! `StarMap.sample` reads the map with the same layered config as `Program.landscape` and samples the
//! relations a program reads (or, without a program, `over` and `distance` of every tag and `depth`
//! where a feature has the depth property), with the GIL released. `layer(relation, tag)` gives a
//! relation's per-cell mean and variance as `(n_y, n_x)` arrays.
//!
//! A sampled StaR Map keeps the map and config it came from, so `resample(new_map)` can re-sample only
//! the layers of the tags whose features or uncertainty changed (`StarMap::resample_changed`: equal bit
//! for bit to sampling the new map from scratch); `resampled_tags` says which were. A StaR Map read
//! from a `.star` file does not hold its map, so it cannot be re-sampled that way.

use crate::landscape::{self, GridRequest, MapOptions};
use crate::program::warn_all;
use crate::source;
use coco_eval::atomic::write_file_atomically;
use coco_eval::map::{Map, MapConfig};
use coco_eval::starmap::{self, Relation, RelationKey};
use numpy::PyArray2;
use pyo3::exceptions::{PyKeyError, PyOSError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use std::collections::BTreeMap;
use std::path::PathBuf;

/// A layer's per-cell mean and variance as arrays.
type MeanAndVariance<'py> = (Bound<'py, PyArray2<f64>>, Bound<'py, PyArray2<f64>>);

/// A StaR Map: per-cell statistics of the map relations over sampled copies of an uncertain map.
#[pyclass(frozen, module = "coco")]
pub struct StarMap {
    pub star_map: starmap::StarMap,
    /// What it was sampled from (`None` when read from a `.star` file).
    source: Option<Source>,
    /// The tags `resample` sampled anew (empty for a StaR Map sampled or loaded whole).
    resampled_tags: Vec<String>,
}

/// The map a StaR Map was sampled from: its file, the options it was read with, and what was read.
struct Source {
    path: PathBuf,
    options: MapOptions,
    map: Map,
    config: MapConfig,
}

impl StarMap {
    pub fn loaded(star_map: starmap::StarMap) -> StarMap {
        StarMap {
            star_map,
            source: None,
            resampled_tags: Vec::new(),
        }
    }
}

/// The map options of the keyword arguments.
pub fn map_options(
    map_config: Option<PathBuf>,
    sigma: Option<BTreeMap<String, f64>>,
    frame: Option<String>,
    tag_property: Option<String>,
    pixel_scale: Option<(f64, f64)>,
    image_height: Option<f64>,
) -> MapOptions {
    MapOptions {
        map_config,
        tag_property,
        frame,
        pixel_scale: pixel_scale.map(|(x, y)| [x, y]),
        image_height,
        sigma: sigma.unwrap_or_default(),
    }
}

#[pymethods]
impl StarMap {
    /// Samples the StaR Map of `map` (GeoJSON or box CSV) over a grid; with `program`, only the
    /// relations that program reads.
    #[staticmethod]
    #[pyo3(signature = (
        map, program = None, grid = None, bbox = None, samples = 25, seed = 0, *, query = None,
        force = false, map_config = None, sigma = None, frame = None, tag_property = None,
        pixel_scale = None, image_height = None
    ))]
    #[allow(clippy::too_many_arguments)]
    fn sample(
        py: Python<'_>,
        map: PathBuf,
        program: Option<&Bound<'_, PyAny>>,
        grid: Option<(usize, usize)>,
        bbox: Option<[f64; 4]>,
        samples: usize,
        seed: u64,
        query: Option<String>,
        force: bool,
        map_config: Option<PathBuf>,
        sigma: Option<BTreeMap<String, f64>>,
        frame: Option<String>,
        tag_property: Option<String>,
        pixel_scale: Option<(f64, f64)>,
        image_height: Option<f64>,
    ) -> PyResult<StarMap> {
        let keys = match program {
            None => None,
            Some(program) => Some(program_keys(py, program, query)?),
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
            tile: None,
            force,
        };
        let result = py.detach(|| {
            let (map_read, config) = landscape::load_map(&map, &options)?;
            let source = Source {
                path: map,
                options,
                map: map_read,
                config,
            };
            let (map, config) = (&source.map, &source.config);
            let missing: Vec<String> = match &keys {
                Some(keys) => keys
                    .iter()
                    .filter(|key| !map.tags().contains(&key.tag))
                    .map(|key| format!("the map has no feature tagged `{}`, so `{key}` is 0 or infinitely far everywhere", key.tag))
                    .collect(),
                None => Vec::new(),
            };
            let keys = keys.unwrap_or_else(|| starmap::all_keys(map, config));
            let star_map = landscape::sample(map, config, &keys, &request)?;
            Ok((star_map, missing, source))
        });
        let (star_map, missing, source) =
            result.map_err(|failure: landscape::Failure| failure.into_py_err(py))?;
        warn_all(py, &missing)?;
        Ok(StarMap {
            star_map,
            source: Some(source),
            resampled_tags: Vec::new(),
        })
    }

    /// This StaR Map for an edited map (same grid, samples and seed): only the layers of the tags whose
    /// features or uncertainty changed are sampled anew, the others are kept. `map` defaults to the
    /// file it was sampled from (read again, e.g. after an edit); the map is read with the options of
    /// `sample`, except `map_config` and `sigma` when given. `resampled_tags` of the result names the
    /// tags that were re-sampled.
    #[pyo3(signature = (map = None, *, map_config = None, sigma = None))]
    fn resample(
        &self,
        py: Python<'_>,
        map: Option<PathBuf>,
        map_config: Option<PathBuf>,
        sigma: Option<BTreeMap<String, f64>>,
    ) -> PyResult<StarMap> {
        let Some(source) = &self.source else {
            return Err(PyValueError::new_err(
                "this StaR Map was read from a .star file, which does not hold its map: \
                 sample it with StarMap.sample to re-sample only what changed",
            ));
        };
        let mut options = source.options.clone();
        options.map_config = map_config.or(options.map_config);
        options.sigma = sigma.unwrap_or(options.sigma);
        let path = map.unwrap_or_else(|| source.path.clone());
        let result = py.detach(|| {
            let (map, config) = landscape::load_map(&path, &options)?;
            let resampled = self
                .star_map
                .resample_changed((&source.map, &source.config), (&map, &config))
                .map_err(|error| landscape::Failure::Input(error.message))?;
            Ok((
                resampled,
                Source {
                    path,
                    options,
                    map,
                    config,
                },
            ))
        });
        let (resampled, source) =
            result.map_err(|failure: landscape::Failure| failure.into_py_err(py))?;
        Ok(StarMap {
            star_map: resampled.star_map,
            source: Some(source),
            resampled_tags: resampled.resampled_tags,
        })
    }

    /// The tags the `resample` that made this StaR Map sampled anew (sorted).
    #[getter]
    fn resampled_tags(&self) -> Vec<String> {
        self.resampled_tags.clone()
    }

    /// Reads a `.star` file (from `StarMap.save` or `coco starmap`).
    #[staticmethod]
    fn load(py: Python<'_>, path: PathBuf) -> PyResult<StarMap> {
        let star_map = py
            .detach(|| landscape::read_star(&path))
            .map_err(|failure| failure.into_py_err(py))?;
        Ok(StarMap::loaded(star_map))
    }

    /// Writes the StaR Map to a `.star` file, atomically.
    fn save(&self, py: Python<'_>, path: PathBuf) -> PyResult<()> {
        let bytes = starmap::file::to_bytes(&self.star_map);
        py.detach(|| write_file_atomically(&path, &bytes))
            .map_err(|reason| {
                PyOSError::new_err(format!("cannot write '{}': {reason}", path.display()))
            })
    }

    /// `(n_x, n_y)`: columns and rows.
    #[getter]
    fn grid(&self) -> (usize, usize) {
        (self.star_map.grid.n_x, self.star_map.grid.n_y)
    }

    /// `(x_min, y_min, x_max, y_max)` in metres.
    #[getter]
    fn bbox(&self) -> (f64, f64, f64, f64) {
        let [x_min, y_min, x_max, y_max] = self.star_map.grid.bbox();
        (x_min, y_min, x_max, y_max)
    }

    #[getter]
    fn samples(&self) -> usize {
        self.star_map.n_samples
    }

    #[getter]
    fn seed(&self) -> u64 {
        self.star_map.seed
    }

    /// The relations it holds, e.g. `["distance(X, yellow)", "over(X, red)"]`.
    #[getter]
    fn relations(&self) -> Vec<String> {
        self.star_map
            .layers
            .iter()
            .map(|layer| layer.key.to_string())
            .collect()
    }

    /// `(mean, variance)` of `relation(X, tag)` per cell, each of shape `(n_y, n_x)`.
    fn layer<'py>(
        &self,
        py: Python<'py>,
        relation: &str,
        tag: &str,
    ) -> PyResult<MeanAndVariance<'py>> {
        let relation = [Relation::Over, Relation::Distance, Relation::Depth]
            .into_iter()
            .find(|candidate| candidate.name() == relation)
            .ok_or_else(|| {
                PyKeyError::new_err(format!(
                    "`{relation}` is not a map relation: over, distance or depth"
                ))
            })?;
        let key = RelationKey {
            relation,
            tag: tag.to_string(),
        };
        let layer = self
            .star_map
            .layer(&key)
            .ok_or_else(|| PyKeyError::new_err(format!("the StaR Map has no layer `{key}`")))?;
        let grid = &self.star_map.grid;
        Ok((
            landscape::to_array(py, layer.mean.clone(), grid)?,
            landscape::to_array(py, layer.variance.clone(), grid)?,
        ))
    }

    fn __repr__(&self) -> String {
        format!(
            "StarMap({}x{} cells, {} samples, seed {}, [{}])",
            self.star_map.grid.n_x,
            self.star_map.grid.n_y,
            self.star_map.n_samples,
            self.star_map.seed,
            self.relations().join(", ")
        )
    }
}

/// The relations a program (a `coco.Program`, text or a path) reads.
fn program_keys(
    py: Python<'_>,
    program: &Bound<'_, PyAny>,
    query: Option<String>,
) -> PyResult<Vec<RelationKey>> {
    if let Ok(program) = program.cast::<crate::program::Program>() {
        if query.is_none() {
            return Ok(program.get().keys());
        }
    }
    let text = match program.cast::<crate::program::Program>() {
        Ok(program) => program.get().program_text(),
        Err(_) => source::program_text(program)?,
    };
    let flags = coco_compiler::Flags {
        queries: query.into_iter().collect(),
        ..coco_compiler::Flags::default()
    };
    let sources = coco_compiler::flag_sources(&text.name, &text.text, &flags);
    let (prepared, diagnostics) = py.detach(|| coco_eval::landscape::prepare(&sources));
    match prepared {
        Some(prepared) => Ok(prepared.keys),
        None if diagnostics.is_empty() => Err(PyTypeError::new_err("the program has no query")),
        None => Err(crate::diagnostics::error(py, &diagnostics, &sources)),
    }
}
