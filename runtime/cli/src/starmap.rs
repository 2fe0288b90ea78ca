//! `coco starmap MAP [--program FILE] [--grid WxH] [--samples N] [--seed S] -o OUT.star`, and the map and
//! grid options that `coco eval` shares with it.
//!
//! The map is read with its config layered as defaults < the GeoJSON's embedded `coco` member <
//! `--map-config FILE` < flags (`--tag-property`, `--frame`, `--pixel-scale`, `--image-height`,
//! `--sigma TAG=S`). The grid covers the map's bounding box unless `--bbox` says otherwise; grids above
//! `grid::MAX_CELLS` cells, or StaR Maps above `MAX_WORK` cell-samples, are refused unless `--force`.
//! With `--program`, only the relations the program reads are computed; without, `over` and `distance` of
//! every tag of the map (and `depth` of the tags that have the depth property). The StaR Map is written
//! atomically, so a failed run leaves no half-written `.star` file. A progress bar appears on stderr for
//! long work when stderr is a terminal (`progress.rs`); `--quiet` hides it and the summary line.

use crate::common::Failure;
use crate::output::Outcome;
use coco_eval::atomic::write_file_atomically;
use coco_eval::grid::{parse_bbox, parse_grid_size, Grid, MAX_CELLS};
use coco_eval::map::{self, Map, MapConfig, TagUncertainty};
use coco_eval::starmap::{self, RelationKey, SampleConfig, StarMap};
use std::path::{Path, PathBuf};

/// The grid when `--grid` is not given.
pub const DEFAULT_GRID: &str = "300x300";

/// Cell-samples (cells x samples) above which a StaR Map is refused without `--force`.
pub const MAX_WORK: usize = 2_000_000_000;

/// Cell-samples-relations from which a progress bar is shown.
const PROGRESS_WORK: usize = 20_000_000;

#[derive(Debug, clap::Args)]
pub struct MapArgs {
    /// Map config (TOML or JSON): tag property, frame, projection origin, OpenStreetMap tag rules
    /// (`osm_tags`), pixel scale, per-tag uncertainty.
    #[arg(long, value_name = "FILE")]
    pub map_config: Option<PathBuf>,
    /// The feature property holding the tag (default `tag`; `color` for a box CSV).
    #[arg(long, value_name = "NAME")]
    pub tag_property: Option<String>,
    /// Coordinate frame of a GeoJSON map: `metric` (local metres) or `lonlat` (WGS84, projected locally).
    #[arg(long, value_name = "FRAME", value_parser = ["metric", "lonlat"])]
    pub frame: Option<String>,
    /// Metres per pixel of a box CSV, `SX,SY` (or one number for both).
    #[arg(long, value_name = "SX,SY")]
    pub pixel_scale: Option<String>,
    /// Image height in pixels of a box CSV (image y grows downwards).
    #[arg(long, value_name = "PX")]
    pub image_height: Option<f64>,
    /// Isotropic positional uncertainty of a tag: `TAG=SIGMA` in metres (`*=SIGMA` for all). Repeatable.
    #[arg(long = "sigma", value_name = "TAG=SIGMA")]
    pub sigmas: Vec<String>,
    /// Grid size, columns x rows [default: 300x300].
    #[arg(long, value_name = "WxH")]
    pub grid: Option<String>,
    /// Grid extent `x_min,y_min,x_max,y_max` in metres (default: the map's bounding box); negative
    /// coordinates are fine (`--bbox -1,-1,4,4`).
    #[arg(long, value_name = "X0,Y0,X1,Y1", allow_hyphen_values = true)]
    pub bbox: Option<String>,
    /// Number of sampled map copies.
    #[arg(long, value_name = "N", default_value_t = 25)]
    pub samples: usize,
    /// Seed of the map sampling.
    #[arg(long, value_name = "S", default_value_t = 0)]
    pub seed: u64,
    /// Allow grids and StaR Maps beyond the size limits.
    #[arg(long)]
    pub force: bool,
}

#[derive(Debug, clap::Args)]
pub struct StarmapArgs {
    /// The map: `.geojson`/`.json`, a `.csv` of detected boxes, or an OpenStreetMap `.osm`/`.osm.pbf`.
    #[arg(value_name = "MAP")]
    map: PathBuf,
    /// Compute only the relations this program reads.
    #[arg(long, value_name = "FILE")]
    program: Option<PathBuf>,
    /// With --program: the query whose relations are computed (as for `coco eval`).
    #[arg(long, value_name = "ATOM")]
    query: Option<String>,
    #[command(flatten)]
    budget: crate::budget::BudgetArgs,
    #[command(flatten)]
    map_args: MapArgs,
    /// Output StaR Map file.
    #[arg(short, long, value_name = "OUT.star")]
    output: PathBuf,
}

