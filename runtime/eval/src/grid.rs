//! The regular grid a landscape is evaluated on: `n_x * n_y` equal cells over a rectangle in a local
//! metric frame (metres, x east, y north).
//!
//! Cell `(ix, iy)` spans `[x_min + ix * w, x_min + (ix + 1) * w] x [y_min + iy * h, y_min + (iy + 1) * h]`
//! and has its centre in the middle. Cells are stored row-major with rows along y, so the flat index is
//! `iy * n_x + ix` and row 0 is the southern row (at `y_min`); writers that need north-up images (PNG,
//! GeoTIFF) flip the rows themselves. `cell_of` is the inverse of `centre`: a point belongs to the cell whose
//! half-open span `[lo, hi)` contains it, except that the northern and eastern edges of the rectangle
//! belong to the last row and column, so every point of the closed rectangle has a cell.
//!
//! The command line gives a grid as `--grid 300x300` and `--bbox x_min,y_min,x_max,y_max`; the parsers
//! for both live here so every command reads them the same way. The size limit `MAX_CELLS` is a policy the
//! caller applies (it may be overridden with a force flag); `Grid::new` only refuses grids that cannot
//! exist.

use std::fmt;

/// Grids with more cells than this are refused unless the user forces them (the caller decides).
pub const MAX_CELLS: usize = 25_000_000;

/// A regular grid of cells over a rectangle in a local metric frame (metres, x east, y north).
/// Cell (ix, iy) has its centre at (x_min + (ix + 0.5) * cell_width, y_min + (iy + 0.5) * cell_height);
/// cells are stored row-major with rows = y: index = iy * n_x + ix (row 0 is the southern row, y_min).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Grid {
    pub x_min: f64,
    pub y_min: f64,
    pub x_max: f64,
    pub y_max: f64,
    pub n_x: usize,
    pub n_y: usize,
}

/// Why a grid cannot be built.
#[derive(Clone, Debug, PartialEq)]
pub enum GridError {
    /// `n_x` or `n_y` is zero.
    NoCells { n_x: usize, n_y: usize },
    /// `n_x * n_y` does not fit in a `usize`.
    TooManyCells { n_x: usize, n_y: usize },
    /// A bounding-box coordinate is NaN or infinite.
    NonFiniteBbox { bbox: [f64; 4] },
    /// `x_max <= x_min` or `y_max <= y_min`.
    EmptyBbox { bbox: [f64; 4] },
}

impl fmt::Display for GridError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            GridError::NoCells { n_x, n_y } => {
                write!(
                    f,
                    "a grid needs at least one cell in each direction, got {n_x}x{n_y}"
                )
            }
            GridError::TooManyCells { n_x, n_y } => {
                write!(
                    f,
                    "a {n_x}x{n_y} grid has more cells than this machine can count"
                )
            }
            GridError::NonFiniteBbox { bbox } => write!(
                f,
                "the bounding box {} has a coordinate that is not a finite number",
                format_bbox(bbox)
            ),
            GridError::EmptyBbox { bbox } => write!(
                f,
                "the bounding box {} is empty: it needs x_min < x_max and y_min < y_max",
                format_bbox(bbox)
            ),
        }
    }
}

impl std::error::Error for GridError {}

fn format_bbox(bbox: &[f64; 4]) -> String {
    // Exponent form for huge or tiny coordinates, so `1e300` is not printed as 301 digits.
    let coordinate = |value: f64| {
        if value != 0.0 && !(1e-6..1e15).contains(&value.abs()) {
            format!("{value:e}")
        } else {
            format!("{value}")
        }
    };
    let parts: Vec<String> = bbox.iter().map(|value| coordinate(*value)).collect();
    parts.join(",")
}

impl Grid {
    /// A grid of `n_x` columns and `n_y` rows over `bbox = [x_min, y_min, x_max, y_max]`.
    pub fn new(bbox: [f64; 4], n_x: usize, n_y: usize) -> Result<Grid, GridError> {
        if n_x == 0 || n_y == 0 {
            return Err(GridError::NoCells { n_x, n_y });
        }
        if n_x.checked_mul(n_y).is_none() {
            return Err(GridError::TooManyCells { n_x, n_y });
        }
        if bbox.iter().any(|coordinate| !coordinate.is_finite()) {
            return Err(GridError::NonFiniteBbox { bbox });
        }
        let [x_min, y_min, x_max, y_max] = bbox;
        if !(x_max > x_min && y_max > y_min) {
            return Err(GridError::EmptyBbox { bbox });
        }
        // Finite corners can still be so far apart that the extent overflows to infinity.
        if !((x_max - x_min).is_finite() && (y_max - y_min).is_finite()) {
            return Err(GridError::NonFiniteBbox { bbox });
        }
        Ok(Grid {
            x_min,
            y_min,
            x_max,
            y_max,
            n_x,
            n_y,
        })
    }

