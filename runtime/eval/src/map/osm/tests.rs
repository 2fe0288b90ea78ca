//! Unit tests of the OpenStreetMap reader: rules, way geometry, multipolygon assembly, errors.

use super::*;

const RULES: &[&str] = &[
    "leisure=park -> park",
    "building=* -> building",
    "highway=primary|trunk -> primary_road",
    "highway=* -> road",
];

fn config() -> MapConfig {
    MapConfig {
        osm_tags: Some(RULES.iter().map(|rule| rule.to_string()).collect()),
        ..MapConfig::default()
    }
}

/// A square park (ways 10 and 11 joined, the second reversed) with a square hole (way 12), a closed
/// building way, a primary road and a residential road, and an untagged node.
const EXTRACT: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<osm version="0.6" generator="hand">
  <bounds minlat="49.0" minlon="8.0" maxlat="49.01" maxlon="8.01"/>
  <node id="1" lat="49.000" lon="8.000"/>
  <node id="2" lat="49.000" lon="8.010"/>
  <node id="3" lat="49.010" lon="8.010"/>
  <node id="4" lat="49.010" lon="8.000"/>
  <node id="5" lat="49.004" lon="8.004"/>
  <node id="6" lat="49.004" lon="8.006"/>
  <node id="7" lat="49.006" lon="8.006"/>
  <node id="8" lat="49.006" lon="8.004"/>
  <node id="20" lat="49.001" lon="8.001"><tag k="building" v="yes"/><tag k="height" v="12.5"/></node>
  <way id="10"><nd ref="1"/><nd ref="2"/><nd ref="3"/></way>
  <way id="11"><nd ref="1"/><nd ref="4"/><nd ref="3"/></way>
  <way id="12"><nd ref="5"/><nd ref="6"/><nd ref="7"/><nd ref="8"/><nd ref="5"/></way>
  <way id="13"><nd ref="5"/><nd ref="6"/><nd ref="7"/><nd ref="5"/><tag k="building" v="house"/></way>
  <way id="14"><nd ref="1"/><nd ref="2"/><tag k="highway" v="primary"/></way>
  <way id="15"><nd ref="1"/><nd ref="4"/><nd ref="1"/><tag k="highway" v="residential"/></way>
  <relation id="30">
    <member type="way" ref="10" role="outer"/>
    <member type="way" ref="12" role="inner"/>
    <member type="way" ref="11" role="outer"/>
    <tag k="type" v="multipolygon"/><tag k="leisure" v="park"/>
  </relation>
</osm>"#;

#[test]
fn rules_parse_and_match_in_order() -> Result<(), MapError> {
    let rules: Vec<TagRule> = RULES
        .iter()
        .map(|rule| parse_rule(rule))
        .collect::<Result<_, _>>()?;
    assert_eq!(
        rules[2],
        TagRule {
            key: "highway".into(),
            values: Some(vec!["primary".into(), "trunk".into()]),
            tag: "primary_road".into()
        }
    );
    let tags = |pairs: &[(&str, &str)]| -> BTreeMap<String, String> {
        pairs
            .iter()
            .map(|(k, v)| (k.to_string(), v.to_string()))
            .collect()
    };
    assert_eq!(
        tag_of(&rules, &tags(&[("highway", "trunk")])).as_deref(),
        Some("primary_road")
    );
    assert_eq!(
        tag_of(&rules, &tags(&[("highway", "service")])).as_deref(),
        Some("road")
    );
    assert_eq!(tag_of(&rules, &tags(&[("amenity", "bench")])), None);
    for bad in [
        "building",
        "building=* building",
        "=x -> y",
        "a=b|| -> c",
        "a=b -> ",
    ] {
        assert!(parse_rule(bad).is_err(), "{bad}");
    }
    Ok(())
}

