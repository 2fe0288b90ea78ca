//! The `.star` file: a StaR Map saved so that repeated evaluations skip the sampling.
//!
//! Layout: the line `coco-starmap 1`, one line of JSON header (`grid`, `n_samples`, `seed`, and the
//! `layers` as `{"relation": "over", "tag": "red"}` in order), then for every layer its `n_cells` means
//! followed by its `n_cells` variances as little-endian f64, cells in grid order (`iy * n_x + ix`). Reading
//! checks the magic line, the header and that exactly the announced number of bytes follows, so a
//! truncated or foreign file is refused with a reason instead of being half read.

use super::{Layer, Relation, RelationKey, StarMap};
use crate::grid::Grid;
use serde::{Deserialize, Serialize};

const MAGIC: &[u8] = b"coco-starmap 1\n";

#[derive(Serialize, Deserialize)]
struct Header {
    grid: Grid,
    n_samples: usize,
    seed: u64,
    layers: Vec<LayerHeader>,
}

#[derive(Serialize, Deserialize)]
struct LayerHeader {
    relation: String,
    tag: String,
}

/// The bytes of a `.star` file.
pub fn to_bytes(star_map: &StarMap) -> Vec<u8> {
    let header = Header {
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
    };
    let mut bytes = MAGIC.to_vec();
    // Serialising plain structs of numbers and strings cannot fail.
    bytes.extend(serde_json::to_vec(&header).unwrap_or_default());
    bytes.push(b'\n');
    for layer in &star_map.layers {
        for value in layer.mean.iter().chain(&layer.variance) {
            bytes.extend_from_slice(&value.to_le_bytes());
        }
    }
    bytes
}

/// Reads the bytes of a `.star` file; the reason when they are not one.
pub fn from_bytes(bytes: &[u8]) -> Result<StarMap, String> {
    let rest = bytes
        .strip_prefix(MAGIC)
        .ok_or("not a StaR Map file (it does not start with `coco-starmap 1`)")?;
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
    let mut values = data
        .chunks_exact(8)
        .map(|chunk| f64::from_le_bytes(chunk.try_into().unwrap_or([0; 8])));
    let mut layers = Vec::with_capacity(header.layers.len());
    for layer in &header.layers {
        let relation = Relation::from_name(&layer.relation)
            .ok_or_else(|| format!("the StaR Map has an unknown relation `{}`", layer.relation))?;
        let mean: Vec<f64> = values.by_ref().take(n_cells).collect();
        let variance: Vec<f64> = values.by_ref().take(n_cells).collect();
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
    Ok(StarMap {
        grid,
        n_samples: header.n_samples,
        seed: header.seed,
        layers,
    })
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
        Ok(())
    }
}
