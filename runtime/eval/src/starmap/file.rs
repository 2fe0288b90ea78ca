//! The `.star` file: a StaR Map saved so that repeated evaluations skip the sampling.
//!
//! Layout: the line `coco-starmap 3`, one line of JSON header (`grid`, `n_samples`, `seed`, the `layers`
//! as `{"relation": "over", "tag": "red"}` in order, the map's `outlines` and its projection `origin` when
//! it has them, and a `checksum`), then for every layer its `n_cells` means followed by its `n_cells`
//! variances as little-endian f64, cells in grid order (`iy * n_x + ix`). The outlines (`{"tag", "closed",
//! "rings"}` per feature part, in the grid's metric frame) and the origin (the lon/lat of a lon/lat map's
//! transverse Mercator) are [`StarExtras`]: what `coco eval` needs from the map besides the layers, so a
//! landscape evaluated from a `.star` file draws the map's outlines and legend in its PNG and places its
//! GeoTIFF on Earth, as one evaluated from the map does.
//!
//! Reading refuses, with a reason, anything that is not exactly what was written: a foreign or truncated
//! file, a header whose layers were reordered or data that was changed (the checksum, FNV-1a over the
//! layer list and the data bytes, no longer matches), and values no StaR Map can hold (NaN or infinite
//! numbers, an over-probability outside [0, 1], a negative variance or distance). Files of version 2 (no
//! outlines or origin: they read with empty extras) and version 1 (no checksum either) are still read.

use super::{Layer, Relation, RelationKey, StarMap};
use crate::grid::Grid;
use crate::landscape_output::{Overlay, OverlayShape};
use serde::{Deserialize, Serialize};

const MAGIC: &[u8] = b"coco-starmap 3\n";
const MAGIC_V2: &[u8] = b"coco-starmap 2\n";
const MAGIC_V1: &[u8] = b"coco-starmap 1\n";

/// What a `.star` file keeps of its map beside the layers (version 3 on).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct StarExtras {
    /// The map's features as outlines, for the PNG.
    pub overlay: Overlay,
    /// The lon/lat origin of a lon/lat map's projection (`MapConfig::origin`), `None` for a metric map.
    pub origin: Option<[f64; 2]>,
}

#[derive(Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct OutlineHeader {
    tag: String,
    closed: bool,
    rings: Vec<Vec<[f64; 2]>>,
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct Header {
    grid: Grid,
    n_samples: usize,
    seed: u64,
    layers: Vec<LayerHeader>,
    /// Absent when empty, so a version-3 header without extras is a version-2 header.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    outlines: Vec<OutlineHeader>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    origin: Option<[f64; 2]>,
    /// FNV-1a 64 of the layer list and the data, as 16 hex digits (absent in version 1).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    checksum: Option<String>,
}