    /// The bounding box as `[x_min, y_min, x_max, y_max]`.
    pub fn bbox(&self) -> [f64; 4] {
        [self.x_min, self.y_min, self.x_max, self.y_max]
    }

    /// The band of rows `rows` of this grid as a grid of its own (a tile: same columns and cell height,
    /// `y_min` moved to the band's southern edge), or `None` for an empty or out-of-range band. Its
    /// extent is for the writers' georeferencing; cell values of a band come from the full grid's
    /// centres ([`crate::starmap::build_rows`]), so a tile equals the full grid's rows bit for bit.
    pub fn row_band(&self, rows: std::ops::Range<usize>) -> Option<Grid> {
        if rows.start >= rows.end || rows.end > self.n_y {
            return None;
        }
        let cell_height = self.cell_height();
        let y_max = if rows.end == self.n_y {
            self.y_max
        } else {
            self.y_min + rows.end as f64 * cell_height
        };
        Some(Grid {
            x_min: self.x_min,
            y_min: self.y_min + rows.start as f64 * cell_height,
            x_max: self.x_max,
            y_max,
            n_x: self.n_x,
            n_y: rows.end - rows.start,
        })
    }

    /// The rows of tile `tile` of `tiles` (1-based, `coco eval --tile I/N`): `N` row bands from the south,
    /// band `I` holding rows `(I - 1) * n_y / N .. I * n_y / N` (integer division, so heights differ by at
    /// most one). `None` unless `1 <= I <= N <= n_y`, so no band is empty.
    pub fn tile_rows(&self, tile: usize, tiles: usize) -> Option<std::ops::Range<usize>> {
        if tile == 0 || tile > tiles || tiles > self.n_y {
            return None;
        }
        let start = (tile - 1).checked_mul(self.n_y)? / tiles;
        let end = tile.checked_mul(self.n_y)? / tiles;
        Some(start..end)
    }

    /// The number of cells, `n_x * n_y` (saturating, for a grid built by hand with huge sizes).
    pub fn n_cells(&self) -> usize {
        self.n_x.saturating_mul(self.n_y)
    }

    /// The extent of one cell along x, in metres.
    pub fn cell_width(&self) -> f64 {
        (self.x_max - self.x_min) / self.n_x as f64
    }

    /// The extent of one cell along y, in metres.
    pub fn cell_height(&self) -> f64 {
        (self.y_max - self.y_min) / self.n_y as f64
    }

    /// The column and row of a flat cell index (`idx = iy * n_x + ix`).
    pub fn column_row(&self, idx: usize) -> (usize, usize) {
        // checked_* keeps a hand-built grid with n_x = 0 from dividing by zero.
        let ix = idx.checked_rem(self.n_x).unwrap_or(0);
        let iy = idx.checked_div(self.n_x).unwrap_or(0);
        (ix, iy)
    }

    /// The centre of cell `idx`. An index past the end gives the centre the cell would have if the grid
    /// went on northwards; callers iterate over `0..n_cells()`.
    pub fn centre(&self, idx: usize) -> [f64; 2] {
        let (ix, iy) = self.column_row(idx);
        [
            self.x_min + (ix as f64 + 0.5) * self.cell_width(),
            self.y_min + (iy as f64 + 0.5) * self.cell_height(),
        ]
    }

    /// The centres of all cells in storage order (row 0 = south first, west to east within a row).
    pub fn centres(&self) -> Vec<[f64; 2]> {
        let cell_width = self.cell_width();
        let cell_height = self.cell_height();
        let mut centres = Vec::with_capacity(self.n_cells());
        for iy in 0..self.n_y {
            let y = self.y_min + (iy as f64 + 0.5) * cell_height;
            for ix in 0..self.n_x {
                centres.push([self.x_min + (ix as f64 + 0.5) * cell_width, y]);
            }
        }
        centres
    }

