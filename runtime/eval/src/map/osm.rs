//! Reading an OpenStreetMap extract (`.osm` XML or `.osm.pbf`) into a [`Map`], with the tag mapping of
//! the map config.
//!
//! OpenStreetMap has no tags in CoCo's sense, only key=value pairs on nodes, ways and relations; the
//! config's `osm_tags` rules say which of them become which map tag:
//!
//! ```toml
//! osm_tags = [
//!     "building=* -> building",              # any value of the key
//!     "landuse=park|grass -> park",          # one of several values
//!     "leisure=park -> park",
//!     "highway=primary|trunk -> primary_road",
//!     "highway=* -> road",
//! ]
//! ```
//!
//! An element takes the tag of the first rule that matches it (so specific rules go before `*` ones);
//! an element no rule matches is not a feature. Geometry: a tagged node is a point; a tagged way is a
//! polygon when it is closed (its first and last node are the same, at least four nodes) unless it is
//! `area=no` or a `highway`/`barrier` way without `area=yes`, else a line; a tagged relation of
//! `type=multipolygon` is one polygon feature whose parts are its outer rings, each with the inner rings
//! that lie inside it. Rings are assembled from the member ways by joining ways end to end (reversing a
//! way where needed) until the ring closes; a member way may be a feature of its own when its own tags
//! match a rule. Numeric tag values (`height=12`) become the feature's numeric properties, for
//! `depth/2`. Coordinates are WGS84 longitude/latitude and are projected exactly like a lon/lat GeoJSON
//! (`projection.rs`, centred on the config's `origin` or the centre of the features' bounding box).
//!
//! The reader refuses what it cannot place: a way or relation that references a node or way the extract
//! does not contain (cut extracts need complete ways, as `osmium extract --strategy complete_ways` makes
//! them), ring members that do not close, an `osm_tags` rule that does not parse, and an extract without
//! a rule (there is no sensible default mapping from OpenStreetMap's thousands of keys).

mod pbf;
mod xml;

use super::{clean_ring, Feature, Map, MapConfig, MapError, Part};
use std::collections::BTreeMap;

/// An OpenStreetMap extract in memory, as both file formats read it: elements by id (so output order is
/// the id order, whatever order the file had).
#[derive(Default, Debug)]
pub(super) struct OsmData {
    pub(super) nodes: BTreeMap<i64, OsmNode>,
    pub(super) ways: BTreeMap<i64, OsmWay>,
    pub(super) relations: BTreeMap<i64, OsmRelation>,
}

#[derive(Debug)]
pub(super) struct OsmNode {
    /// Longitude and latitude in degrees.
    pub(super) position: [f64; 2],
    pub(super) tags: BTreeMap<String, String>,
}

#[derive(Debug)]
pub(super) struct OsmWay {
    pub(super) node_ids: Vec<i64>,
    pub(super) tags: BTreeMap<String, String>,
}

#[derive(Debug)]
pub(super) struct OsmRelation {
    pub(super) members: Vec<OsmMember>,
    pub(super) tags: BTreeMap<String, String>,
}

