//! The `.osm` XML format (OSM API 0.6): `<osm>` holding `<node id lat lon>`, `<way id>` with `<nd ref>`,
//! and `<relation id>` with `<member type ref role>`, each with `<tag k v>` children, read with
//! roxmltree into [`OsmData`]. Elements other than these three (bounds, changesets, notes) are skipped;
//! a missing or malformed id, coordinate or reference is an error naming the element and its line.

use super::{MemberKind, OsmData, OsmMember, OsmNode, OsmRelation, OsmWay};
use crate::map::MapError;
use std::collections::BTreeMap;

pub(super) fn parse(text: &str) -> Result<OsmData, MapError> {
    let document = roxmltree::Document::parse(text)
        .map_err(|error| MapError::new(format!("not valid OpenStreetMap XML: {error}")))?;
    let root = document.root_element();
    if root.tag_name().name() != "osm" {
        return Err(MapError::new(format!(
            "not an OpenStreetMap extract: the root element is <{}>, not <osm>",
            root.tag_name().name()
        )));
    }
    let mut data = OsmData::default();
    for element in root.children().filter(roxmltree::Node::is_element) {
        let line = document.text_pos_at(element.range().start).row;
        let name = element.tag_name().name();
        let what = || format!("<{name}> on line {line}");
        let number = |attribute: &str| -> Result<f64, MapError> {
            element
                .attribute(attribute)
                .and_then(|value| value.trim().parse::<f64>().ok())
                .ok_or_else(|| MapError::new(format!("{} has no numeric `{attribute}`", what())))
        };
        let id = |node: roxmltree::Node, attribute: &str| -> Result<i64, MapError> {
            node.attribute(attribute)
                .and_then(|value| value.trim().parse::<i64>().ok())
                .ok_or_else(|| {
                    MapError::new(format!(
                        "<{}> on line {} has no integer `{attribute}`",
                        node.tag_name().name(),
                        document.text_pos_at(node.range().start).row
                    ))
                })
        };
        match name {
            "node" => {
                let position = [number("lon")?, number("lat")?];
                data.nodes.insert(
                    id(element, "id")?,
                    OsmNode {
                        position,
                        tags: tags(element),
                    },
                );
            }
            "way" => {
                let node_ids = children(element, "nd")
                    .map(|nd| id(nd, "ref"))
                    .collect::<Result<Vec<_>, _>>()?;
                data.ways.insert(
                    id(element, "id")?,
                    OsmWay {
                        node_ids,
                        tags: tags(element),
                    },
                );
            }
            "relation" => {
                let members = children(element, "member")
                    .map(|member| {
                        let kind = match member.attribute("type") {
                            Some("node") => MemberKind::Node,
                            Some("way") => MemberKind::Way,
                            Some("relation") => MemberKind::Relation,
                            other => {
                                return Err(MapError::new(format!(
                                "<member> on line {} has type {other:?}, not node, way or relation",
                                document.text_pos_at(member.range().start).row
                            )))
                            }
                        };
                        Ok(OsmMember {
                            kind,
                            id: id(member, "ref")?,
                            role: member.attribute("role").unwrap_or_default().to_string(),
                        })
                    })
                    .collect::<Result<Vec<_>, _>>()?;
                data.relations.insert(
                    id(element, "id")?,
                    OsmRelation {
                        members,
                        tags: tags(element),
                    },
                );
            }
            _ => {}
        }
    }
    Ok(data)
}

fn children<'a, 'input>(
    element: roxmltree::Node<'a, 'input>,
    name: &'static str,
) -> impl Iterator<Item = roxmltree::Node<'a, 'input>> {
    element
        .children()
        .filter(move |child| child.is_element() && child.tag_name().name() == name)
}

fn tags(element: roxmltree::Node) -> BTreeMap<String, String> {
    children(element, "tag")
        .filter_map(|tag| {
            Some((
                tag.attribute("k")?.to_string(),
                tag.attribute("v")?.to_string(),
            ))
        })
        .collect()
}
