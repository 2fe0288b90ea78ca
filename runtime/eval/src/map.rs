//! Maps: tagged features (polygons, line strings, points) in a local metric frame, read from GeoJSON or
//! from the testbed's CSV of detected boxes, with the per-tag positional uncertainty that a StaR Map samples.
//!
//! Every reader ends in the same [`Map`]: coordinates in metres in a local Cartesian frame (x east, y north),
//! one [`Feature`] per GeoJSON feature or CSV row, carrying its tag, its geometry as [`Part`]s (a
//! multipolygon is one feature with several polygon parts, so the parts move together when the map is
//! sampled), and its numeric properties (read by `depth/2`). The readers refuse what they cannot place: a
//! non-finite coordinate, a polygon ring of fewer than three distinct points, a feature without the tag
//! property, an empty map. How a file is read (which property is the tag, the coordinate frame, the pixel
//! scale of a box CSV, the uncertainty of each tag) comes from a [`MapConfig`]: defaults, overridden by a
//! `coco` member embedded in the GeoJSON, by a config file, and by command-line flags, in that order.

mod boxes;
mod config;
mod geojson;
mod osm;
pub mod projection;

pub use config::{MapConfig, TagUncertainty, Uncertainty};

use std::collections::{BTreeMap, BTreeSet};
use std::fmt;
use std::path::Path;

/// One geometric piece of a feature.
#[derive(Clone, Debug, PartialEq)]
pub enum Part {
    /// A polygon: the outer ring first, then its holes; rings are closed implicitly (the last point
    /// connects to the first) and a repeated closing point is dropped when read.
    Polygon(Vec<Vec<[f64; 2]>>),
    /// A line string of at least two points.
    Line(Vec<[f64; 2]>),
    Point([f64; 2]),
}

#[derive(Clone, Debug, PartialEq)]
pub struct Feature {
    pub tag: String,
    pub parts: Vec<Part>,
    /// The feature's numeric properties (`depth: 3.5`); other properties are not kept.
    pub properties: BTreeMap<String, f64>,
}

#[derive(Clone, Debug, PartialEq, Default)]
pub struct Map {
    pub features: Vec<Feature>,
    /// How the reader placed the coordinates, for messages: `local metric frame`, or the projection used.
    pub frame_note: String,
}

/// Why a map could not be read: one sentence, naming the file and what is wrong.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct MapError {
    pub message: String,
}

impl MapError {
    pub fn new(message: impl Into<String>) -> MapError {
        MapError {
            message: message.into(),
        }
    }
}

impl fmt::Display for MapError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.message)
    }
}

impl std::error::Error for MapError {}

impl Part {
    /// Every point of the part, rings and lines alike.
    pub fn points(&self) -> Box<dyn Iterator<Item = &[f64; 2]> + '_> {
        match self {
            Part::Polygon(rings) => Box::new(rings.iter().flatten()),
            Part::Line(points) => Box::new(points.iter()),
            Part::Point(point) => Box::new(std::iter::once(point)),
        }
    }
}

impl Feature {
    /// `[x_min, y_min, x_max, y_max]` of the feature's points; `None` for a feature without points.
    pub fn bbox(&self) -> Option<[f64; 4]> {
        bbox_of(self.parts.iter().flat_map(Part::points))
    }
}

impl Map {
    /// The bounding box of all features; `None` for an empty map.
    pub fn bbox(&self) -> Option<[f64; 4]> {
        bbox_of(
            self.features
                .iter()
                .flat_map(|feature| feature.parts.iter().flat_map(Part::points)),
        )
    }

    /// The tags that occur in the map, sorted.
    pub fn tags(&self) -> BTreeSet<String> {
        self.features
            .iter()
            .map(|feature| feature.tag.clone())
            .collect()
    }

    /// Number of features with each tag, sorted by tag.
    pub fn tag_counts(&self) -> BTreeMap<String, usize> {
        let mut counts = BTreeMap::new();
        for feature in &self.features {
            *counts.entry(feature.tag.clone()).or_insert(0) += 1;
        }
        counts
    }
}

/// The bounding box of points; `None` when there are none.
pub fn bbox_of<'a>(points: impl Iterator<Item = &'a [f64; 2]>) -> Option<[f64; 4]> {
    points.fold(None, |bbox, &[x, y]| {
        Some(match bbox {
            None => [x, y, x, y],
            Some([x0, y0, x1, y1]) => [x0.min(x), y0.min(y), x1.max(x), y1.max(y)],
        })
    })
}

/// The error [`load`] gives for a path whose extension names no map format it reads, checked before the
/// file is read (the command line makes it a usage error, as an unknown output extension is).
pub fn unknown_format(path: &Path) -> Option<MapError> {
    let extension = path
        .extension()
        .map(|extension| extension.to_string_lossy().to_ascii_lowercase())
        .unwrap_or_default();
    (!matches!(extension.as_str(), "geojson" | "json" | "csv" | "osm" | "pbf")).then(|| {
        MapError::new(format!(
            "map '{}': unknown map format (expected .geojson, .json, .csv, .osm or .osm.pbf; `coco eval` also reads a .star StaR Map)",
            path.display()
        ))
    })
}