#[derive(Debug)]
pub(super) struct OsmMember {
    pub(super) kind: MemberKind,
    pub(super) id: i64,
    pub(super) role: String,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum MemberKind {
    Node,
    Way,
    Relation,
}

/// One `osm_tags` rule: `KEY=VALUE|VALUE... -> TAG`, or `KEY=* -> TAG` for any value.
#[derive(Clone, Debug, PartialEq)]
struct TagRule {
    key: String,
    /// `None` matches every value.
    values: Option<Vec<String>>,
    tag: String,
}

fn parse_rule(text: &str) -> Result<TagRule, MapError> {
    let bad = |why: &str| {
        MapError::new(format!(
            "osm_tags rule `{text}` {why} (write KEY=VALUE -> TAG, e.g. \"landuse=park -> park\" or \"building=* -> building\")"
        ))
    };
    let (condition, tag) = text.split_once("->").ok_or_else(|| bad("has no `->`"))?;
    let (key, values) = condition
        .split_once('=')
        .ok_or_else(|| bad("has no `=` before `->`"))?;
    let (key, values, tag) = (key.trim(), values.trim(), tag.trim());
    if key.is_empty() || values.is_empty() || tag.is_empty() {
        return Err(bad("has an empty key, value or tag"));
    }
    let values = if values == "*" {
        None
    } else {
        let values: Vec<String> = values
            .split('|')
            .map(|value| value.trim().trim_matches('"').to_string())
            .collect();
        if values.iter().any(String::is_empty) {
            return Err(bad("has an empty value between `|`"));
        }
        Some(values)
    };
    Ok(TagRule {
        key: key.trim_matches('"').to_string(),
        values,
        tag: tag.to_string(),
    })
}

/// Checks the config's rules without a map (for `MapConfig::validate`).
pub(super) fn validate_rules(rules: &[String]) -> Result<(), MapError> {
    rules.iter().try_for_each(|rule| parse_rule(rule).map(drop))
}

/// The tag of the first rule that matches `tags`.
fn tag_of(rules: &[TagRule], tags: &BTreeMap<String, String>) -> Option<String> {
    rules.iter().find_map(|rule| {
        let value = tags.get(&rule.key)?;
        let matches = match &rule.values {
            None => true,
            Some(values) => values.iter().any(|wanted| wanted == value),
        };
        matches.then(|| rule.tag.clone())
    })
}

fn numeric_tags(tags: &BTreeMap<String, String>) -> BTreeMap<String, f64> {
    tags.iter()
        .filter_map(|(key, value)| Some((key.clone(), value.trim().parse::<f64>().ok()?)))
        .filter(|(_, value)| value.is_finite())
        .collect()
}

/// Reads an `.osm` XML extract.
pub(super) fn read_xml(text: &str, config: &MapConfig) -> Result<(Map, MapConfig), MapError> {
    to_map(&xml::parse(text)?, config)
}

/// Reads an `.osm.pbf` extract.
pub(super) fn read_pbf(bytes: &[u8], config: &MapConfig) -> Result<(Map, MapConfig), MapError> {
    to_map(&pbf::parse(bytes)?, config)
}

fn to_map(data: &OsmData, given: &MapConfig) -> Result<(Map, MapConfig), MapError> {
    let mut config = given.clone();
    if config.frame.as_deref() == Some("metric") {
        return Err(MapError::new(
            "OpenStreetMap coordinates are longitude/latitude; remove `frame = \"metric\"`",
        ));
    }
    let rules = config
        .osm_tags
        .as_deref()
        .unwrap_or_default()
        .iter()
        .map(|rule| parse_rule(rule))
        .collect::<Result<Vec<_>, _>>()?;
    if rules.is_empty() {
        return Err(MapError::new(
            "an OpenStreetMap extract needs `osm_tags` rules in the map config (--map-config), e.g. osm_tags = [\"building=* -> building\", \"leisure=park -> park\"]",
        ));
    }
    let mut map = Map::default();
    for (id, node) in &data.nodes {
        if let Some(tag) = tag_of(&rules, &node.tags) {
            let what = format!("node {id}");
            super::check_finite(&[node.position], &what)?;
            map.features.push(Feature {
                tag,
                parts: vec![Part::Point(node.position)],
                properties: numeric_tags(&node.tags),
            });
        }
    }
    for (id, way) in &data.ways {
        if let Some(tag) = tag_of(&rules, &way.tags) {
            map.features.push(Feature {
                tag,
                parts: vec![way_part(data, *id, way)?],
                properties: numeric_tags(&way.tags),
            });
        }
    }
    for (id, relation) in &data.relations {
        if relation.tags.get("type").map(String::as_str) != Some("multipolygon") {
            continue;
        }
        if let Some(tag) = tag_of(&rules, &relation.tags) {
            map.features.push(Feature {
                tag,
                parts: multipolygon_parts(data, *id, relation)?,
                properties: numeric_tags(&relation.tags),
            });
        }
    }
    config.origin = Some(super::geojson::project_lonlat(&mut map, &config)?);
    Ok((map, config))
}

/// The positions of a list of node ids; an id the extract lacks is an error naming both.
fn positions(data: &OsmData, what: &str, node_ids: &[i64]) -> Result<Vec<[f64; 2]>, MapError> {
    node_ids
        .iter()
        .map(|node_id| {
            data.nodes.get(node_id).map(|node| node.position).ok_or_else(|| {
                MapError::new(format!(
                    "{what} references node {node_id}, which the extract does not contain (extract with complete ways, e.g. osmium extract --strategy complete_ways)"
                ))
            })
        })
        .collect()
}

fn is_area(way: &OsmWay) -> bool {
    let closed = way.node_ids.len() >= 4 && way.node_ids.first() == way.node_ids.last();
    let area = way.tags.get("area").map(String::as_str);
    let linear_key = way.tags.contains_key("highway") || way.tags.contains_key("barrier");
    closed && area != Some("no") && (area == Some("yes") || !linear_key)
}

fn way_part(data: &OsmData, id: i64, way: &OsmWay) -> Result<Part, MapError> {
    let what = format!("way {id}");
    let points = positions(data, &what, &way.node_ids)?;
    if is_area(way) {
        return Ok(Part::Polygon(vec![clean_ring(points, &what)?]));
    }
    super::check_finite(&points, &what)?;
    let mut line = points;
    line.dedup();
    match line.as_slice() {
        [] => Err(MapError::new(format!("{what} has no nodes"))),
        [point] => Ok(Part::Point(*point)),
        _ => Ok(Part::Line(line)),
    }
}

/// Joins ways (node id lists) end to end into closed rings.
fn assemble_rings(what: &str, mut pieces: Vec<Vec<i64>>) -> Result<Vec<Vec<i64>>, MapError> {
    let mut rings = Vec::new();
    while let Some(mut ring) = pieces.pop() {
        while ring.first() != ring.last() || ring.len() < 4 {
            let Some(&end) = ring.last() else { break };
            let next = pieces
                .iter()
                .position(|piece| piece.first() == Some(&end) || piece.last() == Some(&end));
            let Some(next) = next else {
                return Err(MapError::new(format!(
                    "{what}: its member ways do not close into a ring (the ring is open at node {end})"
                )));
            };
            let mut piece = pieces.swap_remove(next);
            if piece.first() != Some(&end) {
                piece.reverse();
            }
            ring.extend(piece.into_iter().skip(1));
        }
        rings.push(ring);
    }
    // Deterministic order whatever the member order: by the smallest node id of the ring.
    rings.sort_by_key(|ring| ring.iter().min().copied());
    Ok(rings)
}

/// Even-odd test: is `point` inside the closed `ring`?
fn ring_contains(ring: &[[f64; 2]], point: [f64; 2]) -> bool {
    let mut inside = false;
    let mut previous = match ring.last() {
        Some(last) => *last,
        None => return false,
    };
    for &current in ring {
        let crosses = (current[1] > point[1]) != (previous[1] > point[1]);
        if crosses {
            let x_at = current[0]
                + (point[1] - current[1]) * (previous[0] - current[0]) / (previous[1] - current[1]);
            if point[0] < x_at {
                inside = !inside;
            }
        }
        previous = current;
    }
    inside
}

fn multipolygon_parts(
    data: &OsmData,
    id: i64,
    relation: &OsmRelation,
) -> Result<Vec<Part>, MapError> {
    let what = format!("multipolygon relation {id}");
    let mut outer_pieces = Vec::new();
    let mut inner_pieces = Vec::new();
    for member in &relation.members {
        if member.kind != MemberKind::Way {
            continue;
        }
        let way = data.ways.get(&member.id).ok_or_else(|| {
            MapError::new(format!(
                "{what} references way {}, which the extract does not contain",
                member.id
            ))
        })?;
        match member.role.as_str() {
            "inner" => inner_pieces.push(way.node_ids.clone()),
            // An empty role is an outer ring by the OpenStreetMap convention of old data.
            _ => outer_pieces.push(way.node_ids.clone()),
        }
    }
    if outer_pieces.is_empty() {
        return Err(MapError::new(format!("{what} has no outer way")));
    }
    let to_points = |ring: Vec<i64>| -> Result<Vec<[f64; 2]>, MapError> {
        clean_ring(positions(data, &what, &ring)?, &what)
    };
    let mut polygons: Vec<Vec<Vec<[f64; 2]>>> = assemble_rings(&what, outer_pieces)?
        .into_iter()
        .map(|ring| to_points(ring).map(|ring| vec![ring]))
        .collect::<Result<_, _>>()?;
    for inner in assemble_rings(&what, inner_pieces)? {
        let inner = to_points(inner)?;
        let probe = inner[0];
        let owner = polygons
            .iter_mut()
            .find(|polygon| ring_contains(&polygon[0], probe))
            .ok_or_else(|| {
                MapError::new(format!(
                    "{what} has an inner ring that lies in none of its outer rings"
                ))
            })?;
        owner.push(inner);
    }
    Ok(polygons.into_iter().map(Part::Polygon).collect())
}

#[cfg(test)]
mod tests;
