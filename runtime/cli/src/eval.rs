//! `coco eval FILE --map MAP [--grid WxH] [--samples N] [--seed S] [--query ATOM] [--set CLAUSE]... -o OUT`:
//! the compliance landscape `P(query | x)` over a grid.
//!
//! The program is compiled once (`landscape::prepare`: `--set` clauses replace the file's clauses with
//! the same head, `constitution/2` is required), the StaR Map of exactly the relations it reads is built
//! from the map (or read from a `.star` file made by `coco starmap`), and the circuit is evaluated in batch
//! over all cells. The output format follows the extension of OUT (`.npy`, `.tif`, `.csv`, `.png`) and
//! the file is written atomically. A tag the program reads but the map lacks is a warning naming the
//! relation and the value it then has. A summary with the timings goes to stderr. `--tile I/N` evaluates
//! one row band of the grid only (`tile.rs`), for `coco merge` to stitch.

use crate::common::{parse_all_evidence, read_program, show_diagnostics, Failure};
use crate::output::{write_line, Outcome, Stream};
use crate::starmap::{build_starmap_rows, grid_for, load_map, MapArgs};
use crate::tile;
use coco_compiler::Flags;
use coco_eval::landscape::{self, Prepared};
use coco_eval::landscape_output::{self, Frame, LandscapeMeta, OutputOptions, Overlay};
use coco_eval::map::Map;
use coco_eval::starmap::file::StarExtras;
use coco_eval::starmap::{self, Relation, StarMap};
use std::path::{Path, PathBuf};
use std::time::Instant;

#[derive(Debug, clap::Args)]
pub struct EvalArgs {
    /// The constitution (`.coco`).
    #[arg(value_name = "FILE")]
    file: PathBuf,
    /// The map: `.geojson`/`.json`, a `.csv` of detected boxes, an OpenStreetMap `.osm`/`.osm.pbf`, or
    /// a `.star` StaR Map from `coco starmap`.
    #[arg(long, value_name = "MAP")]
    map: PathBuf,
    /// The query, its first argument the location (default: the file's query, else `constitution(X, z)`).
    #[arg(long, value_name = "ATOM")]
    query: Option<String>,
    /// A clause replacing the file's clauses with the same head, e.g. 'velocity(z) ~ normal(0.5, 0.1).'.
    #[arg(long = "set", value_name = "CLAUSE")]
    set_clauses: Vec<String>,
    /// Evidence `ATOM=true` or `ATOM=false`. Repeatable.
    #[arg(long = "evidence", value_name = "ATOM=BOOL")]
    evidence: Vec<String>,
    /// Floor on the sigma of distance and depth (metres), so a relation every copy agrees on stays normal.
    #[arg(long, value_name = "SIGMA", default_value_t = starmap::DEFAULT_MIN_SIGMA)]
    min_sigma: f64,
    #[command(flatten)]
    map_args: MapArgs,
    /// Evaluate only band I of N row bands of the grid (1-based, from the south) into OUT.npy, with
    /// its description in OUT.tile.json; `coco merge` stitches the tiles.
    #[arg(long, value_name = "I/N")]
    tile: Option<String>,
    #[command(flatten)]
    doubt_args: crate::doubt::DoubtEvalArgs,
    #[command(flatten)]
    budget: crate::budget::BudgetArgs,
    /// Output file: `.npy`, `.tif`, `.csv` or `.png`.
    #[arg(short, long, value_name = "OUT")]
    output: PathBuf,
    #[command(flatten)]
    picture: crate::picture::PictureArgs,
}

/// Reads and compiles a program for a landscape within the budgets, showing its diagnostics; `None`
/// when it has errors.
pub fn prepare_program(
    path: &Path,
    flags: &Flags,
    budget: &crate::budget::BudgetArgs,
) -> Result<Option<Prepared>, Failure> {
    let request = budget.request()?;
    let sources = read_program(path, flags)?;
    let label = format!("compiling {}", path.display());
    let (prepared, diagnostics) =
        crate::progress::while_running(&label, || landscape::prepare_within(&sources, &request));
    show_diagnostics(&diagnostics, &sources);
    Ok(prepared)
}

/// Warns about every relation whose tag the map does not have, saying what value it gets.
pub fn warn_missing_tags(prepared: &Prepared, map: &Map) {
    for key in landscape::missing_tags(prepared, &map.tags()) {
        let value = match key.relation {
            Relation::Over => "0 everywhere".to_string(),
            Relation::Distance => format!("infinitely far ({:e} m) everywhere", starmap::FAR),
            Relation::Depth => "0 everywhere".to_string(),
        };
        write_line(
            Stream::Stderr,
            &format!(
                "warning: the map has no feature tagged `{}`, so `{key}` is {value}",
                key.tag
            ),
        );
    }
}

