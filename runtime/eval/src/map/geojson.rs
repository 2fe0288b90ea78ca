//! Reading a GeoJSON FeatureCollection (or a single Feature) into a [`Map`].
//!
//! Polygons, multipolygons, line strings, multi line strings, points and multipoints are read; a geometry
//! collection is read part by part. The tag of a feature is the string (or number) value of the config's
//! tag property. A foreign member `coco` of the collection holds an embedded [`MapConfig`]; the config
//! given by the caller wins over it field by field.
//!
//! Frames: `metric` coordinates are used as they are (metres in a local frame). `lonlat` coordinates
//! (RFC 7946, the default when nothing says otherwise) are projected with the local transverse Mercator of
//! `projection.rs`, centred on the config's `origin` or else on the centre of the map's bounding box; the
//! effective config returned carries that origin. Coordinates outside the longitude/latitude range are
//! refused with a hint to say `metric`.

use super::projection::LocalTransverseMercator;
use super::{bbox_of, check_finite, clean_ring, Feature, Map, MapConfig, MapError, Part};
use geojson::{GeoJson, GeometryValue, JsonObject, JsonValue, Position};
use std::collections::BTreeMap;

pub(super) fn read(text: &str, given: &MapConfig) -> Result<(Map, MapConfig), MapError> {
    let geojson: GeoJson = text
        .parse()
        .map_err(|error| MapError::new(format!("not valid GeoJSON: {error}")))?;
    let (features, embedded) = match geojson {
        GeoJson::FeatureCollection(collection) => {
            let embedded = match collection
                .foreign_members
                .as_ref()
                .and_then(|members| members.get("coco"))
            {
                Some(value) => MapConfig::from_json(value.clone()).map_err(|error| {
                    MapError::new(format!("its `coco` member: {}", error.message))
                })?,
                None => MapConfig::default(),
            };
            (collection.features, embedded)
        }
        GeoJson::Feature(feature) => (vec![feature], MapConfig::default()),
        GeoJson::Geometry(_) => {
            return Err(MapError::new(
                "a bare geometry has no tag; wrap it in a Feature with a tag property",
            ))
        }
    };
    let mut config = embedded.overlay(given);
    config.validate()?;
    let tag_property = config.tag_property().to_string();
    let mut map = Map::default();
    for (idx, feature) in features.iter().enumerate() {
        let what = format!("feature {idx}");
        let properties = feature.properties.clone().unwrap_or_default();
        let tag = tag_of(&properties, &tag_property).ok_or_else(|| {
            MapError::new(format!(
                "{what} has no `{tag_property}` property to use as its tag (choose the property with --tag-property)"
            ))
        })?;
        let mut parts = Vec::new();
        if let Some(geometry) = &feature.geometry {
            push_parts(&geometry.value, &what, &mut parts)?;
        }
        if parts.is_empty() {
            return Err(MapError::new(format!("{what} has no geometry")));
        }
        map.features.push(Feature {
            tag,
            parts,
            properties: numeric_properties(&properties),
        });
    }
    let frame = config.frame.as_deref().unwrap_or("lonlat");
    if frame == "lonlat" {
        config.origin = Some(project_lonlat(&mut map, &config)?);
    } else {
        map.frame_note = "local metric frame".to_string();
    }
    Ok((map, config))
}

fn tag_of(properties: &JsonObject, tag_property: &str) -> Option<String> {
    match properties.get(tag_property)? {
        JsonValue::String(text) if !text.is_empty() => Some(text.clone()),
        JsonValue::Number(number) => Some(number.to_string()),
        JsonValue::Bool(value) => Some(value.to_string()),
        _ => None,
    }
}

fn numeric_properties(properties: &JsonObject) -> BTreeMap<String, f64> {
    properties
        .iter()
        .filter_map(|(key, value)| Some((key.clone(), value.as_f64()?)))
        .filter(|(_, value)| value.is_finite())
        .collect()
}

