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
//! `(x_min, cell_width, 0, y_max, 0, -cell_height)`. GDAL_NODATA (42113) is `nan`, so GIS tools show
//! cells without a value as no data. The CRS, in GeoKeyDirectoryTag (34735) with its doubles in
//! GeoDoubleParamsTag (34736) and its texts in GeoAsciiParamsTag (34737), depends on the map's frame:
//!
//! - a lon/lat map ([`Frame::LonLat`]): a projected CRS, user-defined on the WGS84 datum
//!   (`GeographicTypeGeoKey = 4326`), with `ProjCoordTransGeoKey = CT_TransverseMercator`, the natural
//!   origin at the map's origin, scale 1, no false easting or northing, metres: exactly the frame the map
//!   reader projected into (`map/projection.rs`), so GDAL, QGIS or rasterio place every cell on Earth
//!   where its features are. Checked with GDAL 3.6 (`gdalinfo`, `gdaltransform`) by `tests/geotiff_gdal.rs`.
//! - a metric map ([`Frame::LocalMetric`]): a local engineering CRS in metres, `GTModelTypeGeoKey =
//!   32767` (user-defined: neither projected, geographic nor geocentric), `ProjLinearUnitsGeoKey = 9001`
//!   (metre) and a citation naming the frame; GDAL reads this as a `LOCAL_CS` with metre units, which
//!   is what GDAL itself writes for a local frame. A projected model type would claim a relation to the
//!   Earth that such a map does not have.

use super::Frame;
use crate::grid::Grid;
use std::io::{self, Write};

const TYPE_ASCII: u16 = 2;
const TYPE_SHORT: u16 = 3;
const TYPE_LONG: u16 = 4;
const TYPE_DOUBLE: u16 = 12;

const TAG_STRIP_OFFSETS: u16 = 273;

/// The user-defined code of GeoTIFF keys, and the EPSG codes of the metre, the degree and WGS 84.
const KV_USER_DEFINED: u16 = 32767;
const LINEAR_METER: u16 = 9001;
const ANGULAR_DEGREE: u16 = 9102;
const GCS_WGS84: u16 = 4326;
/// GTModelTypeGeoKey values and the GeoTIFF code of the transverse Mercator.
const MODEL_TYPE_PROJECTED: u16 = 1;
const CT_TRANSVERSE_MERCATOR: u16 = 1;

/// The tags holding the GeoKeys and their double and ASCII values.
const TAG_GEO_KEY_DIRECTORY: u16 = 34735;
const TAG_GEO_DOUBLE_PARAMS: u16 = 34736;
const TAG_GEO_ASCII_PARAMS: u16 = 34737;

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
    pub(super) fn new(grid: &Grid, title: &str, frame: &Frame) -> Option<TiffLayout> {
        let geo_keys = GeoKeys::of(frame);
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
            short_entry(TAG_GEO_KEY_DIRECTORY, &geo_keys.directory),
            ascii_entry(TAG_GEO_ASCII_PARAMS, &geo_keys.ascii),
            ascii_entry(42113, "nan"),
        ];
        if !geo_keys.doubles.is_empty() {
            entries.push(double_entry(TAG_GEO_DOUBLE_PARAMS, &geo_keys.doubles));
        }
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

/// The three GeoTIFF tags of a frame: the key directory (version 1.1.0 header, then the keys sorted by
/// id, each `id, location tag (0 = the value itself), count, value or index`), the doubles the
/// directory points into, and the `|`-terminated texts.
pub(super) struct GeoKeys {
    pub(super) directory: Vec<u16>,
    pub(super) doubles: Vec<f64>,
    pub(super) ascii: String,
}