pub fn run(args: &EvalArgs) -> Result<Outcome, Failure> {
    let start = Instant::now();
    if landscape_output::LandscapeFormat::from_path(&args.output).is_none() {
        return Err(Failure::usage(format!(
            "cannot tell the format of '{}': use .npy, .tif, .csv or .png",
            args.output.display()
        )));
    }
    let picture = args.picture.style()?;
    let tile = args.tile.as_deref().map(tile::parse_tile).transpose()?;
    if tile.is_some() {
        tile::check_output(&args.output)?;
        if !args.doubt_args.is_off() {
            // A calibrated cell reads its neighbours up to the kernel's radius: a band would need a halo.
            return Err(Failure::usage(
                "--tile and --doubt cannot be combined yet: a calibrated band needs the rows around it",
            ));
        }
    }
    if !(args.min_sigma.is_finite() && args.min_sigma > 0.0) {
        return Err(Failure::usage("--min-sigma must be a positive number"));
    }
    let flags = Flags {
        set: args.set_clauses.clone(),
        queries: args.query.iter().cloned().collect(),
        evidence: parse_all_evidence(&args.evidence)?,
    };
    let Some(prepared) = prepare_program(&args.file, &flags, &args.budget)? else {
        return Ok(Outcome::InputErrors);
    };
    // `--doubt`: the model is read and its FFT kernel built before the StaR Map, so that the
    // calibration's buffers count against the memory budget before anything grid-sized is allocated.
    let doubt = match args.doubt_args.is_off() {
        true => None,
        false => {
            let name = args.file.display().to_string();
            let text = crate::common::read_source(&args.file)
                .map_err(|reason| Failure::usage(format!("cannot read '{name}': {reason}")))?;
            crate::doubt::load_doubt(&args.doubt_args, &text)?
        }
    };
    let memory_budget = args.budget.limits()?.max_bytes;
    let compiled_at = Instant::now();
    let is_star = args
        .map
        .extension()
        .is_some_and(|extension| extension.eq_ignore_ascii_case("star"));
    // The full grid, and the band of it this run evaluates (all of it without --tile).
    let (star_map, overlay, frame, full_grid, rows, calibration) = if is_star {
        let (star_map, extras) = read_star(&args.map, &args.map_args)?;
        let calibration = prepare_doubt(doubt.as_ref(), &star_map.grid)?;
        let needed = landscape::estimated_bytes(&prepared, star_map.grid.n_cells())
            .saturating_add(calibration.as_ref().map_or(0, |c| c.estimated_bytes()));
        if calibration.is_some() && needed > memory_budget {
            let (needed_text, budget_text) =
                crate::budget::bytes_over_budget_text(needed, memory_budget);
            return Err(Failure::usage(format!(
                "the landscape of {} cells and its doubt calibration need about {}, more than the memory budget of {}; use a coarser grid or raise --memory-budget",
                star_map.grid.n_cells(),
                needed_text,
                budget_text
            )));
        }
        let full_grid = star_map.grid.clone();
        let rows = match tile {
            Some(tile) => tile::rows_of(tile, &full_grid)?,
            None => 0..full_grid.n_y,
        };
        let band = star_map.row_band(rows.clone()).ok_or_else(|| {
            Failure::input("internal error: a tile outside its StaR Map, please report")
        })?;
        let frame =
            Frame::from_origin(extras.origin).map_err(|error| Failure::input(error.message))?;
        (band, extras.overlay, frame, full_grid, rows, calibration)
    } else {
        let (map, config) = load_map(&args.map, &args.map_args)?;
        warn_missing_tags(&prepared, &map);
        let grid = grid_for(&map, &args.map_args)?;
        let rows = match tile {
            Some(tile) => tile::rows_of(tile, &grid)?,
            None => 0..grid.n_y,
        };
        let calibration = prepare_doubt(doubt.as_ref(), &grid)?;
        let beside = landscape::estimated_bytes(&prepared, rows.len().saturating_mul(grid.n_x))
            .saturating_add(calibration.as_ref().map_or(0, |c| c.estimated_bytes()));
        let star_map = build_starmap_rows(
            &map,
            &config,
            &grid,
            rows.clone(),
            &prepared.keys,
            &args.map_args,
            crate::starmap::Sampling {
                memory_budget,
                beside,
                beside_what: match calibration {
                    Some(_) => "and its landscape and doubt calibration",
                    None => "and its landscape",
                },
            },
        )?;
        let frame =
            Frame::from_origin(config.origin).map_err(|error| Failure::input(error.message))?;
        (
            star_map,
            Overlay::from_map(&map),
            frame,
            grid,
            rows,
            calibration,
        )
    };
    let sampled_at = Instant::now();
    let values =
        landscape::evaluate(&prepared, &star_map, args.min_sigma).map_err(Failure::input)?;
    let calibrated = match (&doubt, &calibration) {
        (Some(doubt), Some(calibration)) => {
            Some(doubt.apply(calibration, raster(&star_map, &values))?)
        }
        _ => None,
    };
    let values = match calibrated {
        Some((calibrated, message)) => {
            // The model's warnings print under --quiet too; the summary line does not.
            for line in message.lines() {
                if line.starts_with("warning:") {
                    write_line(Stream::Stderr, line);
                } else {
                    crate::output::info_line(line);
                }
            }
            calibrated
        }
        None => values,
    };
    let evaluated_at = Instant::now();
    let n_impossible = values.iter().filter(|value| value.is_nan()).count();
    if n_impossible == values.len() {
        return Err(Failure::input(
            "the evidence has probability 0 in every cell (E0403): no landscape exists, and no file was written",
        ));
    }
    if n_impossible > 0 {
        write_line(
            Stream::Stderr,
            &format!(
                "warning: the evidence has probability 0 in {n_impossible} of {} cells; they have no value (NaN)",
                values.len()
            ),
        );
    }
    let meta = LandscapeMeta {
        title: args
            .file
            .file_name()
            .map(|name| name.to_string_lossy().to_string())
            .unwrap_or_default(),
        query: format!("P({})", prepared.query),
    };
    landscape_output::write_landscape_in(
        &args.output,
        &star_map.grid,
        &values,
        &overlay,
        &meta,
        &OutputOptions { frame, picture },
    )
    .map_err(|error| Failure::usage(error.to_string()))?;
    if let Some(tile) = tile {
        let info = tile::TileInfo {
            format: tile::TILE_FORMAT.to_string(),
            tile: tile.index,
            tiles: tile.count,
            rows: [rows.start, rows.end],
            grid: full_grid,
            query: prepared.query.clone(),
            title: meta.title.clone(),
        };
        tile::write_info(&args.output, &info)?;
    }
    let (low, high) = values
        .iter()
        .filter(|value| !value.is_nan())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| {
            (lo.min(v), hi.max(v))
        });
    let seconds = |from: Instant, to: Instant| (to - from).as_secs_f64();
    crate::output::info_line(
        &format!(
            "wrote {}: P({}) over {}x{} cells, min {low:.3}, max {high:.3}; compile {:.3} s, StaR Map {:.3} s ({} samples, {} relations), circuit {:.3} s, total {:.3} s",
            args.output.display(),
            prepared.query,
            star_map.grid.n_x,
            star_map.grid.n_y,
            seconds(start, compiled_at),
            seconds(compiled_at, sampled_at),
            star_map.n_samples,
            prepared.keys.len(),
            seconds(sampled_at, evaluated_at),
            seconds(start, Instant::now()),
        ),
    );
    Ok(Outcome::Success)
}