/// FNV-1a 64 over the header without its checksum (as JSON: the grid, samples, seed, the layers in
/// order, the outlines and the origin) and the data bytes: any changed number or byte, or a reordered
/// layer, changes it.
fn checksum(header: &Header, data: &[u8]) -> String {
    let unsigned = Header {
        grid: header.grid.clone(),
        n_samples: header.n_samples,
        seed: header.seed,
        layers: header
            .layers
            .iter()
            .map(|layer| LayerHeader {
                relation: layer.relation.clone(),
                tag: layer.tag.clone(),
            })
            .collect(),
        outlines: header.outlines.clone(),
        origin: header.origin,
        checksum: None,
    };
    // Serialising plain structs of numbers and strings cannot fail (a non-finite outline coordinate
    // becomes null, which reading refuses).
    let header_bytes = serde_json::to_vec(&unsigned).unwrap_or_default();
    let mut hash: u64 = 0xcbf2_9ce4_8422_2325;
    let mut feed = |bytes: &[u8]| {
        for &byte in bytes {
            hash ^= u64::from(byte);
            hash = hash.wrapping_mul(0x0000_0100_0000_01b3);
        }
    };
    feed(&header_bytes);
    feed(data);
    format!("{hash:016x}")
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct LayerHeader {
    relation: String,
    tag: String,
}

/// The bytes of a `.star` file without outlines or origin.
pub fn to_bytes(star_map: &StarMap) -> Vec<u8> {
    to_bytes_with(star_map, &StarExtras::default())
}

/// The bytes of a `.star` file that also keeps the map's outlines and origin.
pub fn to_bytes_with(star_map: &StarMap, extras: &StarExtras) -> Vec<u8> {
    let mut data = Vec::new();
    for layer in &star_map.layers {
        for value in layer.mean.iter().chain(&layer.variance) {
            data.extend_from_slice(&value.to_le_bytes());
        }
    }
    let mut header = Header {
        grid: star_map.grid.clone(),
        n_samples: star_map.n_samples,
        seed: star_map.seed,
        layers: star_map
            .layers
            .iter()
            .map(|layer| LayerHeader {
                relation: layer.key.relation.name().to_string(),
                tag: layer.key.tag.clone(),
            })
            .collect(),
        outlines: extras
            .overlay
            .shapes
            .iter()
            .map(|shape| OutlineHeader {
                tag: shape.tag.clone(),
                closed: shape.closed,
                rings: shape.rings.clone(),
            })
            .collect(),
        origin: extras.origin,
        checksum: None,
    };
    header.checksum = Some(checksum(&header, &data));
    let mut bytes = MAGIC.to_vec();
    // Serialising plain structs of numbers and strings cannot fail.
    bytes.extend(serde_json::to_vec(&header).unwrap_or_default());
    bytes.push(b'\n');
    bytes.extend(data);
    bytes
}

/// Reads the bytes of a `.star` file; the reason when they are not one.
pub fn from_bytes(bytes: &[u8]) -> Result<StarMap, String> {
    from_bytes_with(bytes).map(|(star_map, _)| star_map)
}

/// Reads the bytes of a `.star` file with its outlines and origin (empty for versions 1 and 2).
pub fn from_bytes_with(bytes: &[u8]) -> Result<(StarMap, StarExtras), String> {
    let (rest, version) = if let Some(rest) = bytes.strip_prefix(MAGIC) {
        (rest, 3)
    } else if let Some(rest) = bytes.strip_prefix(MAGIC_V2) {
        (rest, 2)
    } else if let Some(rest) = bytes.strip_prefix(MAGIC_V1) {
        (rest, 1)
    } else {
        return Err("not a StaR Map file (it does not start with `coco-starmap 3`)".to_string());
    };
    let header_len = rest
        .iter()
        .position(|&byte| byte == b'\n')
        .ok_or("the StaR Map header is cut off")?;
    let (header_bytes, data) = rest.split_at(header_len);
    let data = data.get(1..).unwrap_or(&[]);
    let header: Header = serde_json::from_slice(header_bytes)
        .map_err(|error| format!("the StaR Map header is not readable: {error}"))?;
    let grid = Grid::new(header.grid.bbox(), header.grid.n_x, header.grid.n_y)
        .map_err(|error| format!("the StaR Map grid is not valid: {error}"))?;
    let n_cells = grid.n_cells();
    let expected = header
        .layers
        .len()
        .checked_mul(n_cells)
        .and_then(|n| n.checked_mul(16));
    if expected != Some(data.len()) {
        return Err(format!(
            "the StaR Map has {} bytes of data where its header announces {} layers of {n_cells} cells",
            data.len(),
            header.layers.len()
        ));
    }
    match (&header.checksum, version) {
        (Some(written), _) if *written != checksum(&header, data) => {
            return Err(
                "the StaR Map's data does not match its checksum: the file was changed or damaged; sample it again with `coco starmap`"
                    .to_string(),
            )
        }
        (None, 2 | 3) => return Err("the StaR Map header has no checksum".to_string()),
        _ => {}
    }
    let mut values = data
        .chunks_exact(8)
        .map(|chunk| f64::from_le_bytes(chunk.try_into().unwrap_or([0; 8])));
    let mut layers = Vec::with_capacity(header.layers.len());
    for layer in &header.layers {
        let relation = Relation::from_name(&layer.relation)
            .ok_or_else(|| format!("the StaR Map has an unknown relation `{}`", layer.relation))?;
        let mean: Vec<f64> = values.by_ref().take(n_cells).collect();
        let variance: Vec<f64> = values.by_ref().take(n_cells).collect();
        let name = format!("{}(X, {})", layer.relation, layer.tag);
        check_values(&name, relation, &mean, &variance)?;
        layers.push(Layer {
            key: RelationKey {
                relation,
                tag: layer.tag.clone(),
            },
            mean,
            variance,
        });
    }
    layers.sort_by(|a, b| a.key.cmp(&b.key));
    if version < 3 && (!header.outlines.is_empty() || header.origin.is_some()) {
        return Err(format!(
            "the StaR Map header of version {version} has outlines or an origin, which only version 3 has"
        ));
    }
    let extras = StarExtras {
        overlay: Overlay {
            shapes: header
                .outlines
                .into_iter()
                .map(OutlineHeader::into_shape)
                .collect::<Result<_, _>>()?,
        },
        origin: match header.origin {
            Some([lon, lat]) => Some(
                crate::map::projection::LocalTransverseMercator::new(lon, lat)
                    .map(|projection| [projection.lon0, projection.lat0])
                    .map_err(|error| format!("the StaR Map's origin: {error}"))?,
            ),
            None => None,
        },
    };
    let star_map = StarMap {
        grid,
        n_samples: header.n_samples,
        seed: header.seed,
        layers,
    };
    Ok((star_map, extras))
}

impl OutlineHeader {
    fn into_shape(self) -> Result<OverlayShape, String> {
        let finite = self
            .rings
            .iter()
            .flatten()
            .flatten()
            .all(|value| value.is_finite());
        if !finite || self.rings.iter().any(Vec::is_empty) {
            return Err(format!(
                "the StaR Map has an outline of `{}` with an empty ring or a coordinate that is not a finite number",
                self.tag
            ));
        }
        Ok(OverlayShape {
            tag: self.tag,
            rings: self.rings,
            closed: self.closed,
        })
    }
}

/// The values a StaR Map layer can hold; the first that is not, named by layer and cell.
fn check_values(
    name: &str,
    relation: Relation,
    mean: &[f64],
    variance: &[f64],
) -> Result<(), String> {
    for (cell, (&m, &v)) in mean.iter().zip(variance).enumerate() {
        let bad_mean = match relation {
            Relation::Over => !(0.0..=1.0).contains(&m),
            Relation::Distance => !(m.is_finite() && m >= 0.0),
            Relation::Depth => !m.is_finite(),
        };
        if bad_mean || !(v.is_finite() && v >= 0.0) {
            return Err(format!(
                "the StaR Map layer `{name}` has an impossible value in cell {cell} (mean {m}, variance {v})"
            ));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_and_truncation() -> Result<(), String> {
        let grid = Grid::new([0.0, 0.0, 2.0, 1.0], 2, 1).map_err(|e| e.to_string())?;
        let star_map = StarMap {
            grid,
            n_samples: 25,
            seed: 7,
            layers: vec![
                Layer {
                    key: RelationKey {
                        relation: Relation::Over,
                        tag: "red".into(),
                    },
                    mean: vec![0.25, 1.0],
                    variance: vec![0.2, 0.0],
                },
                Layer {
                    key: RelationKey {
                        relation: Relation::Distance,
                        tag: "yellow".into(),
                    },
                    mean: vec![1.5, super::super::FAR],
                    variance: vec![0.01, 0.0],
                },
            ],
        };
        let bytes = to_bytes(&star_map);
        assert_eq!(from_bytes(&bytes)?, star_map);
        let cut = bytes.get(..bytes.len() - 3).unwrap_or(&[]);
        assert!(from_bytes(cut).is_err_and(|reason| reason.contains("bytes of data")));
        assert!(from_bytes(b"hello").is_err());
        // Every single bit flip in the data or the header is refused (or reads back unchanged).
        let mut accepted_changes = 0;
        for byte_idx in MAGIC.len()..bytes.len() {
            for bit in 0..8 {
                let mut flipped = bytes.clone();
                flipped[byte_idx] ^= 1 << bit;
                if let Ok(read) = from_bytes(&flipped) {
                    if read != star_map {
                        accepted_changes += 1;
                    }
                }
            }
        }
        assert_eq!(
            accepted_changes, 0,
            "bit flips read as a different StaR Map"
        );
        Ok(())
    }

    #[test]
    fn impossible_values_are_refused_with_their_layer_and_cell() -> Result<(), String> {
        let grid = Grid::new([0.0, 0.0, 2.0, 1.0], 2, 1).map_err(|e| e.to_string())?;
        let star_map = StarMap {
            grid,
            n_samples: 1,
            seed: 0,
            layers: vec![Layer {
                key: RelationKey {
                    relation: Relation::Over,
                    tag: "red".into(),
                },
                mean: vec![0.5, f64::NAN],
                variance: vec![0.0, 0.0],
            }],
        };
        let reason = from_bytes(&to_bytes(&star_map)).err().unwrap_or_default();
        assert!(
            reason.contains("`over(X, red)`") && reason.contains("cell 1"),
            "{reason}"
        );
        Ok(())
    }

    fn small_star_map() -> Result<StarMap, String> {
        Ok(StarMap {
            grid: Grid::new([0.0, 0.0, 2.0, 1.0], 2, 1).map_err(|e| e.to_string())?,
            n_samples: 3,
            seed: 1,
            layers: vec![Layer {
                key: RelationKey {
                    relation: Relation::Over,
                    tag: "park".into(),
                },
                mean: vec![0.5, 1.0],
                variance: vec![0.25, 0.0],
            }],
        })
    }

    #[test]
    fn outlines_and_origin_round_trip_and_are_checksummed() -> Result<(), String> {
        let star_map = small_star_map()?;
        let extras = StarExtras {
            overlay: Overlay {
                shapes: vec![
                    OverlayShape {
                        tag: "park".into(),
                        rings: vec![vec![[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]], vec![[0.2, 0.2]]],
                        closed: true,
                    },
                    OverlayShape {
                        tag: "road".into(),
                        rings: vec![vec![[0.0, 0.5], [2.0, 0.5]]],
                        closed: false,
                    },
                    // Coordinates as projection makes them: every digit of an f64 must survive JSON.
                    OverlayShape {
                        tag: "projected".into(),
                        rings: vec![(0..200)
                            .map(|k| {
                                let k = f64::from(k);
                                [
                                    (k * 0.37).sin() * 317.123_456_789,
                                    (k * 0.11).cos() * 1e-3 / 3.0,
                                ]
                            })
                            .collect()],
                        closed: true,
                    },
                ],
            },
            origin: Some([8.65, 49.87]),
        };
        let bytes = to_bytes_with(&star_map, &extras);
        assert!(bytes.starts_with(b"coco-starmap 3\n"));
        assert_eq!(from_bytes_with(&bytes)?, (star_map.clone(), extras));
        // A changed outline coordinate no longer matches the checksum.
        let header_end = bytes.iter().skip(MAGIC.len()).position(|&b| b == b'\n');
        let header_end = MAGIC.len() + header_end.ok_or("no header line")?;
        let header =
            String::from_utf8_lossy(&bytes[..header_end]).replace("[1.0,1.0]", "[1.0,1.5]");
        let mut changed = header.into_bytes();
        changed.extend_from_slice(&bytes[header_end..]);
        assert_ne!(changed, bytes);
        assert!(from_bytes(&changed).is_err_and(|reason| reason.contains("checksum")));
        // Without extras, the file reads back with none.
        let plain = to_bytes(&star_map);
        assert_eq!(from_bytes_with(&plain)?, (star_map, StarExtras::default()));
        Ok(())
    }

    /// A version-2 file, written here as the previous release wrote it (its own header struct, so the
    /// test does not lean on the current writer), still reads, with empty extras.
    #[test]
    fn version_2_files_are_read() -> Result<(), String> {
        #[derive(Serialize)]
        struct V2Header {
            grid: Grid,
            n_samples: usize,
            seed: u64,
            layers: Vec<LayerHeader>,
            #[serde(skip_serializing_if = "Option::is_none")]
            checksum: Option<String>,
        }
        let star_map = small_star_map()?;
        let data: Vec<u8> = [0.5f64, 1.0, 0.25, 0.0]
            .iter()
            .flat_map(|value| value.to_le_bytes())
            .collect();
        let mut header = V2Header {
            grid: star_map.grid.clone(),
            n_samples: 3,
            seed: 1,
            layers: vec![LayerHeader {
                relation: "over".into(),
                tag: "park".into(),
            }],
            checksum: None,
        };
        let unsigned = serde_json::to_vec(&header).map_err(|e| e.to_string())?;
        let mut hash: u64 = 0xcbf2_9ce4_8422_2325;
        for &byte in unsigned.iter().chain(&data) {
            hash ^= u64::from(byte);
            hash = hash.wrapping_mul(0x0000_0100_0000_01b3);
        }
        header.checksum = Some(format!("{hash:016x}"));
        let mut bytes = b"coco-starmap 2\n".to_vec();
        bytes.extend(serde_json::to_vec(&header).map_err(|e| e.to_string())?);
        bytes.push(b'\n');
        bytes.extend(&data);
        assert_eq!(from_bytes_with(&bytes)?, (star_map, StarExtras::default()));
        Ok(())
    }
}
