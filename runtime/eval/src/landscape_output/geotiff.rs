//! The GeoTIFF writer: a classic little-endian TIFF (one image, uncompressed float64 samples, one strip
//! per image row) with the three GeoTIFF tags that place it in the grid's local metric frame.
//!
//! Layout: the 8-byte header (`II`, 42, offset 8), the single IFD (entries sorted by tag, as TIFF
//! requires), the values too large for an entry's 4-byte field (each at an even offset), then the rows,
//! 8-byte aligned. Image row 0 is the NORTHERN grid row, so rows are written from `iy = n_y - 1` down to
//! 0; columns run west to east as in the grid.
//!
//! Georeferencing. ModelTiepointTag (33922) ties the upper-left corner of pixel (0, 0) to
//! `(x_min, y_max)` and ModelPixelScaleTag (33550) gives `(cell_width, cell_height, 0)`; with
//! `GTRasterTypeGeoKey = RasterPixelIsArea` that is GDAL's geotransform
//! `(x_min, cell_width, 0, y_max, 0, -cell_height)`. The frame itself is a local engineering CRS in
//! metres, declared in GeoKeyDirectoryTag (34735) as `GTModelTypeGeoKey = 32767` (user-defined: neither
//! projected, geographic nor geocentric), `ProjLinearUnitsGeoKey = 9001` (metre) and a
//! `GTCitationGeoKey` naming the frame. GDAL reads exactly this combination as a `LOCAL_CS` (an
//! engineering CRS) with metre units, which is also what GDAL itself writes for a local frame; a
//! geocentric or projected model type would claim a relation to the Earth that the map does not have.
//! GDAL_NODATA (42113) is `nan`, so GIS tools show cells without a value as no data. Checked with GDAL
//! 3.6: `gdalinfo` reports `ENGCRS["CoCo local metric frame ..."]` with east/north axes in metres, the
//! origin `(x_min, y_max)`, pixel size `(cell_width, -cell_height)` and `NoData Value=nan`.

use crate::grid::Grid;
use std::io::{self, Write};

const TYPE_ASCII: u16 = 2;
const TYPE_SHORT: u16 = 3;
const TYPE_LONG: u16 = 4;
const TYPE_DOUBLE: u16 = 12;

const TAG_STRIP_OFFSETS: u16 = 273;

/// The user-defined code of GeoTIFF keys, and the EPSG code of the metre.
const KV_USER_DEFINED: u16 = 32767;
const LINEAR_METER: u16 = 9001;

/// Names the frame in GTCitationGeoKey; GDAL shows it as the LOCAL_CS name.
pub(super) const FRAME_CITATION: &str = "CoCo local metric frame (x east, y north, metres)";

/// One IFD entry: tag, field type, number of values and the values' little-endian bytes.
struct Entry {
    tag: u16,
    field_type: u16,
    count: u32,
    bytes: Vec<u8>,
}

/// Everything before the image data, with the offsets already resolved.
pub(super) struct TiffLayout {
    prefix: Vec<u8>,
}