    /// The cell containing `point`, or `None` outside the closed rectangle (and for NaN coordinates).
    pub fn cell_of(&self, point: [f64; 2]) -> Option<usize> {
        let [x, y] = point;
        // The negated comparisons also reject NaN.
        if !(x >= self.x_min && x <= self.x_max && y >= self.y_min && y <= self.y_max) {
            return None;
        }
        let ix = axis_cell(x, self.x_min, self.cell_width(), self.n_x)?;
        let iy = axis_cell(y, self.y_min, self.cell_height(), self.n_y)?;
        iy.checked_mul(self.n_x)?.checked_add(ix)
    }
}

/// The cell number of coordinate `value` along one axis, clamped to the last cell at the far edge.
fn axis_cell(value: f64, min: f64, cell_size: f64, n: usize) -> Option<usize> {
    let last = n.checked_sub(1)?;
    let position = ((value - min) / cell_size).floor();
    if position.is_nan() || position < 0.0 {
        return Some(0);
    }
    // `as` saturates for floats, and the clamp handles the far edge and rounding just past it.
    Some((position as usize).min(last))
}

/// Parses a grid size such as `300x300` (columns x rows; `X` and surrounding spaces are accepted).
pub fn parse_grid_size(text: &str) -> Result<(usize, usize), String> {
    let trimmed = text.trim();
    let Some((columns, rows)) = trimmed.split_once(['x', 'X']) else {
        return Err(format!(
            "expected a grid size like 300x300 (columns x rows), got `{trimmed}`"
        ));
    };
    let parse_count = |part: &str, what: &str| -> Result<usize, String> {
        let count: usize = part.trim().parse().map_err(|_| {
            format!("the {what} of the grid size `{trimmed}` is not a whole number: `{part}`")
        })?;
        if count == 0 {
            return Err(format!("the grid size `{trimmed}` has zero {what}"));
        }
        Ok(count)
    };
    Ok((parse_count(columns, "columns")?, parse_count(rows, "rows")?))
}

/// Parses a bounding box `x_min,y_min,x_max,y_max` (metres in the local frame) and checks that it is
/// finite and non-empty.
/// A point `X,Y` (two finite numbers, negative ones allowed), as flags and REPL commands write it;
/// `None` for anything else (the caller words the error for its flag or command).
pub fn parse_point(text: &str) -> Option<[f64; 2]> {
    let numbers: Vec<Option<f64>> = text
        .split(',')
        .map(|part| part.trim().parse::<f64>().ok().filter(|v| v.is_finite()))
        .collect();
    match numbers.as_slice() {
        [Some(x), Some(y)] => Some([*x, *y]),
        _ => None,
    }
}