/// The config from `--map-config` and the flags.
pub fn flag_config_of(args: &MapArgs) -> Result<MapConfig, Failure> {
    let file_config = match &args.map_config {
        Some(path) if !path.is_file() => {
            return Err(Failure::usage(format!(
                "cannot read map config '{}': no such file",
                path.display()
            )))
        }
        Some(path) => MapConfig::from_file(path).map_err(|e| Failure::input(e.message))?,
        None => MapConfig::default(),
    };
    let pixel_scale = match &args.pixel_scale {
        None => None,
        Some(text) => {
            let numbers: Vec<f64> = text
                .split(',')
                .map(|n| n.trim().parse::<f64>())
                .collect::<Result<_, _>>()
                .map_err(|_| Failure::usage(format!("--pixel-scale `{text}` is not SX,SY")))?;
            match numbers.as_slice() {
                [s] => Some([*s, *s]),
                [sx, sy] => Some([*sx, *sy]),
                _ => {
                    return Err(Failure::usage(format!(
                        "--pixel-scale `{text}` is not SX,SY"
                    )))
                }
            }
        }
    };
    let mut uncertainty = std::collections::BTreeMap::new();
    for text in &args.sigmas {
        let parsed = text
            .split_once('=')
            .and_then(|(tag, sigma)| Some((tag.trim(), sigma.trim().parse::<f64>().ok()?)));
        let Some((tag, sigma)) = parsed.filter(|(tag, _)| !tag.is_empty()) else {
            return Err(Failure::usage(format!(
                "--sigma `{text}` must be TAG=SIGMA, e.g. yellow=0.05"
            )));
        };
        uncertainty.insert(
            tag.to_string(),
            TagUncertainty {
                sigma: Some(sigma),
                ..TagUncertainty::default()
            },
        );
    }
    let flags = MapConfig {
        tag_property: args.tag_property.clone(),
        frame: args.frame.clone(),
        origin: None,
        osm_tags: None,
        depth_property: None,
        pixel_scale,
        image_height: args.image_height,
        uncertainty,
    };
    let config = file_config.overlay(&flags);
    config.validate().map_err(|e| Failure::usage(e.message))?;
    Ok(config)
}

/// Reads the map with its layered config.
pub fn load_map(path: &Path, args: &MapArgs) -> Result<(Map, MapConfig), Failure> {
    if !path.is_file() {
        return Err(Failure::usage(format!(
            "cannot read map '{}': no such file",
            path.display()
        )));
    }
    if let Some(error) = map::unknown_format(path) {
        return Err(Failure::usage(error.message));
    }
    let config = flag_config_of(args)?;
    map::load(path, &config).map_err(|error| Failure::input(error.message))
}

/// The grid of `--grid` and `--bbox` (default: the map's bounding box), within the size limit.
pub fn grid_for(map: &Map, args: &MapArgs) -> Result<Grid, Failure> {
    let size = args.grid.as_deref().unwrap_or(DEFAULT_GRID);
    let (n_x, n_y) = parse_grid_size(size).map_err(Failure::usage)?;
    let bbox = match &args.bbox {
        Some(text) => parse_bbox(text).map_err(Failure::usage)?,
        None => map
            .bbox()
            .ok_or_else(|| Failure::input("the map has no coordinates"))?,
    };
    // The grid's size comes from `--grid`, and an unusable extent is mended with `--bbox`: a usage error.
    let grid = Grid::new(bbox, n_x, n_y).map_err(|error| {
        Failure::usage(format!(
            "{error} (give the grid extent with --bbox x_min,y_min,x_max,y_max)"
        ))
    })?;
    if grid.n_cells() > MAX_CELLS && !args.force {
        return Err(Failure::usage(format!(
            "a {n_x}x{n_y} grid has {} cells, more than the limit of {MAX_CELLS}; pass --force to evaluate it anyway",
            grid.n_cells()
        )));
    }
    Ok(grid)
}

/// How a StaR Map may be sampled: the bytes it may take, with those its caller will allocate beside it
/// (a landscape's columns and values; the progress bar follows `--quiet`).
#[derive(Clone, Copy, Debug)]
pub struct Sampling {
    pub memory_budget: usize,
    /// Bytes allocated beside the StaR Map while it is held (0 for `coco starmap`).
    pub beside: usize,
    /// What those bytes are, for the message: "and its landscape" (unused when `beside` is 0).
    pub beside_what: &'static str,
}