impl TiffLayout {
    /// Lays out the file for `grid`, or `None` when it would not fit in a classic TIFF (4 GiB).
    pub(super) fn new(grid: &Grid, title: &str) -> Option<TiffLayout> {
        let n_x = u32::try_from(grid.n_x).ok()?;
        let n_y = u32::try_from(grid.n_y).ok()?;
        let row_bytes = n_x.checked_mul(8)?;
        let mut entries = vec![
            long_entry(256, &[n_x]),
            long_entry(257, &[n_y]),
            short_entry(258, &[64]),
            short_entry(259, &[1]),
            short_entry(262, &[1]),
            // StripOffsets are filled in once the data offset is known.
            long_entry(TAG_STRIP_OFFSETS, &vec![0; grid.n_y]),
            short_entry(277, &[1]),
            long_entry(278, &[1]),
            long_entry(279, &vec![row_bytes; grid.n_y]),
            short_entry(284, &[1]),
            short_entry(339, &[3]),
            double_entry(33550, &[grid.cell_width(), grid.cell_height(), 0.0]),
            double_entry(33922, &[0.0, 0.0, 0.0, grid.x_min, grid.y_max, 0.0]),
            short_entry(34735, &geo_key_directory()),
            ascii_entry(34737, &format!("{FRAME_CITATION}|")),
            ascii_entry(42113, "nan"),
        ];
        let description = ascii_text(title);
        if !description.is_empty() {
            entries.push(ascii_entry(270, &description));
        }
        entries.sort_by_key(|entry| entry.tag);

        let ifd_size = 2 + 12 * entries.len() + 4;
        let mut extra_size = 0usize;
        for entry in &entries {
            if entry.bytes.len() > 4 {
                extra_size += entry.bytes.len().next_multiple_of(2);
            }
        }
        let data_start = (8 + ifd_size + extra_size).next_multiple_of(8);
        let total = (data_start as u64).checked_add(u64::from(row_bytes) * u64::from(n_y))?;
        if total > u64::from(u32::MAX) {
            return None;
        }
        let data_start = u32::try_from(data_start).ok()?;
        let strip_offsets: Vec<u32> = (0..n_y).map(|row| data_start + row * row_bytes).collect();
        for entry in &mut entries {
            if entry.tag == TAG_STRIP_OFFSETS {
                entry.bytes = long_entry(TAG_STRIP_OFFSETS, &strip_offsets).bytes;
            }
        }

        let mut prefix = Vec::with_capacity(data_start as usize);
        prefix.extend_from_slice(b"II");
        prefix.extend_from_slice(&42u16.to_le_bytes());
        prefix.extend_from_slice(&8u32.to_le_bytes());
        prefix.extend_from_slice(&u16::try_from(entries.len()).ok()?.to_le_bytes());
        let mut extra = Vec::with_capacity(extra_size);
        let extra_start = 8 + ifd_size;
        for entry in &entries {
            prefix.extend_from_slice(&entry.tag.to_le_bytes());
            prefix.extend_from_slice(&entry.field_type.to_le_bytes());
            prefix.extend_from_slice(&entry.count.to_le_bytes());
            if entry.bytes.len() <= 4 {
                let mut field = [0u8; 4];
                field[..entry.bytes.len()].copy_from_slice(&entry.bytes);
                prefix.extend_from_slice(&field);
            } else {
                let offset = u32::try_from(extra_start + extra.len()).ok()?;
                prefix.extend_from_slice(&offset.to_le_bytes());
                extra.extend_from_slice(&entry.bytes);
                if extra.len() % 2 == 1 {
                    extra.push(0);
                }
            }
        }
        // No further IFD.
        prefix.extend_from_slice(&0u32.to_le_bytes());
        prefix.extend_from_slice(&extra);
        prefix.resize(data_start as usize, 0);
        Some(TiffLayout { prefix })
    }
}

fn short_entry(tag: u16, values: &[u16]) -> Entry {
    Entry {
        tag,
        field_type: TYPE_SHORT,
        count: values.len() as u32,
        bytes: values
            .iter()
            .flat_map(|value| value.to_le_bytes())
            .collect(),
    }
}

fn long_entry(tag: u16, values: &[u32]) -> Entry {
    Entry {
        tag,
        field_type: TYPE_LONG,
        count: values.len() as u32,
        bytes: values
            .iter()
            .flat_map(|value| value.to_le_bytes())
            .collect(),
    }
}

fn double_entry(tag: u16, values: &[f64]) -> Entry {
    Entry {
        tag,
        field_type: TYPE_DOUBLE,
        count: values.len() as u32,
        bytes: values
            .iter()
            .flat_map(|value| value.to_le_bytes())
            .collect(),
    }
}

/// An ASCII entry: the text (already 7-bit) and its terminating NUL.
fn ascii_entry(tag: u16, text: &str) -> Entry {
    let mut bytes = text.as_bytes().to_vec();
    bytes.push(0);
    Entry {
        tag,
        field_type: TYPE_ASCII,
        count: bytes.len() as u32,
        bytes,
    }
}

/// TIFF ASCII fields are 7-bit: anything else becomes `?`.
fn ascii_text(text: &str) -> String {
    text.chars()
        .map(|character| {
            if character == ' ' || character.is_ascii_graphic() {
                character
            } else {
                '?'
            }
        })
        .collect()
}

/// The GeoKey directory: version 1.1.0 header, then the keys sorted by id.
fn geo_key_directory() -> Vec<u16> {
    let citation_length = (FRAME_CITATION.len() + 1) as u16;
    vec![
        1,
        1,
        0,
        4, // KeyDirectoryVersion, KeyRevision, MinorRevision, NumberOfKeys
        1024,
        0,
        1,
        KV_USER_DEFINED, // GTModelTypeGeoKey: user-defined (local frame)
        1025,
        0,
        1,
        1, // GTRasterTypeGeoKey: RasterPixelIsArea
        1026,
        34737,
        citation_length,
        0, // GTCitationGeoKey, in GeoAsciiParamsTag from 0
        3076,
        0,
        1,
        LINEAR_METER, // ProjLinearUnitsGeoKey: metre
    ]
}