pub fn parse_bbox(text: &str) -> Result<[f64; 4], String> {
    let trimmed = text.trim();
    let parts: Vec<&str> = trimmed.split(',').map(str::trim).collect();
    let [x_min, y_min, x_max, y_max] = parts.as_slice() else {
        return Err(format!(
            "expected a bounding box like 0,0,500,300 (x_min,y_min,x_max,y_max), got `{trimmed}` \
             with {} value(s)",
            parts.len()
        ));
    };
    let mut bbox = [0.0; 4];
    for (slot, (part, name)) in bbox.iter_mut().zip([
        (x_min, "x_min"),
        (y_min, "y_min"),
        (x_max, "x_max"),
        (y_max, "y_max"),
    ]) {
        let value: f64 = part.parse().map_err(|_| {
            format!("{name} of the bounding box `{trimmed}` is not a number: `{part}`")
        })?;
        if !value.is_finite() {
            return Err(format!(
                "{name} of the bounding box `{trimmed}` is not finite"
            ));
        }
        *slot = value;
    }
    if !(bbox[2] > bbox[0] && bbox[3] > bbox[1]) {
        return Err(format!(
            "the bounding box `{trimmed}` is empty: it needs x_min < x_max and y_min < y_max"
        ));
    }
    Ok(bbox)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grid() -> Result<Grid, GridError> {
        Grid::new([10.0, -20.0, 50.0, 10.0], 4, 3)
    }

    #[test]
    fn centres_follow_the_documented_layout() -> Result<(), GridError> {
        let grid = grid()?;
        assert_eq!(grid.n_cells(), 12);
        assert_eq!(grid.cell_width(), 10.0);
        assert_eq!(grid.cell_height(), 10.0);
        assert_eq!(grid.centre(0), [15.0, -15.0]);
        assert_eq!(grid.centre(3), [45.0, -15.0]);
        // Index 4 starts the second row from the south.
        assert_eq!(grid.centre(4), [15.0, -5.0]);
        assert_eq!(grid.centre(11), [45.0, 5.0]);
        let centres = grid.centres();
        assert_eq!(centres.len(), 12);
        for (idx, centre) in centres.iter().enumerate() {
            assert_eq!(*centre, grid.centre(idx));
        }
        Ok(())
    }

    #[test]
    fn cell_of_inverts_centre() -> Result<(), GridError> {
        let grid = Grid::new([0.3, 1.7, 97.1, 44.9], 37, 19)?;
        for (idx, centre) in grid.centres().into_iter().enumerate() {
            assert_eq!(grid.cell_of(centre), Some(idx), "cell {idx}");
        }
        Ok(())
    }

    #[test]
    fn cell_of_edges_and_outside() -> Result<(), GridError> {
        let grid = grid()?;
        assert_eq!(grid.cell_of([10.0, -20.0]), Some(0));
        assert_eq!(grid.cell_of([50.0, 10.0]), Some(11));
        assert_eq!(grid.cell_of([20.0, -20.0]), Some(1));
        assert_eq!(grid.cell_of([19.999, -10.0]), Some(4));
        assert_eq!(grid.cell_of([9.999, 0.0]), None);
        assert_eq!(grid.cell_of([50.001, 0.0]), None);
        assert_eq!(grid.cell_of([20.0, 10.001]), None);
        assert_eq!(grid.cell_of([f64::NAN, 0.0]), None);
        assert_eq!(grid.cell_of([20.0, f64::INFINITY]), None);
        Ok(())
    }

    #[test]
    fn refuses_impossible_grids() {
        let bbox = [0.0, 0.0, 1.0, 1.0];
        assert_eq!(
            Grid::new(bbox, 0, 5),
            Err(GridError::NoCells { n_x: 0, n_y: 5 })
        );
        assert_eq!(
            Grid::new(bbox, 5, 0),
            Err(GridError::NoCells { n_x: 5, n_y: 0 })
        );
        assert!(matches!(
            Grid::new(bbox, usize::MAX, 2),
            Err(GridError::TooManyCells { .. })
        ));
        assert!(matches!(
            Grid::new([0.0, f64::NAN, 1.0, 1.0], 2, 2),
            Err(GridError::NonFiniteBbox { .. })
        ));
        assert!(matches!(
            Grid::new([0.0, 0.0, f64::INFINITY, 1.0], 2, 2),
            Err(GridError::NonFiniteBbox { .. })
        ));
        assert!(matches!(
            Grid::new([1.0, 0.0, 1.0, 1.0], 2, 2),
            Err(GridError::EmptyBbox { .. })
        ));
        assert!(matches!(
            Grid::new([0.0, 2.0, 1.0, 1.0], 2, 2),
            Err(GridError::EmptyBbox { .. })
        ));
        let message = Grid::new([0.0, 2.0, 1.0, 1.0], 2, 2)
            .err()
            .map(|error| error.to_string());
        assert_eq!(
            message.as_deref(),
            Some("the bounding box 0,2,1,1 is empty: it needs x_min < x_max and y_min < y_max")
        );
    }

    #[test]
    fn parses_grid_sizes() {
        assert_eq!(parse_grid_size("300x200"), Ok((300, 200)));
        assert_eq!(parse_grid_size(" 4 X 5 "), Ok((4, 5)));
        assert!(parse_grid_size("300").is_err());
        assert!(parse_grid_size("0x10").is_err());
        assert!(parse_grid_size("10x-1").is_err());
        assert!(parse_grid_size("axb").is_err());
        assert!(parse_grid_size("3x4x5").is_err());
    }

    #[test]
    fn parses_bboxes() {
        assert_eq!(parse_bbox("0,0,500,300"), Ok([0.0, 0.0, 500.0, 300.0]));
        assert_eq!(parse_bbox(" -1.5, 2e1 ,3,40 "), Ok([-1.5, 20.0, 3.0, 40.0]));
        assert!(parse_bbox("0,0,500").is_err());
        assert!(parse_bbox("0,0,500,300,1").is_err());
        assert!(parse_bbox("0,0,abc,300").is_err());
        assert!(parse_bbox("0,0,inf,300").is_err());
        assert!(parse_bbox("0,0,NaN,300").is_err());
        assert!(parse_bbox("5,0,5,300").is_err());
    }

    #[test]
    fn grid_round_trips_through_json() -> Result<(), Box<dyn std::error::Error>> {
        let grid = grid()?;
        let text = serde_json::to_string(&grid)?;
        let back: Grid = serde_json::from_str(&text)?;
        assert_eq!(back, grid);
        Ok(())
    }
}
