//! The NumPy `.npy` writer (format version 1.0): the 6-byte magic `\x93NUMPY`, the version bytes 1 and 0,
//! a little-endian u16 header length, an ASCII Python dict literal describing the array, padded with
//! spaces and ended by a newline so that the data starts at a multiple of 64 bytes, then the raw data.
//!
//! The array is little-endian float64 (`'<f8'`) in C order with shape `(n_y, n_x)`, rows in the grid's
//! order (row 0 = south, `y_min`), so `numpy.load(path)[iy, ix]` is the value of cell `(ix, iy)` and
//! `numpy.flipud` gives a north-up image. NaN marks cells without a value.

use crate::grid::Grid;
use std::io::{self, Write};

/// Data starts at a multiple of this many bytes (NumPy's own writer aligns to 64 since 1.14).
const ALIGNMENT: usize = 64;

/// The complete header: magic, version, length and the padded dict.
pub(super) fn npy_header(n_y: usize, n_x: usize) -> Vec<u8> {
    let dict = format!("{{'descr': '<f8', 'fortran_order': False, 'shape': ({n_y}, {n_x}), }}");
    // 6 magic + 2 version + 2 length bytes precede the dict; the dict ends with '\n'.
    let unpadded = 10 + dict.len() + 1;
    let padding = (ALIGNMENT - unpadded % ALIGNMENT) % ALIGNMENT;
    let header_len = dict.len() + padding + 1;
    let mut header = Vec::with_capacity(10 + header_len);
    header.extend_from_slice(b"\x93NUMPY");
    header.extend_from_slice(&[1, 0]);
    // Two usize numbers of at most 20 digits keep the dict far below u16::MAX bytes.
    header.extend_from_slice(&(header_len as u16).to_le_bytes());
    header.extend_from_slice(dict.as_bytes());
    header.resize(header.len() + padding, b' ');
    header.push(b'\n');
    header
}

/// Writes the grid's values as a `(n_y, n_x)` float64 array.
pub(super) fn write_npy(out: &mut dyn Write, grid: &Grid, values: &[f64]) -> io::Result<()> {
    out.write_all(&npy_header(grid.n_y, grid.n_x))?;
    for value in values {
        out.write_all(&value.to_le_bytes())?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A reader for exactly the subset the writer produces, independent of the writer's code: it parses
    /// the dict's text rather than rebuilding the expected header.
    fn read_header(bytes: &[u8]) -> Result<((usize, usize), usize), String> {
        let magic = bytes.get(0..6).ok_or("short file")?;
        if magic != b"\x93NUMPY" {
            return Err("bad magic".into());
        }
        if bytes.get(6..8) != Some(&[1, 0]) {
            return Err("not version 1.0".into());
        }
        let length_bytes = bytes.get(8..10).ok_or("no header length")?;
        let header_len = u16::from_le_bytes([length_bytes[0], length_bytes[1]]) as usize;
        let data_start = 10 + header_len;
        if data_start.next_multiple_of(64) != data_start {
            return Err(format!("data starts at {data_start}, not 64-aligned"));
        }
        let dict = std::str::from_utf8(bytes.get(10..data_start).ok_or("short header")?)
            .map_err(|error| error.to_string())?;
        if !dict.ends_with('\n') || !dict.contains("'descr': '<f8'") {
            return Err(format!("unexpected dict {dict:?}"));
        }
        if !dict.contains("'fortran_order': False") {
            return Err("not C order".into());
        }
        let shape_start = dict.find("'shape': (").ok_or("no shape")? + "'shape': (".len();
        let shape_end = shape_start + dict[shape_start..].find(')').ok_or("no shape end")?;
        let dims: Vec<usize> = dict[shape_start..shape_end]
            .split(',')
            .map(str::trim)
            .filter(|part| !part.is_empty())
            .map(|part| part.parse::<usize>().map_err(|error| error.to_string()))
            .collect::<Result<_, _>>()?;
        let [n_y, n_x] = dims.as_slice() else {
            return Err(format!("shape {dims:?} is not 2-d"));
        };
        Ok(((*n_y, *n_x), data_start))
    }

    fn read_npy(bytes: &[u8]) -> Result<((usize, usize), Vec<f64>), String> {
        let ((n_y, n_x), data_start) = read_header(bytes)?;
        let data = &bytes[data_start..];
        if data.len() != n_y * n_x * 8 {
            return Err(format!(
                "{} data bytes for shape ({n_y}, {n_x})",
                data.len()
            ));
        }
        let values = data
            .chunks_exact(8)
            .map(|chunk| {
                let mut word = [0u8; 8];
                word.copy_from_slice(chunk);
                f64::from_le_bytes(word)
            })
            .collect();
        Ok(((n_y, n_x), values))
    }

    #[test]
    fn header_is_aligned_for_many_shapes() -> Result<(), String> {
        for (n_y, n_x) in [
            (1, 1),
            (2, 3),
            (300, 300),
            (12345, 678901),
            (usize::MAX, usize::MAX),
        ] {
            let header = npy_header(n_y, n_x);
            assert_eq!(header.len() % 64, 0, "shape ({n_y}, {n_x})");
            assert_eq!(read_header(&header)?, ((n_y, n_x), header.len()));
        }
        Ok(())
    }

    #[test]
    fn round_trips_values_and_shape() -> Result<(), Box<dyn std::error::Error>> {
        let grid = Grid::new([0.0, 0.0, 4.0, 3.0], 4, 3)?;
        let values: Vec<f64> = (0..12).map(|idx| idx as f64 / 11.0).collect();
        let mut bytes = Vec::new();
        write_npy(&mut bytes, &grid, &values)?;
        let (shape, read) = read_npy(&bytes)?;
        assert_eq!(shape, (3, 4));
        assert_eq!(read, values);
        Ok(())
    }

    #[test]
    fn nan_survives() -> Result<(), Box<dyn std::error::Error>> {
        let grid = Grid::new([0.0, 0.0, 2.0, 1.0], 2, 1)?;
        let mut bytes = Vec::new();
        write_npy(&mut bytes, &grid, &[f64::NAN, 0.25])?;
        let (_, read) = read_npy(&bytes)?;
        assert!(read[0].is_nan());
        assert_eq!(read[1], 0.25);
        Ok(())
    }
}