/// `--doubt`: the calibration of `grid` (see `doubt.rs`), or `None` without a model.
fn prepare_doubt<'d>(
    doubt: Option<&'d crate::doubt::DoubtEval>,
    grid: &coco_eval::grid::Grid,
) -> Result<Option<coco_doubt::calibrate::Prepared<'d>>, Failure> {
    doubt.map(|doubt| doubt.prepare(grid)).transpose()
}

/// The landscape as the doubt model reads it.
fn raster<'v>(star_map: &StarMap, values: &'v [f64]) -> coco_doubt::calibrate::Raster<'v> {
    let grid = &star_map.grid;
    coco_doubt::calibrate::Raster {
        values,
        n_x: grid.n_x,
        n_y: grid.n_y,
        cell_width: grid.cell_width(),
        cell_height: grid.cell_height(),
    }
}

/// Reads a `.star` file; `--grid` and `--bbox` cannot change a saved StaR Map (and `--samples`,
/// `--seed` and the uncertainty flags have no effect on it).
fn read_star(path: &Path, args: &MapArgs) -> Result<(StarMap, StarExtras), Failure> {
    let bytes = std::fs::read(path)
        .map_err(|error| Failure::usage(format!("cannot read '{}': {error}", path.display())))?;
    let star_map = starmap::file::from_bytes_with(&bytes)
        .map_err(|reason| Failure::input(format!("'{}': {reason}", path.display())))?;
    if args.bbox.is_some() || args.grid.is_some() {
        return Err(Failure::usage(
            "--grid and --bbox cannot change a saved StaR Map; build a new one with `coco starmap`",
        ));
    }
    Ok(star_map)
}
