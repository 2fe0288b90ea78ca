//! Reading a CSV of detected boxes (the real testbed's `bounding_boxes.csv`) into a [`Map`].
//!
//! Each row is one block found by a vision model on a top-down image: the tag column (`color` unless the
//! config's `tag_property` names another) and `poly_oriented`, the oriented polygon in pixels written as
//! `"[(1129, 871), (1072, 938), ...]"`. Pixels become metres with the config's `pixel_scale` (metres per
//! pixel in x and y, required); image y grows downwards, so `y_m = (image_height - y_px) * scale_y` when
//! the image height is given, else `y_m = -y_px * scale_y`. A row whose tag and polygon repeat an earlier
//! row is a duplicate detection of the same block and is dropped, so it is not sampled twice.

use super::{clean_ring, Feature, Map, MapConfig, MapError, Part};
use std::collections::BTreeMap;

pub(super) fn read(text: &str, config: &MapConfig) -> Result<Map, MapError> {
    let [scale_x, scale_y] = config.pixel_scale.ok_or_else(|| {
        MapError::new(
            "a box CSV is in pixels: give the metres per pixel with --pixel-scale SX,SY or `pixel_scale` in the map config",
        )
    })?;
    let tag_column = config.tag_property.as_deref().unwrap_or("color");
    let mut reader = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .from_reader(text.as_bytes());
    let headers = reader
        .headers()
        .map_err(|error| MapError::new(format!("cannot read the CSV header: {error}")))?
        .clone();
    let column = |name: &str| {
        headers
            .iter()
            .position(|header| header == name)
            .ok_or_else(|| MapError::new(format!("the CSV has no `{name}` column")))
    };
    let tag_idx = column(tag_column)?;
    let poly_idx = column("poly_oriented")?;
    let mut map = Map {
        frame_note: format!("pixels scaled by {scale_x} m/px, {scale_y} m/px"),
        ..Map::default()
    };
    let mut seen: Vec<(String, Vec<[f64; 2]>)> = Vec::new();
    for (row_idx, record) in reader.records().enumerate() {
        let what = format!("row {}", row_idx + 2);
        let record =
            record.map_err(|error| MapError::new(format!("{what} is not valid CSV: {error}")))?;
        let tag = record.get(tag_idx).unwrap_or("").to_string();
        if tag.is_empty() {
            return Err(MapError::new(format!("{what} has an empty `{tag_column}`")));
        }
        let pixels = parse_polygon(record.get(poly_idx).unwrap_or(""))
            .map_err(|reason| MapError::new(format!("{what}: `poly_oriented` {reason}")))?;
        if seen.iter().any(|(t, p)| *t == tag && *p == pixels) {
            continue;
        }
        seen.push((tag.clone(), pixels.clone()));
        let ring = pixels
            .iter()
            .map(|&[x, y]| {
                let y = match config.image_height {
                    Some(height) => (height - y) * scale_y,
                    None => -y * scale_y,
                };
                [x * scale_x, y]
            })
            .collect();
        map.features.push(Feature {
            tag,
            parts: vec![Part::Polygon(vec![clean_ring(ring, &what)?])],
            properties: BTreeMap::new(),
        });
    }
    Ok(map)
}

/// `"[(1129, 871), (1072, 938)]"` -> points; a reason when it is not that shape.
fn parse_polygon(text: &str) -> Result<Vec<[f64; 2]>, String> {
    let inner = text
        .trim()
        .strip_prefix('[')
        .and_then(|rest| rest.strip_suffix(']'))
        .ok_or_else(|| format!("`{text}` is not a list `[(x, y), ...]`"))?;
    let mut points = Vec::new();
    for piece in inner.split(')') {
        let piece = piece.trim().trim_start_matches(',').trim();
        if piece.is_empty() {
            continue;
        }
        let pair = piece
            .strip_prefix('(')
            .ok_or_else(|| format!("has `{piece}` where a point `(x, y)` was expected"))?;
        let coordinates: Vec<f64> = pair
            .split(',')
            .map(|number| number.trim().parse::<f64>())
            .collect::<Result<_, _>>()
            .map_err(|_| format!("has a point `({pair})` that is not two numbers"))?;
        match coordinates.as_slice() {
            [x, y] if x.is_finite() && y.is_finite() => points.push([*x, *y]),
            _ => {
                return Err(format!(
                    "has a point `({pair})` that is not two finite numbers"
                ))
            }
        }
    }
    Ok(points)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn polygons_are_parsed_scaled_and_deduplicated() -> Result<(), MapError> {
        let text = "x,color,poly_oriented\n\
                    1,red,\"[(0, 0), (10, 0), (10, 20), (0, 20)]\"\n\
                    2,red,\"[(0, 0), (10, 0), (10, 20), (0, 20)]\"\n\
                    3,blue,\"[(0, 0), (10, 0), (10, 20)]\"\n";
        let config = MapConfig {
            pixel_scale: Some([0.5, 0.25]),
            image_height: Some(100.0),
            ..MapConfig::default()
        };
        let map = read(text, &config)?;
        assert_eq!(map.features.len(), 2);
        assert_eq!(
            map.features[0].parts,
            vec![Part::Polygon(vec![vec![
                [0.0, 25.0],
                [5.0, 25.0],
                [5.0, 20.0],
                [0.0, 20.0]
            ]])]
        );
        assert_eq!(map.features[1].tag, "blue");
        Ok(())
    }

    #[test]
    fn bad_rows_are_refused() {
        let config = MapConfig {
            pixel_scale: Some([1.0, 1.0]),
            ..MapConfig::default()
        };
        assert!(read(
            "color,poly_oriented\nred,\"[(0, 0), (1, nan), (2, 2)]\"\n",
            &config
        )
        .is_err());
        assert!(read("color,poly_oriented\nred,\"(0, 0)\"\n", &config).is_err());
        assert!(read("colour,poly_oriented\n", &config).is_err());
        assert!(read("color,poly_oriented\n", &MapConfig::default()).is_err());
    }
}
