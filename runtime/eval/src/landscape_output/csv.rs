//! The CSV writer: a header line `x,y,p`, then one line per cell centre in the grid's order (the southern
//! row first, west to east within a row), every number with exactly 10 decimals so that the file is the
//! same on every machine. A cell without a value (NaN) has an empty `p` field, the usual spelling of a
//! missing value that spreadsheets, pandas and numpy read as empty/NaN. Infinities are written as `inf`
//! and `-inf` (they should not occur in a probability landscape, but the writer does not hide them).

use crate::grid::Grid;
use std::io::{self, Write};

/// Decimals of every number in the file.
const DECIMALS: usize = 10;

/// Writes one `x,y,p` line per cell. The coordinates repeat along rows and columns, so they are
/// formatted once per column and once per row; only the values are formatted per cell (formatting a
/// float at fixed precision is the cost that dominates).
pub(super) fn write_csv(out: &mut dyn Write, grid: &Grid, values: &[f64]) -> io::Result<()> {
    out.write_all(b"x,y,p\n")?;
    let cell_width = grid.cell_width();
    let cell_height = grid.cell_height();
    let column_texts: Vec<String> = (0..grid.n_x)
        .map(|ix| {
            format!(
                "{:.DECIMALS$},",
                grid.x_min + (ix as f64 + 0.5) * cell_width
            )
        })
        .collect();
    let mut rows = values.chunks(grid.n_x.max(1));
    for iy in 0..grid.n_y {
        let row_text = format!(
            "{:.DECIMALS$},",
            grid.y_min + (iy as f64 + 0.5) * cell_height
        );
        let row_values = rows.next().unwrap_or(&[]);
        for (column_text, value) in column_texts.iter().zip(row_values) {
            out.write_all(column_text.as_bytes())?;
            out.write_all(row_text.as_bytes())?;
            if value.is_nan() {
                out.write_all(b"\n")?;
            } else {
                writeln!(out, "{value:.DECIMALS$}")?;
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Parses the file back: header check, then `(x, y, p)` with `None` for an empty `p`.
    fn read_csv(text: &str) -> Result<Vec<(f64, f64, Option<f64>)>, String> {
        let mut lines = text.lines();
        if lines.next() != Some("x,y,p") {
            return Err("bad header".into());
        }
        lines
            .map(|line| {
                let fields: Vec<&str> = line.split(',').collect();
                let [x, y, p] = fields.as_slice() else {
                    return Err(format!("line {line:?} does not have 3 fields"));
                };
                let number = |field: &str| field.parse::<f64>().map_err(|error| error.to_string());
                let p = if p.is_empty() { None } else { Some(number(p)?) };
                Ok((number(x)?, number(y)?, p))
            })
            .collect()
    }

    #[test]
    fn round_trips_centres_and_values() -> Result<(), Box<dyn std::error::Error>> {
        let grid = Grid::new([-10.0, 5.0, 20.0, 25.0], 3, 2)?;
        let values = [0.0, 0.125, 1.0 / 3.0, 0.5, f64::NAN, 1.0];
        let mut bytes = Vec::new();
        write_csv(&mut bytes, &grid, &values)?;
        let text = String::from_utf8(bytes)?;
        let rows = read_csv(&text)?;
        assert_eq!(rows.len(), 6);
        for (idx, (x, y, p)) in rows.iter().enumerate() {
            assert_eq!([*x, *y], grid.centre(idx));
            match p {
                None => assert!(values[idx].is_nan()),
                Some(p) => assert!((p - values[idx]).abs() <= 5e-11, "cell {idx}"),
            }
        }
        Ok(())
    }

    #[test]
    fn fixed_precision_text() -> Result<(), Box<dyn std::error::Error>> {
        let grid = Grid::new([0.0, 0.0, 2.0, 1.0], 2, 1)?;
        let mut bytes = Vec::new();
        write_csv(&mut bytes, &grid, &[1.0 / 3.0, f64::NAN])?;
        assert_eq!(
            String::from_utf8(bytes)?,
            "x,y,p\n0.5000000000,0.5000000000,0.3333333333\n1.5000000000,0.5000000000,\n"
        );
        Ok(())
    }
}
