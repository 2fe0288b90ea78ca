//! `coco merge TILE.npy... -o OUT.{npy,tif,csv,png}`: the tiles of `coco eval --tile I/N` stitched into
//! one landscape.
//!
//! Each tile's description (`TILE.tile.json`, see `tile.rs`) says which band of which grid it is. The
//! tiles must all be of one grid, one query and one tile count `N`, and every band `1..=N` must be there
//! exactly once with the rows `Grid::tile_rows` gives it; each array must be a little-endian float64
//! C-order `.npy` of shape `(rows, n_x)`. The bands are copied into place in row order (no arithmetic
//! touches a value, so the merged landscape is bit for bit the tiles'), and the result is written
//! atomically in the format of OUT's extension, georeferenced on the full grid.

use crate::common::Failure;
use crate::output::Outcome;
use crate::tile::{read_info, TileInfo};
use coco_eval::landscape_output::{self, LandscapeMeta, Overlay};
use std::path::{Path, PathBuf};

#[derive(Debug, clap::Args)]
pub struct MergeArgs {
    /// The tiles (`.npy` files written by `coco eval --tile I/N`), in any order.
    #[arg(value_name = "TILE", required = true)]
    tiles: Vec<PathBuf>,
    /// Output file: `.npy`, `.tif`, `.csv` or `.png`.
    #[arg(short, long, value_name = "OUT")]
    output: PathBuf,
}

pub fn run(args: &MergeArgs) -> Result<Outcome, Failure> {
    if landscape_output::LandscapeFormat::from_path(&args.output).is_none() {
        return Err(Failure::usage(format!(
            "cannot tell the format of '{}': use .npy, .tif, .csv or .png",
            args.output.display()
        )));
    }
    let mut tiles: Vec<(PathBuf, TileInfo)> = Vec::with_capacity(args.tiles.len());
    for path in &args.tiles {
        tiles.push((path.clone(), read_info(path)?));
    }
    tiles.sort_by_key(|(_, info)| info.tile);
    let Some((first_path, first)) = tiles.first().cloned() else {
        return Err(Failure::usage("no tiles to merge"));
    };
    for (path, info) in &tiles {
        if info.grid != first.grid || info.tiles != first.tiles || info.query != first.query {
            return Err(Failure::input(format!(
                "'{}' (tile {}/{}) and '{}' (tile {}/{}) are tiles of different runs (another grid, tile count or query); merge the tiles of one run",
                first_path.display(),
                first.tile,
                first.tiles,
                path.display(),
                info.tile,
                info.tiles
            )));
        }
    }
    for pair in tiles.windows(2) {
        if let [(a_path, a), (b_path, b)] = pair {
            if a.tile == b.tile {
                return Err(Failure::input(format!(
                    "'{}' and '{}' are both tile {}/{}",
                    a_path.display(),
                    b_path.display(),
                    a.tile,
                    a.tiles
                )));
            }
        }
    }
    let missing: Vec<String> = (1..=first.tiles)
        .filter(|index| !tiles.iter().any(|(_, info)| info.tile == *index))
        .map(|index| format!("{index}/{}", first.tiles))
        .collect();
    if !missing.is_empty() {
        return Err(Failure::input(format!(
            "tiles {} are missing; every band of the grid is needed",
            missing.join(", ")
        )));
    }
    let grid = &first.grid;
    let mut values = Vec::with_capacity(grid.n_cells());
    for (path, info) in &tiles {
        let expected_rows = grid.tile_rows(info.tile, info.tiles);
        if expected_rows != Some(info.rows[0]..info.rows[1]) {
            return Err(Failure::input(format!(
                "'{}': rows {}..{} are not the rows of tile {}/{} of a grid of {} rows",
                path.display(),
                info.rows[0],
                info.rows[1],
                info.tile,
                info.tiles,
                grid.n_y
            )));
        }
        let n_rows = info.rows[1].saturating_sub(info.rows[0]);
        values.extend(read_npy(path, n_rows, grid.n_x)?);
    }
    let meta = LandscapeMeta {
        title: first.title.clone(),
        query: format!("P({})", first.query),
    };
    landscape_output::write_landscape(&args.output, grid, &values, &Overlay::default(), &meta)
        .map_err(|error| Failure::usage(error.to_string()))?;
    crate::output::info_line(&format!(
        "wrote {}: {} tiles of P({}) over {}x{} cells",
        args.output.display(),
        tiles.len(),
        first.query,
        grid.n_x,
        grid.n_y
    ));
    Ok(Outcome::Success)
}

/// Reads a `.npy` file that must hold a little-endian float64 C-order array of shape `(n_y, n_x)`.
fn read_npy(path: &Path, n_y: usize, n_x: usize) -> Result<Vec<f64>, Failure> {
    let bytes = std::fs::read(path)
        .map_err(|error| Failure::usage(format!("cannot read '{}': {error}", path.display())))?;
    let not = |why: &str| Failure::input(format!("'{}': {why}", path.display()));
    let rest = bytes
        .strip_prefix(b"\x93NUMPY")
        .ok_or_else(|| not("not a .npy file"))?;
    // Version 1.0 has a u16 header length, 2.0 and 3.0 a u32 one.
    let (header_len, rest) = match rest {
        [1, _, a, b, rest @ ..] => (u16::from_le_bytes([*a, *b]) as usize, rest),
        [2 | 3, _, a, b, c, d, rest @ ..] => (u32::from_le_bytes([*a, *b, *c, *d]) as usize, rest),
        _ => return Err(not("unknown .npy version")),
    };
    let header = rest
        .get(..header_len)
        .ok_or_else(|| not("the .npy header is cut short"))?;
    let header = String::from_utf8_lossy(header);
    let compact: String = header.chars().filter(|c| !c.is_whitespace()).collect();
    if !compact.contains("'descr':'<f8'") {
        return Err(not("the array is not little-endian float64 ('<f8')"));
    }
    if !compact.contains("'fortran_order':False") {
        return Err(not("the array is in Fortran order"));
    }
    let shape = format!("'shape':({n_y},{n_x})");
    if !compact.contains(&shape) {
        return Err(not(&format!(
            "the array's shape is not ({n_y}, {n_x}), the rows and columns its description gives"
        )));
    }
    let data = rest.get(header_len..).unwrap_or_default();
    if data.len() != n_y.saturating_mul(n_x).saturating_mul(8) {
        return Err(not(&format!(
            "{} bytes of data for a ({n_y}, {n_x}) float64 array",
            data.len()
        )));
    }
    Ok(data
        .chunks_exact(8)
        .map(|chunk| {
            let mut word = [0u8; 8];
            word.copy_from_slice(chunk);
            f64::from_le_bytes(word)
        })
        .collect())
}
