//! The OpenStreetMap example (`examples/urban/district.osm` and the same extract as `district.osm.pbf`,
//! tag rules in `district.toml`, rules of the district in `district.coco`) becomes a landscape with the
//! answers the constitution and the hand-made map imply:
//!
//! - inside a building, and over the pond, compliance is impossible (P below 1 %);
//! - in the courtyard of the block north-east of the road, 16 m from the walls, the drone complies (the
//!   courtyard is a hole of a multipolygon building: a reader without holes would put it inside);
//! - 17 m north of the primary road (closer than the 25 m the rules ask) it complies over the park
//!   and not beside it;
//! - far from everything it complies with the probability of the altitude band alone.
//!
//! The XML and the PBF extract must give the same map and the same landscape.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use coco_compiler::Flags;
use coco_eval::grid::Grid;
use coco_eval::landscape;
use coco_eval::map::projection::LocalTransverseMercator;
use coco_eval::map::{self, Map, MapConfig, Part};
use coco_eval::starmap::{self, SampleConfig, DEFAULT_MIN_SIGMA};
use std::path::{Path, PathBuf};

fn example(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../examples/urban")
        .join(name)
}

fn load(name: &str) -> (Map, MapConfig) {
    let config = MapConfig::from_file(&example("district.toml")).unwrap();
    map::load(&example(name), &config).unwrap()
}

fn points(map: &Map) -> Vec<[f64; 2]> {
    map.features
        .iter()
        .flat_map(|feature| feature.parts.iter().flat_map(Part::points).copied())
        .collect()
}

#[test]
fn the_xml_and_the_pbf_extract_are_the_same_map() {
    let (xml, xml_config) = load("district.osm");
    let (pbf, pbf_config) = load("district.osm.pbf");
    assert_eq!(xml_config, pbf_config);
    let tags: Vec<&str> = xml.features.iter().map(|f| f.tag.as_str()).collect();
    // Ways by id (the roads, the pond, two buildings), then the relations (the park, the courtyard block).
    assert_eq!(
        tags,
        [
            "primary_road",
            "road",
            "water",
            "building",
            "building",
            "park",
            "building"
        ]
    );
    assert_eq!(
        pbf.features.iter().map(|f| &f.tag).collect::<Vec<_>>(),
        tags
    );
    let (a, b) = (points(&xml), points(&pbf));
    assert_eq!(a.len(), b.len());
    for (p, q) in a.iter().zip(&b) {
        assert!(
            (p[0] - q[0]).abs() < 1e-6 && (p[1] - q[1]).abs() < 1e-6,
            "{p:?} {q:?}"
        );
    }
    assert_eq!(xml.features[3].properties.get("height"), Some(&12.0));
}

#[test]
fn the_district_landscape_has_the_answers_of_its_map() {
    let text = std::fs::read_to_string(example("district.coco")).unwrap();
    let sources = coco_compiler::flag_sources("district.coco", &text, &Flags::default());
    let (prepared, diagnostics) = landscape::prepare(&sources);
    let prepared = prepared.unwrap_or_else(|| panic!("district.coco: {diagnostics:?}"));

    let mut landscapes = Vec::new();
    for name in ["district.osm", "district.osm.pbf"] {
        let (map, config) = load(name);
        let grid = Grid::new(map.bbox().unwrap(), 80, 56).unwrap();
        let sample_config = SampleConfig {
            n_samples: 12,
            seed: 3,
        };
        let star_map =
            starmap::build(&map, &config, &grid, &prepared.keys, &sample_config, &|| {}).unwrap();
        let values = landscape::evaluate(&prepared, &star_map, DEFAULT_MIN_SIGMA).unwrap();
        landscapes.push((grid, config, values));
    }
    let (grid, config, values) = &landscapes[0];
    for (x, y) in values.iter().zip(&landscapes[1].2) {
        assert!(
            (x - y).abs() < 1e-9,
            "the XML and the PBF landscapes differ: {x} {y}"
        );
    }
    let [lon0, lat0] = config.origin.unwrap();
    let projection = LocalTransverseMercator::new(lon0, lat0).unwrap();
    let p_at = |lon: f64, lat: f64| {
        let cell = grid.cell_of(projection.forward([lon, lat])).unwrap();
        values[cell]
    };
    // P(30 <= altitude <= 120) for altitude ~ normal(60, 8): Phi(7.5) - Phi(-3.75).
    let altitude_band = 0.999_911_6;

    let inside_building = p_at(8.65065, 49.87045);
    assert!(
        inside_building < 0.01,
        "inside a building: {inside_building}"
    );
    let over_pond = p_at(8.65125, 49.87205);
    assert!(over_pond < 0.01, "over the pond: {over_pond}");
    let courtyard = p_at(8.6541, 49.87205);
    assert!(courtyard > 0.95, "in the courtyard: {courtyard}");
    let park_by_the_road = p_at(8.6507, 49.87148);
    assert!(
        park_by_the_road > 0.95,
        "in the park by the road: {park_by_the_road}"
    );
    let beside_the_park = p_at(8.6526, 49.87148);
    assert!(
        beside_the_park < 0.05,
        "beside the park by the road: {beside_the_park}"
    );
    let open_ground = p_at(8.6552, 49.87035);
    assert!(
        (open_ground - altitude_band).abs() < 1e-3,
        "open ground: {open_ground}"
    );
}
