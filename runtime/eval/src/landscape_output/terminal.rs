//! A landscape drawn in the terminal: a small heat map of coloured blocks (24-bit colour) or, without
//! colour, of characters from light to dense.
//!
//! The grid is sampled down to at most `width` columns; each character shows two grid rows in colour (the
//! upper half block `▀` takes the northern sample as its foreground and the southern one as its background)
//! and one row in plain text, where character cells are about twice as tall as wide. North is up. Without
//! colour, the ramp ` .:-=+*#%@` maps [0, 1] from empty (not compliant) to dense (compliant), `?` marks
//! cells without a value (NaN), and a legend line says so.

use super::colour_map;
use crate::grid::Grid;

/// How to draw: 24-bit colour blocks, or plain characters (`NO_COLOR`, a pipe, the tests).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TerminalStyle {
    Colour,
    Plain,
}

const RAMP: &[u8] = b" .:-=+*#%@";

/// The heat map of `values` (row-major over `grid`, row 0 south) in at most `width` columns, ending with
/// a newline; empty for an empty grid.
pub fn render_terminal(grid: &Grid, values: &[f64], width: usize, style: TerminalStyle) -> String {
    let n_columns = grid.n_x.min(width.max(1));
    if n_columns == 0 || grid.n_y == 0 || values.len() < grid.n_cells() {
        return String::new();
    }
    // A character cell is about twice as tall as wide: keep the map's aspect ratio with that in mind.
    let aspect = (grid.y_max - grid.y_min) / (grid.x_max - grid.x_min);
    let pixel_rows = match style {
        TerminalStyle::Colour => ((n_columns as f64 * aspect).round() as usize).max(2),
        TerminalStyle::Plain => ((n_columns as f64 * aspect / 2.0).round() as usize).max(1),
    };
    let sample = |pixel_column: usize, pixel_row_from_top: usize| -> f64 {
        let ix = (pixel_column * grid.n_x) / n_columns;
        let iy_from_top = (pixel_row_from_top * grid.n_y) / pixel_rows;
        let iy = grid.n_y - 1 - iy_from_top.min(grid.n_y - 1);
        values
            .get(iy * grid.n_x + ix.min(grid.n_x - 1))
            .copied()
            .unwrap_or(f64::NAN)
    };
    let mut out = String::new();
    match style {
        TerminalStyle::Colour => {
            for row in (0..pixel_rows).step_by(2) {
                for column in 0..n_columns {
                    let upper = colour_map::colour(sample(column, row));
                    let lower = if row + 1 < pixel_rows {
                        colour_map::colour(sample(column, row + 1))
                    } else {
                        upper
                    };
                    out.push_str(&format!(
                        "\x1b[38;2;{};{};{}m\x1b[48;2;{};{};{}m\u{2580}",
                        upper[0], upper[1], upper[2], lower[0], lower[1], lower[2]
                    ));
                }
                out.push_str("\x1b[0m\n");
            }
        }
        TerminalStyle::Plain => {
            for row in 0..pixel_rows {
                for column in 0..n_columns {
                    out.push(ramp_char(sample(column, row)));
                }
                out.push('\n');
            }
            out.push_str("(0 ` .:-=+*#%@` 1, `?` no value; north up)\n");
        }
    }
    out
}

fn ramp_char(value: f64) -> char {
    if value.is_nan() {
        return '?';
    }
    let last = RAMP.len() - 1;
    let idx = (value.clamp(0.0, 1.0) * last as f64).round() as usize;
    RAMP.get(idx.min(last)).map_or('?', |&byte| byte as char)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plain_maps_values_to_the_ramp_north_up() -> Result<(), crate::grid::GridError> {
        // 2 x 2 cells over a square: the southern row is 0, the northern row 1.
        let grid = Grid::new([0.0, 0.0, 2.0, 2.0], 2, 2)?;
        let text = render_terminal(&grid, &[0.0, 0.0, 1.0, 1.0], 2, TerminalStyle::Plain);
        let first = text.lines().next().unwrap_or("");
        assert_eq!(first, "@@");
        let nan = render_terminal(&grid, &[f64::NAN; 4], 2, TerminalStyle::Plain);
        assert!(nan.starts_with("??"), "{nan}");
        Ok(())
    }

    #[test]
    fn colour_uses_half_blocks_and_resets() -> Result<(), crate::grid::GridError> {
        let grid = Grid::new([0.0, 0.0, 4.0, 4.0], 4, 4)?;
        let text = render_terminal(&grid, &[0.5; 16], 4, TerminalStyle::Colour);
        assert_eq!(text.lines().count(), 2);
        assert!(text.contains('\u{2580}') && text.ends_with("\x1b[0m\n"));
        Ok(())
    }
}
