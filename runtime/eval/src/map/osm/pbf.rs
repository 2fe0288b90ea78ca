//! The `.osm.pbf` format, read with the osmpbf crate into [`OsmData`]: nodes (plain and dense), ways
//! with their node references, relations with their members.
//!
//! osmpbf decodes from any reader; the file's bytes are already in memory, so it reads from a slice.
//! A damaged file is an error from the decoder. The crate converts some malformed values with an
//! `unwrap` of its own (an unknown relation member type), so the decoding runs under `catch_unwind`
//! and such a panic becomes an error too: no input may crash the toolchain.

use super::{MemberKind, OsmData, OsmMember, OsmNode, OsmRelation, OsmWay};
use crate::map::MapError;
use osmpbf::{Element, ElementReader, RelMemberType};
use std::collections::BTreeMap;

pub(super) fn parse(bytes: &[u8]) -> Result<OsmData, MapError> {
    let decoded = std::panic::catch_unwind(|| decode(bytes)).map_err(|_| {
        MapError::new("the OpenStreetMap PBF file is damaged (the decoder failed on it)")
    })?;
    decoded
        .map_err(|error| MapError::new(format!("not a readable OpenStreetMap PBF file: {error}")))
}

fn decode(bytes: &[u8]) -> Result<OsmData, osmpbf::Error> {
    let mut data = OsmData::default();
    let collect_tags = |tags: &mut dyn Iterator<Item = (&str, &str)>| -> BTreeMap<String, String> {
        tags.map(|(key, value)| (key.to_string(), value.to_string()))
            .collect()
    };
    ElementReader::new(bytes).for_each(|element| match element {
        Element::Node(node) => {
            data.nodes.insert(
                node.id(),
                OsmNode {
                    position: [node.lon(), node.lat()],
                    tags: collect_tags(&mut node.tags()),
                },
            );
        }
        Element::DenseNode(node) => {
            data.nodes.insert(
                node.id(),
                OsmNode {
                    position: [node.lon(), node.lat()],
                    tags: collect_tags(&mut node.tags()),
                },
            );
        }
        Element::Way(way) => {
            data.ways.insert(
                way.id(),
                OsmWay {
                    node_ids: way.refs().collect(),
                    tags: collect_tags(&mut way.tags()),
                },
            );
        }
        Element::Relation(relation) => {
            let members = relation
                .members()
                .map(|member| OsmMember {
                    kind: match member.member_type {
                        RelMemberType::Node => MemberKind::Node,
                        RelMemberType::Way => MemberKind::Way,
                        RelMemberType::Relation => MemberKind::Relation,
                    },
                    id: member.member_id,
                    // A role that is not UTF-8 matches no role CoCo reads.
                    role: member.role().unwrap_or_default().to_string(),
                })
                .collect();
            data.relations.insert(
                relation.id(),
                OsmRelation {
                    members,
                    tags: collect_tags(&mut relation.tags()),
                },
            );
        }
    })?;
    Ok(data)
}