/// Builds the StaR Map of `keys`, with a progress bar on long work.
pub fn build_starmap(
    map: &Map,
    config: &MapConfig,
    grid: &Grid,
    keys: &[RelationKey],
    args: &MapArgs,
    sampling: Sampling,
) -> Result<StarMap, Failure> {
    build_starmap_rows(map, config, grid, 0..grid.n_y, keys, args, sampling)
}

/// [`build_starmap`] for the rows `rows` of the grid only (a tile of `coco eval --tile`).
pub fn build_starmap_rows(
    map: &Map,
    config: &MapConfig,
    grid: &Grid,
    rows: std::ops::Range<usize>,
    keys: &[RelationKey],
    args: &MapArgs,
    sampling: Sampling,
) -> Result<StarMap, Failure> {
    let Sampling {
        memory_budget,
        beside,
        beside_what,
    } = sampling;
    if args.samples == 0 {
        return Err(Failure::usage("--samples must be at least 1"));
    }
    // The bytes are estimated before anything is allocated, so a StaR Map too large for the machine is
    // a usage error naming its size, not an out-of-memory kill (`--force` does not lift it).
    let n_band_cells = rows.len().saturating_mul(grid.n_x);
    let needed =
        starmap::estimated_bytes(map, keys, n_band_cells, args.samples).saturating_add(beside);
    if needed > memory_budget {
        let what = if beside > 0 {
            format!("{beside_what} need")
        } else {
            "needs".to_string()
        };
        let (needed_text, budget_text) =
            crate::budget::bytes_over_budget_text(needed, memory_budget);
        return Err(Failure::usage(format!(
            "a StaR Map of {n_band_cells} cells x {} samples x {} relations {what} about {}, more than the memory budget of {}; use fewer --samples or a coarser --grid, or raise --memory-budget",
            args.samples,
            keys.len(),
            needed_text,
            budget_text
        )));
    }
    let work = rows
        .len()
        .saturating_mul(grid.n_x)
        .saturating_mul(args.samples);
    if work > MAX_WORK && !args.force {
        return Err(Failure::usage(format!(
            "{} cells x {} samples is more than the limit of {MAX_WORK} cell-samples; pass --force to sample anyway",
            rows.len().saturating_mul(grid.n_x),
            args.samples
        )));
    }
    let sample_config = SampleConfig {
        n_samples: args.samples,
        seed: args.seed,
    };
    let long = work.saturating_mul(keys.len().max(1)) >= PROGRESS_WORK;
    let bar = crate::progress::bar(rows.len() as u64, "sampling the StaR Map", "rows", !long);
    let result = starmap::build_rows(map, config, grid, rows, keys, &sample_config, &|| {
        bar.inc(1)
    });
    bar.finish_and_clear();
    result.map_err(|error| Failure::input(error.message))
}

pub fn run(args: &StarmapArgs) -> Result<Outcome, Failure> {
    let (map, config) = load_map(&args.map, &args.map_args)?;
    let keys = match &args.program {
        Some(program) => {
            let flags = coco_compiler::Flags {
                queries: args.query.iter().cloned().collect(),
                ..coco_compiler::Flags::default()
            };
            let Some(prepared) = crate::eval::prepare_program(program, &flags, &args.budget)?
            else {
                return Ok(Outcome::InputErrors);
            };
            crate::eval::warn_missing_tags(&prepared, &map);
            prepared.keys
        }
        None => starmap::all_keys(&map, &config),
    };
    let grid = grid_for(&map, &args.map_args)?;
    let memory_budget = args.budget.limits()?.max_bytes;
    let star_map = build_starmap(
        &map,
        &config,
        &grid,
        &keys,
        &args.map_args,
        Sampling {
            memory_budget,
            beside: 0,
            beside_what: "",
        },
    )?;
    // The outlines and the frame go into the file, so a landscape evaluated from it draws the map and
    // places its GeoTIFF as one evaluated from the map itself.
    let extras = starmap::file::StarExtras {
        overlay: coco_eval::landscape_output::Overlay::from_map(&map),
        origin: config.origin,
    };
    let bytes = starmap::file::to_bytes_with(&star_map, &extras);
    write_file_atomically(&args.output, &bytes).map_err(|reason| {
        Failure::usage(format!(
            "cannot write '{}': {reason}",
            args.output.display()
        ))
    })?;
    let names: Vec<String> = keys.iter().map(ToString::to_string).collect();
    crate::output::info_line(&format!(
        "wrote {}: {}x{} cells, {} samples, {}",
        args.output.display(),
        grid.n_x,
        grid.n_y,
        star_map.n_samples,
        names.join(", ")
    ));
    Ok(Outcome::Success)
}