fn point(position: &Position, what: &str) -> Result<[f64; 2], MapError> {
    match position.as_slice() {
        [x, y, ..] => Ok([*x, *y]),
        _ => Err(MapError::new(format!(
            "{what} has a position with fewer than 2 coordinates"
        ))),
    }
}

fn points(positions: &[Position], what: &str) -> Result<Vec<[f64; 2]>, MapError> {
    positions
        .iter()
        .map(|position| point(position, what))
        .collect()
}

fn polygon(rings: &[Vec<Position>], what: &str) -> Result<Part, MapError> {
    if rings.is_empty() {
        return Err(MapError::new(format!("{what} has a polygon without rings")));
    }
    let rings = rings
        .iter()
        .map(|ring| clean_ring(points(ring, what)?, what))
        .collect::<Result<Vec<_>, _>>()?;
    Ok(Part::Polygon(rings))
}

fn line(positions: &[Position], what: &str) -> Result<Part, MapError> {
    let mut line = points(positions, what)?;
    check_finite(&line, what)?;
    line.dedup();
    if line.len() < 2 {
        return Err(MapError::new(format!(
            "{what} has a line string with fewer than 2 distinct points"
        )));
    }
    Ok(Part::Line(line))
}

fn single_point(position: &Position, what: &str) -> Result<Part, MapError> {
    let point = point(position, what)?;
    check_finite(&[point], what)?;
    Ok(Part::Point(point))
}

fn push_parts(value: &GeometryValue, what: &str, parts: &mut Vec<Part>) -> Result<(), MapError> {
    match value {
        GeometryValue::Point { coordinates } => parts.push(single_point(coordinates, what)?),
        GeometryValue::MultiPoint { coordinates } => {
            for position in coordinates {
                parts.push(single_point(position, what)?);
            }
        }
        GeometryValue::LineString { coordinates } => parts.push(line(coordinates, what)?),
        GeometryValue::MultiLineString { coordinates } => {
            for positions in coordinates {
                parts.push(line(positions, what)?);
            }
        }
        GeometryValue::Polygon { coordinates } => parts.push(polygon(coordinates, what)?),
        GeometryValue::MultiPolygon { coordinates } => {
            for rings in coordinates {
                parts.push(polygon(rings, what)?);
            }
        }
        GeometryValue::GeometryCollection { geometries } => {
            for geometry in geometries {
                push_parts(&geometry.value, what, parts)?;
            }
        }
    }
    Ok(())
}

/// Projects longitude/latitude degrees in place to the local transverse Mercator around the config's
/// origin, else the bbox centre; returns the origin used. Shared with the OpenStreetMap reader.
pub(super) fn project_lonlat(map: &mut Map, config: &MapConfig) -> Result<[f64; 2], MapError> {
    let Some([lon_min, lat_min, lon_max, lat_max]) = bbox_of(
        map.features
            .iter()
            .flat_map(|feature| feature.parts.iter().flat_map(Part::points)),
    ) else {
        return Ok(config.origin.unwrap_or_default());
    };
    if lon_min < -180.0 || lon_max > 180.0 || lat_min < -90.0 || lat_max > 90.0 {
        let hint = if config.frame.is_some() {
            ""
        } else {
            " (GeoJSON is read as longitude/latitude unless it says otherwise: for local metres pass --frame metric or add \"coco\": {\"frame\": \"metric\"} to the FeatureCollection)"
        };
        return Err(MapError::new(format!(
            "coordinates outside the longitude/latitude range{hint}"
        )));
    }
    let [lon0, lat0] = config
        .origin
        .unwrap_or([0.5 * (lon_min + lon_max), 0.5 * (lat_min + lat_max)]);
    let projection = LocalTransverseMercator::new(lon0, lat0)?;
    let project = |p: &mut [f64; 2]| *p = projection.forward(*p);
    for feature in &mut map.features {
        for part in &mut feature.parts {
            match part {
                Part::Polygon(rings) => rings.iter_mut().flatten().for_each(project),
                Part::Line(line) => line.iter_mut().for_each(project),
                Part::Point(p) => project(p),
            }
        }
    }
    map.frame_note = format!(
        "longitude/latitude projected to a local transverse Mercator (metres, x east, y north) centred on ({lon0:.6}, {lat0:.6})"
    );
    Ok([lon0, lat0])
}