#[test]
fn reads_points_polygons_lines_and_a_multipolygon_with_a_hole() -> Result<(), MapError> {
    let (map, config) = read_xml(EXTRACT, &config())?;
    // Node 20, ways 13 (building), 14 (primary), 15 (a closed highway stays a line), relation 30.
    let summary: Vec<(&str, usize, &str)> = map
        .features
        .iter()
        .map(|feature| {
            let kind = match &feature.parts[0] {
                Part::Point(_) => "point",
                Part::Line(_) => "line",
                Part::Polygon(_) => "polygon",
            };
            (feature.tag.as_str(), feature.parts.len(), kind)
        })
        .collect();
    assert_eq!(
        summary,
        [
            ("building", 1, "point"),
            ("building", 1, "polygon"),
            ("primary_road", 1, "line"),
            ("road", 1, "line"),
            ("park", 1, "polygon"),
        ]
    );
    assert_eq!(map.features[0].properties.get("height"), Some(&12.5));
    let Part::Polygon(rings) = &map.features[4].parts[0] else {
        return Err(MapError::new("the park is not a polygon"));
    };
    assert_eq!(rings.len(), 2, "an outer ring and its hole");
    assert_eq!(rings[0].len(), 4);
    assert_eq!(rings[1].len(), 4);
    // Projected around the centre of the features (8.005, 49.005): the outer ring spans about
    // 731 m east-west (0.01 degrees at 49 N) and 1112 m north-south.
    let [lon0, lat0] = config.origin.unwrap_or_default();
    assert!((lon0 - 8.005).abs() < 1e-12 && (lat0 - 49.005).abs() < 1e-12);
    let [x0, y0, x1, y1] = crate::map::bbox_of(rings[0].iter()).unwrap_or_default();
    assert!((x1 - x0 - 731.0).abs() < 1.5, "{}", x1 - x0);
    assert!((y1 - y0 - 1112.0).abs() < 1.5, "{}", y1 - y0);
    // The hole lies in the middle of the park.
    let [hx0, hy0, hx1, hy1] = crate::map::bbox_of(rings[1].iter()).unwrap_or_default();
    assert!(hx0 > x0 && hx1 < x1 && hy0 > y0 && hy1 < y1);
    assert!(ring_contains(
        &rings[0],
        [0.5 * (hx0 + hx1), 0.5 * (hy0 + hy1)]
    ));
    Ok(())
}

#[test]
fn bad_extracts_say_what_is_wrong() {
    let message = |text: &str, config: &MapConfig| {
        read_xml(text, config)
            .err()
            .map(|error| error.message)
            .unwrap_or_default()
    };
    assert!(message(EXTRACT, &MapConfig::default()).contains("needs `osm_tags`"));
    let metric = MapConfig {
        frame: Some("metric".into()),
        ..config()
    };
    assert!(message(EXTRACT, &metric).contains("longitude/latitude"));
    assert!(
        message("<osm><node id=\"1\" lat=\"x\" lon=\"1\"/></osm>", &config())
            .contains("<node> on line 1 has no numeric `lat`")
    );
    assert!(message("<gpx/>", &config()).contains("not <osm>"));
    assert!(message("<osm>", &config()).contains("not valid OpenStreetMap XML"));
    let dangling =
        r#"<osm><way id="5"><nd ref="99"/><nd ref="98"/><tag k="highway" v="x"/></way></osm>"#;
    assert!(message(dangling, &config()).contains("way 5 references node 99"));
    let open = EXTRACT.replace(r#"<member type="way" ref="11" role="outer"/>"#, "");
    assert!(message(&open, &config()).contains("do not close into a ring"));
}

#[test]
fn member_order_does_not_change_the_map() -> Result<(), MapError> {
    let reordered = EXTRACT.replace(
        r#"    <member type="way" ref="10" role="outer"/>
    <member type="way" ref="12" role="inner"/>
    <member type="way" ref="11" role="outer"/>"#,
        r#"    <member type="way" ref="11" role="outer"/>
    <member type="way" ref="10" role="outer"/>
    <member type="way" ref="12" role="inner"/>"#,
    );
    assert_ne!(reordered, EXTRACT);
    let (a, _) = read_xml(EXTRACT, &config())?;
    let (b, _) = read_xml(&reordered, &config())?;
    let area = |map: &Map| match &map.features[4].parts[0] {
        Part::Polygon(rings) => rings.iter().map(|ring| signed_area(ring).abs()).collect(),
        _ => Vec::new(),
    };
    assert_eq!(area(&a).len(), 2);
    let (area_a, area_b) = (area(&a), area(&b));
    for (x, y) in area_a.iter().zip(&area_b) {
        assert!((x - y).abs() < 1e-6 * x, "{area_a:?} {area_b:?}");
    }
    Ok(())
}

fn signed_area(ring: &[[f64; 2]]) -> f64 {
    let n = ring.len();
    (0..n)
        .map(|i| {
            let (p, q) = (ring[i], ring[(i + 1) % n]);
            p[0] * q[1] - q[0] * p[1]
        })
        .sum::<f64>()
        / 2.0
}
