//! The CSV writer: a header line `x,y,p`, then one line per cell centre in the grid's order (the southern
//! row first, west to east within a row), every number with exactly 10 decimals so that the file is the
//! same on every machine. For a lon/lat map the header is `x,y,p,lon,lat` and every line also has the
//! centre's longitude and latitude in degrees (WGS84; 1e-10 degrees is about 10 micrometres), computed
//! with the inverse of the projection the map was read with; the new columns come last so that a
//! reader of `x,y,p` by position still works. A cell without a value (NaN) has an empty `p` field, the usual spelling of a
//! missing value that spreadsheets, pandas and numpy read as empty/NaN. Infinities are written as `inf`
//! and `-inf` (they should not occur in a probability landscape, but the writer does not hide them).

use super::Frame;
use crate::grid::Grid;
use std::io::{self, Write};

/// Decimals of every number in the file.
const DECIMALS: usize = 10;

/// Writes one `x,y,p` line per cell. The coordinates repeat along rows and columns, so they are
/// formatted once per column and once per row; only the values are formatted per cell (formatting a
/// float at fixed precision is the cost that dominates).
pub(super) fn write_csv(
    out: &mut dyn Write,
    grid: &Grid,
    values: &[f64],
    frame: &Frame,
) -> io::Result<()> {
    if let Frame::LonLat(projection) = frame {
        return write_csv_lonlat(out, grid, values, projection);
    }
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

/// `x,y,p,lon,lat`: every cell's centre has its own longitude and latitude (a transverse Mercator's
/// meridians and parallels are curves on the grid), so everything is formatted per cell.
fn write_csv_lonlat(
    out: &mut dyn Write,
    grid: &Grid,
    values: &[f64],
    projection: &crate::map::projection::LocalTransverseMercator,
) -> io::Result<()> {
    out.write_all(b"x,y,p,lon,lat\n")?;
    for (cell_idx, value) in values.iter().enumerate().take(grid.n_cells()) {
        let [x, y] = grid.centre(cell_idx);
        let [lon, lat] = projection.inverse([x, y]);
        if value.is_nan() {
            writeln!(
                out,
                "{x:.DECIMALS$},{y:.DECIMALS$},,{lon:.DECIMALS$},{lat:.DECIMALS$}"
            )?;
        } else {
            writeln!(
                out,
                "{x:.DECIMALS$},{y:.DECIMALS$},{value:.DECIMALS$},{lon:.DECIMALS$},{lat:.DECIMALS$}"
            )?;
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
        write_csv(&mut bytes, &grid, &values, &Frame::LocalMetric)?;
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
        write_csv(
            &mut bytes,
            &grid,
            &[1.0 / 3.0, f64::NAN],
            &Frame::LocalMetric,
        )?;
        assert_eq!(
            String::from_utf8(bytes)?,
            "x,y,p\n0.5000000000,0.5000000000,0.3333333333\n1.5000000000,0.5000000000,\n"
        );
        Ok(())
    }

    /// A lon/lat map's CSV: the centre of the grid's middle cell is the projection's origin, and every
    /// line's lon/lat projects forward to its x, y.
    #[test]
    fn lonlat_columns_for_a_lonlat_map() -> Result<(), Box<dyn std::error::Error>> {
        use crate::map::projection::LocalTransverseMercator;
        let projection = LocalTransverseMercator::new(2.35, 48.85)?;
        let grid = Grid::new([-15.0, -10.0, 15.0, 10.0], 3, 1)?;
        let mut bytes = Vec::new();
        write_csv(
            &mut bytes,
            &grid,
            &[0.25, f64::NAN, 1.0],
            &Frame::LonLat(projection),
        )?;
        let text = String::from_utf8(bytes)?;
        let mut lines = text.lines();
        assert_eq!(lines.next(), Some("x,y,p,lon,lat"));
        let rows: Vec<Vec<&str>> = lines.map(|line| line.split(',').collect()).collect();
        assert_eq!(rows.len(), 3);
        assert_eq!(
            rows[1],
            [
                "0.0000000000",
                "0.0000000000",
                "",
                "2.3500000000",
                "48.8500000000"
            ]
        );
        for row in &rows {
            let number = |idx: usize| row[idx].parse::<f64>();
            let [x, y] = projection.forward([number(3)?, number(4)?]);
            assert!(
                (x - number(0)?).abs() < 1e-4 && (y - number(1)?).abs() < 1e-4,
                "{row:?}"
            );
        }
        assert_eq!(rows[0][2], "0.2500000000");
        Ok(())
    }
}