impl GeoKeys {
    pub(super) fn of(frame: &Frame) -> GeoKeys {
        let mut keys = GeoKeys {
            directory: vec![1, 1, 0, 0],
            doubles: Vec::new(),
            ascii: String::new(),
        };
        match frame {
            Frame::LocalMetric => {
                keys.short(1024, KV_USER_DEFINED);
                keys.short(1025, 1); // RasterPixelIsArea
                keys.text(1026, FRAME_CITATION);
                keys.short(3076, LINEAR_METER);
            }
            Frame::LonLat(projection) => {
                let citation = lonlat_citation(projection.lon0, projection.lat0);
                keys.short(1024, MODEL_TYPE_PROJECTED);
                keys.short(1025, 1); // RasterPixelIsArea
                keys.text(1026, &citation);
                keys.short(2048, GCS_WGS84);
                keys.short(2054, ANGULAR_DEGREE);
                keys.short(3072, KV_USER_DEFINED); // ProjectedCSTypeGeoKey
                keys.short(3074, KV_USER_DEFINED); // ProjectionGeoKey
                keys.short(3075, CT_TRANSVERSE_MERCATOR); // ProjCoordTransGeoKey
                keys.short(3076, LINEAR_METER);
                keys.double(3080, projection.lon0); // ProjNatOriginLongGeoKey
                keys.double(3081, projection.lat0); // ProjNatOriginLatGeoKey
                keys.double(3082, 0.0); // ProjFalseEastingGeoKey
                keys.double(3083, 0.0); // ProjFalseNorthingGeoKey
                keys.double(3092, 1.0); // ProjScaleAtNatOriginGeoKey
            }
        }
        keys
    }

    fn push(&mut self, key: [u16; 4]) {
        self.directory.extend_from_slice(&key);
        self.directory[3] += 1;
    }

    fn short(&mut self, id: u16, value: u16) {
        self.push([id, 0, 1, value]);
    }

    fn double(&mut self, id: u16, value: f64) {
        let index = self.doubles.len() as u16;
        self.doubles.push(value);
        self.push([id, TAG_GEO_DOUBLE_PARAMS, 1, index]);
    }

    fn text(&mut self, id: u16, text: &str) {
        let text = ascii_text(text).replace('|', "/");
        let offset = self.ascii.len() as u16;
        self.push([id, TAG_GEO_ASCII_PARAMS, (text.len() + 1) as u16, offset]);
        self.ascii.push_str(&text);
        self.ascii.push('|');
    }
}

