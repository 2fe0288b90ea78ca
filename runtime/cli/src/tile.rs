//! `coco eval --tile I/N`: one row band of a landscape, for fanning a large grid out over processes or
//! machines, and the tile description that `coco merge` stitches the bands back with.
//!
//! The grid is cut into `N` bands of whole rows from the south (`Grid::tile_rows`: band `I` holds rows
//! `(I - 1) * n_y / N .. I * n_y / N`). A tile's StaR Map is sampled for its rows only
//! (`starmap::build_rows`): every sampled copy of the map depends on the seed and the copy index alone,
//! and every row is computed at the full grid's cell centres, so the tiles stacked equal the single run bit
//! for bit (checked by `runtime/eval/tests/tiles.rs` and `runtime/cli/tests/outputs.rs`). A tile is written
//! as `.npy` (shape `(rows, n_x)`, row 0 the band's southern row) with a description beside it,
//! `OUT.tile.json` (`coco-tile 1`: the tile number, the tile count, its rows, the full grid, the query and
//! the title), written after the array, so a description never points at a missing or half-written array.

use crate::common::Failure;
use coco_eval::atomic::write_file_atomically;
use coco_eval::grid::Grid;
use serde::{Deserialize, Serialize};
use std::ops::Range;
use std::path::{Path, PathBuf};

/// The format line of a tile description.
pub const TILE_FORMAT: &str = "coco-tile 1";

/// Tile `index` of `count`, 1-based as written on the command line.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Tile {
    pub index: usize,
    pub count: usize,
}

/// What `coco merge` needs to know about a tile besides its array.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TileInfo {
    pub format: String,
    pub tile: usize,
    pub tiles: usize,
    /// The band's rows of the full grid, `[start, end)`.
    pub rows: [usize; 2],
    /// The full grid (not the band's).
    pub grid: Grid,
    pub query: String,
    pub title: String,
}

/// Parses `I/N` with `1 <= I <= N`.
pub fn parse_tile(text: &str) -> Result<Tile, Failure> {
    let bad = || {
        Failure::usage(format!(
            "--tile `{text}` must be I/N with 1 <= I <= N, e.g. --tile 2/8"
        ))
    };
    let (index, count) = text.split_once('/').ok_or_else(bad)?;
    let index: usize = index.trim().parse().map_err(|_| bad())?;
    let count: usize = count.trim().parse().map_err(|_| bad())?;
    if index == 0 || index > count {
        return Err(bad());
    }
    Ok(Tile { index, count })
}

/// The rows of a tile of `grid`, or a usage error when the grid has fewer rows than tiles.
pub fn rows_of(tile: Tile, grid: &Grid) -> Result<Range<usize>, Failure> {
    grid.tile_rows(tile.index, tile.count).ok_or_else(|| {
        Failure::usage(format!(
            "--tile {}/{}: a grid of {} rows cannot be cut into {} bands of whole rows",
            tile.index, tile.count, grid.n_y, tile.count
        ))
    })
}

/// A tile is written as `.npy` only: it is an intermediate for `coco merge`, which writes any format.
pub fn check_output(output: &Path) -> Result<(), Failure> {
    let is_npy = output
        .extension()
        .is_some_and(|extension| extension.eq_ignore_ascii_case("npy"));
    if is_npy {
        Ok(())
    } else {
        Err(Failure::usage(format!(
            "a tile is written as .npy, not '{}'; `coco merge` writes the merged landscape in any format",
            output.display()
        )))
    }
}

/// `tiles/t3.npy` -> `tiles/t3.tile.json`.
pub fn info_path(array_path: &Path) -> PathBuf {
    array_path.with_extension("tile.json")
}

/// Writes the description of a tile whose array was written to `array_path`.
pub fn write_info(array_path: &Path, info: &TileInfo) -> Result<(), Failure> {
    let path = info_path(array_path);
    let text = serde_json::to_string_pretty(info)
        .map_err(|error| Failure::usage(format!("internal error, please report: {error}")))?;
    write_file_atomically(&path, format!("{text}\n").as_bytes())
        .map_err(|reason| Failure::usage(format!("cannot write '{}': {reason}", path.display())))
}

/// Reads the description beside a tile's array.
pub fn read_info(array_path: &Path) -> Result<TileInfo, Failure> {
    let path = info_path(array_path);
    let text = std::fs::read_to_string(&path).map_err(|error| {
        Failure::usage(format!(
            "cannot read the tile description '{}' of '{}': {error} (tiles come from `coco eval --tile I/N -o TILE.npy`)",
            path.display(),
            array_path.display()
        ))
    })?;
    let info: TileInfo = serde_json::from_str(&text)
        .map_err(|error| Failure::input(format!("'{}': {error}", path.display())))?;
    if info.format != TILE_FORMAT {
        return Err(Failure::input(format!(
            "'{}': format `{}` is not `{TILE_FORMAT}`",
            path.display(),
            info.format
        )));
    }
    Ok(info)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_tiles() {
        assert_eq!(parse_tile("2/8").ok(), Some(Tile { index: 2, count: 8 }));
        assert_eq!(
            parse_tile(" 1 / 1 ").ok(),
            Some(Tile { index: 1, count: 1 })
        );
        for bad in ["0/3", "4/3", "3", "a/b", "1/", "-1/2", ""] {
            assert!(parse_tile(bad).is_err(), "{bad} was accepted");
        }
    }

    #[test]
    fn description_sits_beside_the_array() {
        assert_eq!(
            info_path(Path::new("tiles/t3.npy")),
            PathBuf::from("tiles/t3.tile.json")
        );
    }
}