/// Reads a map file, by extension: `.geojson`/`.json` as GeoJSON, `.csv` as a CSV of detected boxes,
/// `.osm` and `.osm.pbf` as an OpenStreetMap extract (with the config's `osm_tags` rules). The
/// `config` is already merged from the config file and the flags; a GeoJSON's embedded `coco` member
/// fills what the config leaves unset. Returns the map and the effective config.
pub fn load(path: &Path, config: &MapConfig) -> Result<(Map, MapConfig), MapError> {
    if let Some(error) = unknown_format(path) {
        return Err(error);
    }
    let name = path.display().to_string();
    let bytes = std::fs::read(path)
        .map_err(|error| MapError::new(format!("cannot read map '{name}': {error}")))?;
    let extension = path
        .extension()
        .map(|extension| extension.to_string_lossy().to_ascii_lowercase())
        .unwrap_or_default();
    let text = || {
        std::str::from_utf8(&bytes)
            .map_err(|_| MapError::new(format!("map '{name}' is not UTF-8 text")))
    };
    let (map, config) = match extension.as_str() {
        "geojson" | "json" => geojson::read(text()?, config),
        "csv" => boxes::read(text()?, config).map(|map| (map, config.clone())),
        "osm" => osm::read_xml(text()?, config),
        "pbf" => osm::read_pbf(&bytes, config),
        _ => Err(MapError::new("unknown map format")),
    }
    .map_err(|error| MapError::new(format!("map '{name}': {}", error.message)))?;
    if map.features.is_empty() {
        return Err(MapError::new(format!("map '{name}' has no features")));
    }
    Ok((map, config))
}

/// Checks and cleans one polygon ring: finite points, the closing repeat dropped, at least three points.
pub(crate) fn clean_ring(mut ring: Vec<[f64; 2]>, what: &str) -> Result<Vec<[f64; 2]>, MapError> {
    check_finite(&ring, what)?;
    if ring.len() >= 2 && ring.first() == ring.last() {
        ring.pop();
    }
    ring.dedup();
    if ring.len() < 3 {
        return Err(MapError::new(format!(
            "{what} has a polygon ring with fewer than 3 distinct points"
        )));
    }
    Ok(ring)
}

pub(crate) fn check_finite(points: &[[f64; 2]], what: &str) -> Result<(), MapError> {
    if points
        .iter()
        .any(|point| !point[0].is_finite() || !point[1].is_finite())
    {
        return Err(MapError::new(format!(
            "{what} has a coordinate that is not a finite number"
        )));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rings_are_cleaned_and_checked() -> Result<(), MapError> {
        let ring = clean_ring(vec![[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 0.0]], "f")?;
        assert_eq!(ring, vec![[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]]);
        assert!(clean_ring(vec![[0.0, 0.0], [1.0, 0.0], [0.0, 0.0]], "f").is_err());
        assert!(clean_ring(vec![[0.0, 0.0], [f64::NAN, 0.0], [1.0, 1.0]], "f").is_err());
        Ok(())
    }

    #[test]
    fn bbox_and_tags() {
        let map = Map {
            features: vec![
                Feature {
                    tag: "b".into(),
                    parts: vec![Part::Point([2.0, -1.0])],
                    properties: BTreeMap::new(),
                },
                Feature {
                    tag: "a".into(),
                    parts: vec![Part::Line(vec![[0.0, 0.0], [1.0, 3.0]])],
                    properties: BTreeMap::new(),
                },
            ],
            frame_note: String::new(),
        };
        assert_eq!(map.bbox(), Some([0.0, -1.0, 2.0, 3.0]));
        assert_eq!(map.tags().into_iter().collect::<Vec<_>>(), ["a", "b"]);
        assert_eq!(Map::default().bbox(), None);
    }

    /// The real testbed's box CSV (shared data beside the repository, when present) loads: 25 rows minus
    /// the duplicate detections, every colour of the experiment, within a few pixels of the 3.67 m x 2.94 m field.
    #[test]
    fn the_real_testbed_csv_loads_when_present() -> Result<(), MapError> {
        let path = Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../../shared/data/coco-testbed/bounding_boxes.csv");
        if !path.is_file() {
            eprintln!("skipped: no real testbed data at {}", path.display());
            return Ok(());
        }
        let config = MapConfig {
            pixel_scale: Some([0.002989, 0.002941]),
            image_height: Some(1000.0),
            ..MapConfig::default()
        };
        let (map, _) = load(&path, &config)?;
        assert!(
            (20..=25).contains(&map.features.len()),
            "{}",
            map.features.len()
        );
        let tags: Vec<String> = map.tags().into_iter().collect();
        assert_eq!(tags, ["blue", "green", "red", "yellow"]);
        let [x0, y0, x1, y1] = map.bbox().unwrap_or_default();
        assert!(
            x0 >= 0.0 && y0 >= 0.0 && x1 <= 3.75 && y1 <= 3.0,
            "{x0} {y0} {x1} {y1}"
        );
        Ok(())
    }
}