/// The name of a lon/lat map's projected CRS, shown by GIS tools.
pub(super) fn lonlat_citation(lon0: f64, lat0: f64) -> String {
    format!(
        "CoCo local transverse Mercator centred on lon {lon0:.9}, lat {lat0:.9} (WGS 84, metres)"
    )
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
    use crate::map::projection::LocalTransverseMercator;
    use std::io::Cursor;
    use tiff::decoder::{Decoder, DecodingResult};
    use tiff::tags::Tag;

    fn encode(
        grid: &Grid,
        values: &[f64],
        title: &str,
    ) -> Result<Vec<u8>, Box<dyn std::error::Error>> {
        encode_in(grid, values, title, &Frame::LocalMetric)
    }

    fn encode_in(
        grid: &Grid,
        values: &[f64],
        title: &str,
        frame: &Frame,
    ) -> Result<Vec<u8>, Box<dyn std::error::Error>> {
        let layout = TiffLayout::new(grid, title, frame).ok_or("layout refused")?;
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
            GeoKeys::of(&Frame::LocalMetric).directory
        );
        assert!(decoder.find_tag(Tag::GeoDoubleParamsTag)?.is_none());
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
    fn geo_key_directories_count_their_keys_in_order() -> Result<(), crate::map::MapError> {
        let lonlat = Frame::LonLat(LocalTransverseMercator::new(11.5, 48.1)?);
        for frame in [Frame::LocalMetric, lonlat] {
            let directory = GeoKeys::of(&frame).directory;
            assert_eq!(directory.len(), 4 + 4 * usize::from(directory[3]));
            let key_ids: Vec<u16> = directory[4..].chunks(4).map(|key| key[0]).collect();
            let mut sorted = key_ids.clone();
            sorted.sort_unstable();
            sorted.dedup();
            assert_eq!(key_ids, sorted);
        }
        Ok(())
    }

    /// A GeoKey as a reader finds it: a short, a double or a text.
    #[derive(Debug, PartialEq)]
    enum GeoValue {
        Short(u16),
        Double(f64),
        Text(String),
    }

    /// Reads a GeoKey directory back the way the GeoTIFF 1.1 specification says a reader does (from
    /// the file's three tags, as a GIS tool would), independently of [`GeoKeys`].
    fn parse_geo_keys(
        directory: &[u16],
        doubles: &[f64],
        ascii: &str,
    ) -> Result<std::collections::BTreeMap<u16, GeoValue>, String> {
        let (header, keys) = directory.split_at_checked(4).ok_or("no directory header")?;
        if header[..3] != [1, 1, 0] {
            return Err(format!("directory version {:?}", &header[..3]));
        }
        let mut parsed = std::collections::BTreeMap::new();
        for key in keys.chunks(4).take(usize::from(header[3])) {
            let &[id, location, count, value] = key else {
                return Err("a key is cut off".into());
            };
            let (index, count) = (usize::from(value), usize::from(count));
            let parsed_value = match location {
                0 => GeoValue::Short(value),
                TAG_GEO_DOUBLE_PARAMS => {
                    GeoValue::Double(*doubles.get(index).ok_or("double out of range")?)
                }
                TAG_GEO_ASCII_PARAMS => {
                    let text = ascii.get(index..index + count).ok_or("text out of range")?;
                    GeoValue::Text(text.trim_end_matches('|').to_string())
                }
                other => return Err(format!("key {id} in unknown tag {other}")),
            };
            parsed.insert(id, parsed_value);
        }
        Ok(parsed)
    }

    /// A lon/lat map's GeoTIFF names a WGS84 transverse Mercator at the map's origin, and the lon/lat
    /// of a cell's centre computed from the file alone (tie point, pixel scale, the GeoKeys' origin and
    /// the transverse Mercator's inverse) is the lon/lat the grid cell was projected from.
    #[test]
    fn a_lonlat_frame_reads_back_as_a_transverse_mercator_at_its_origin(
    ) -> Result<(), Box<dyn std::error::Error>> {
        let projection = LocalTransverseMercator::new(-122.4194, 37.7749)?;
        let grid = Grid::new([-300.0, -200.0, 300.0, 200.0], 6, 4)?;
        let values: Vec<f64> = (0..grid.n_cells()).map(|idx| idx as f64).collect();
        let bytes = encode_in(&grid, &values, "", &Frame::LonLat(projection))?;
        let mut decoder = Decoder::new(Cursor::new(bytes))?;
        let keys = parse_geo_keys(
            &decoder.get_tag_u16_vec(Tag::GeoKeyDirectoryTag)?,
            &decoder.get_tag_f64_vec(Tag::GeoDoubleParamsTag)?,
            &decoder.get_tag_ascii_string(Tag::GeoAsciiParamsTag)?,
        )?;
        assert_eq!(keys[&1024], GeoValue::Short(MODEL_TYPE_PROJECTED));
        assert_eq!(keys[&2048], GeoValue::Short(4326));
        assert_eq!(keys[&3075], GeoValue::Short(CT_TRANSVERSE_MERCATOR));
        assert_eq!(keys[&3076], GeoValue::Short(9001));
        assert_eq!(keys[&3082], GeoValue::Double(0.0));
        assert_eq!(keys[&3083], GeoValue::Double(0.0));
        assert_eq!(keys[&3092], GeoValue::Double(1.0));
        let (GeoValue::Double(lon0), GeoValue::Double(lat0)) = (&keys[&3080], &keys[&3081]) else {
            return Err("the origin is not two doubles".into());
        };
        assert_eq!([*lon0, *lat0], [-122.4194, 37.7749]);
        assert_eq!(
            keys[&1026],
            GeoValue::Text(lonlat_citation(-122.4194, 37.7749))
        );

        // Pixel (column 4, image row 1) is grid cell (4, n_y - 2); its centre from the file's tags:
        let tie = decoder.get_tag_f64_vec(Tag::ModelTiepointTag)?;
        let scale = decoder.get_tag_f64_vec(Tag::ModelPixelScaleTag)?;
        let (column, image_row) = (4.0, 1.0);
        let x = tie[3] + (column + 0.5) * scale[0];
        let y = tie[4] - (image_row + 0.5) * scale[1];
        let from_file = LocalTransverseMercator::new(*lon0, *lat0)?.inverse([x, y]);
        let cell = (grid.n_y - 2) * grid.n_x + 4;
        let from_grid = projection.inverse(grid.centre(cell));
        assert_eq!(from_file, from_grid);
        let DecodingResult::F64(read) = decoder.read_image()? else {
            return Err("samples are not float64".into());
        };
        assert_eq!(read[grid.n_x + 4], cell as f64);
        Ok(())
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
        assert!(TiffLayout::new(&grid, "", &Frame::LocalMetric).is_none());
        Ok(())
    }
}