/// Writes the laid-out prefix, then the rows north to south.
pub(super) fn write_geotiff(
    out: &mut dyn Write,
    layout: &TiffLayout,
    grid: &Grid,
    values: &[f64],
) -> io::Result<()> {
    out.write_all(&layout.prefix)?;
    let mut row_bytes = Vec::with_capacity(grid.n_x * 8);
    for iy in (0..grid.n_y).rev() {
        let row = values
            .get(iy * grid.n_x..(iy + 1) * grid.n_x)
            .ok_or_else(|| io::Error::other("landscape has fewer values than grid cells"))?;
        row_bytes.clear();
        row_bytes.extend(row.iter().flat_map(|value| value.to_le_bytes()));
        out.write_all(&row_bytes)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::Cursor;
    use tiff::decoder::{Decoder, DecodingResult};
    use tiff::tags::Tag;

    fn encode(
        grid: &Grid,
        values: &[f64],
        title: &str,
    ) -> Result<Vec<u8>, Box<dyn std::error::Error>> {
        let layout = TiffLayout::new(grid, title).ok_or("layout refused")?;
        let mut bytes = Vec::new();
        write_geotiff(&mut bytes, &layout, grid, values)?;
        Ok(bytes)
    }

    #[test]
    fn reads_back_values_north_up_and_the_geo_tags() -> Result<(), Box<dyn std::error::Error>> {
        let grid = Grid::new([100.0, 200.0, 130.0, 240.0], 3, 2)?;
        // Row 0 (south) then row 1 (north).
        let values = [0.0, 0.1, 0.2, 0.7, f64::NAN, 1.0];
        let bytes = encode(&grid, &values, "demo: p(ok) — ünïcode")?;
        let mut decoder = Decoder::new(Cursor::new(bytes))?;
        assert_eq!(decoder.dimensions()?, (3, 2));
        let DecodingResult::F64(read) = decoder.read_image()? else {
            return Err("samples are not float64".into());
        };
        assert_eq!(read.len(), 6);
        // Image row 0 is the northern grid row.
        assert_eq!(read[0], 0.7);
        assert!(read[1].is_nan());
        assert_eq!(read[2], 1.0);
        assert_eq!(&read[3..6], &[0.0, 0.1, 0.2]);

        assert_eq!(
            decoder.get_tag_f64_vec(Tag::ModelPixelScaleTag)?,
            vec![10.0, 20.0, 0.0]
        );
        assert_eq!(
            decoder.get_tag_f64_vec(Tag::ModelTiepointTag)?,
            vec![0.0, 0.0, 0.0, 100.0, 240.0, 0.0]
        );
        assert_eq!(
            decoder.get_tag_u16_vec(Tag::GeoKeyDirectoryTag)?,
            geo_key_directory()
        );
        assert_eq!(
            decoder.get_tag_ascii_string(Tag::GeoAsciiParamsTag)?,
            format!("{FRAME_CITATION}|")
        );
        assert_eq!(decoder.get_tag_ascii_string(Tag::GdalNodata)?, "nan");
        assert_eq!(decoder.get_tag_u32(Tag::RowsPerStrip)?, 1);
        assert_eq!(decoder.get_tag_u32_vec(Tag::StripByteCounts)?, vec![24, 24]);
        assert_eq!(
            decoder.get_tag_ascii_string(Tag::ImageDescription)?,
            "demo: p(ok) ? ?n?code"
        );
        Ok(())
    }

    #[test]
    fn geo_key_directory_counts_its_keys_in_order() {
        let directory = geo_key_directory();
        assert_eq!(directory.len(), 4 + 4 * usize::from(directory[3]));
        let key_ids: Vec<u16> = directory[4..].chunks(4).map(|key| key[0]).collect();
        let mut sorted = key_ids.clone();
        sorted.sort_unstable();
        assert_eq!(key_ids, sorted);
    }

    #[test]
    fn wide_grid_without_title() -> Result<(), Box<dyn std::error::Error>> {
        let grid = Grid::new([0.0, 0.0, 1.0, 1.0], 257, 1)?;
        let values: Vec<f64> = (0..257).map(|idx| idx as f64 / 256.0).collect();
        let mut decoder = Decoder::new(Cursor::new(encode(&grid, &values, "")?))?;
        let DecodingResult::F64(read) = decoder.read_image()? else {
            return Err("samples are not float64".into());
        };
        assert_eq!(read, values);
        assert!(decoder.find_tag(Tag::ImageDescription)?.is_none());
        Ok(())
    }

    #[test]
    fn refuses_grids_beyond_four_gibibytes() -> Result<(), Box<dyn std::error::Error>> {
        let grid = Grid::new([0.0, 0.0, 1.0, 1.0], 30_000, 30_000)?;
        assert!(TiffLayout::new(&grid, "").is_none());
        Ok(())
    }
}