#[cfg(test)]
mod tests {
    use super::*;

    const SQUARE: &str = r#"{"type": "FeatureCollection", "coco": {"frame": "metric", "tag_property": "kind"},
        "features": [
          {"type": "Feature", "properties": {"kind": "pond", "depth": 2.5},
           "geometry": {"type": "Polygon", "coordinates": [[[0,0],[2,0],[2,2],[0,2],[0,0]]]}},
          {"type": "Feature", "properties": {"kind": "road"},
           "geometry": {"type": "LineString", "coordinates": [[0,5],[10,5]]}},
          {"type": "Feature", "properties": {"kind": "pilot"},
           "geometry": {"type": "Point", "coordinates": [3, 4]}}]}"#;

    #[test]
    fn reads_polygons_lines_points_and_the_embedded_config() -> Result<(), MapError> {
        let (map, config) = read(SQUARE, &MapConfig::default())?;
        assert_eq!(config.tag_property(), "kind");
        assert_eq!(map.features.len(), 3);
        assert_eq!(
            map.features[0].parts,
            vec![Part::Polygon(vec![vec![
                [0.0, 0.0],
                [2.0, 0.0],
                [2.0, 2.0],
                [0.0, 2.0]
            ]])]
        );
        assert_eq!(map.features[0].properties.get("depth"), Some(&2.5));
        assert_eq!(map.features[2].parts, vec![Part::Point([3.0, 4.0])]);
        Ok(())
    }

    #[test]
    fn lonlat_is_projected_around_the_centre() -> Result<(), MapError> {
        // Two points 0.01 degrees apart in latitude at the equator: about 1105.7 m (meridional radius).
        let text = r#"{"type": "FeatureCollection", "features": [
          {"type": "Feature", "properties": {"tag": "a"}, "geometry": {"type": "Point", "coordinates": [10.0, -0.005]}},
          {"type": "Feature", "properties": {"tag": "a"}, "geometry": {"type": "Point", "coordinates": [10.0, 0.005]}}]}"#;
        let (map, config) = read(text, &MapConfig::default())?;
        let [_, y0, _, y1] = map.bbox().unwrap_or_default();
        assert!((y1 - y0 - 1105.74).abs() < 0.05, "{}", y1 - y0);
        assert!((y0 + y1).abs() < 1e-6);
        assert_eq!(config.origin, Some([10.0, 0.0]));
        // A given origin moves the frame: the same points, now north of the origin.
        let moved = MapConfig {
            origin: Some([10.0, -0.005]),
            ..MapConfig::default()
        };
        let (map, _) = read(text, &moved)?;
        let [_, y0, _, y1] = map.bbox().unwrap_or_default();
        assert!(y0.abs() < 1e-6 && (y1 - 1105.74).abs() < 0.05, "{y0} {y1}");
        Ok(())
    }

    #[test]
    fn bad_maps_say_what_is_wrong() {
        let message = |text: &str| {
            read(text, &MapConfig::default())
                .err()
                .map(|error| error.message)
                .unwrap_or_default()
        };
        assert!(message("{").contains("not valid GeoJSON"));
        assert!(message(r#"{"type": "FeatureCollection", "features": [{"type": "Feature", "properties": {}, "geometry": {"type": "Point", "coordinates": [0, 0]}}]}"#).contains("no `tag` property"));
        assert!(message(r#"{"type": "FeatureCollection", "features": [{"type": "Feature", "properties": {"tag": "a"}, "geometry": {"type": "Point", "coordinates": [500, 0]}}]}"#).contains("--frame metric"));
        assert!(message(r#"{"type": "FeatureCollection", "features": [{"type": "Feature", "properties": {"tag": "a"}, "geometry": {"type": "Polygon", "coordinates": [[[0,0],[1,0],[0,0]]]}}]}"#).contains("fewer than 3"));
    }
}
