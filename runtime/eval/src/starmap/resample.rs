//! Re-sampling only what changed: a StaR Map brought up to date with an edited map re-samples the tags
//! whose geometry or uncertainty changed and keeps every other layer as it is.
//!
//! Why that is exact: the layers of a tag are computed from that tag's features alone. Copy `s` of a
//! feature is moved by the four normal deviates that stream `s` of the seed gives the feature at its index
//! in the map (every feature draws its four, whatever its tag, see `sample.rs`), and a row's statistics
//! of one relation read only the geometry of its own tag (`row_stats`). So a tag's layers are the same
//! numbers whenever, between the two maps, the tag's features are the same (same indices in the map, same
//! parts, same depth property), its uncertainty is the same, the depth property's name is the same, and
//! the grid, sample count and seed are the StaR Map's own. [`StarMap::resample_changed`] checks exactly
//! that per tag and builds the others with [`super::build`] restricted to their keys, so the result equals
//! a full re-sample of the new map bit for bit (the tests check it), at the cost of the changed tags only.
//!
//! A feature inserted or removed in the middle of the map moves the features after it to other indices,
//! so their tags are re-sampled too (still exact, merely less saved); appending keeps the others.

use super::{build, Layer, RelationKey, SampleConfig, StarMap};
use crate::map::{Feature, Map, MapConfig, MapError};
use std::collections::BTreeSet;

/// A StaR Map brought up to date, and the tags that had to be re-sampled.
#[derive(Clone, Debug, PartialEq)]
pub struct Resampled {
    pub star_map: StarMap,
    /// Sorted; the layers of every other tag are the old map's, untouched.
    pub resampled_tags: Vec<String>,
}

/// The features of `tag` with their indices in the map.
fn features_of<'a>(map: &'a Map, tag: &str) -> Vec<(usize, &'a Feature)> {
    map.features
        .iter()
        .enumerate()
        .filter(|(_, feature)| feature.tag == tag)
        .collect()
}

/// True when `tag`'s copies are the same in both maps (see the module documentation).
fn tag_unchanged(
    tag: &str,
    (old_map, old_config): (&Map, &MapConfig),
    (new_map, new_config): (&Map, &MapConfig),
) -> Result<bool, MapError> {
    if old_config.uncertainty_of(tag)? != new_config.uncertainty_of(tag)? {
        return Ok(false);
    }
    let (old_features, new_features) = (features_of(old_map, tag), features_of(new_map, tag));
    if old_features.len() != new_features.len() {
        return Ok(false);
    }
    let (old_depth, new_depth) = (old_config.depth_property(), new_config.depth_property());
    Ok(old_features
        .iter()
        .zip(&new_features)
        .all(|((old_idx, old), (new_idx, new))| {
            old_idx == new_idx
                && old.parts == new.parts
                && old.properties.get(old_depth) == new.properties.get(new_depth)
        }))
}

impl StarMap {
    /// This StaR Map (built from `old_map` and `old_config` over its own grid, sample count and seed) for
    /// `new_map` and `new_config`: the layers of the tags whose features or uncertainty changed are
    /// sampled anew, every other layer is kept. Equal bit for bit to building the new map from scratch.
    pub fn resample_changed(
        &self,
        old: (&Map, &MapConfig),
        new: (&Map, &MapConfig),
    ) -> Result<Resampled, MapError> {
        let tags: BTreeSet<&str> = self
            .layers
            .iter()
            .map(|layer| layer.key.tag.as_str())
            .collect();
        let mut changed: Vec<String> = Vec::new();
        for tag in tags {
            if !tag_unchanged(tag, old, new)? {
                changed.push(tag.to_string());
            }
        }
        let keys: Vec<RelationKey> = self
            .layers
            .iter()
            .filter(|layer| changed.contains(&layer.key.tag))
            .map(|layer| layer.key.clone())
            .collect();
        let fresh = if keys.is_empty() {
            Vec::new()
        } else {
            let (map, config) = new;
            build(
                map,
                config,
                &self.grid,
                &keys,
                &SampleConfig {
                    n_samples: self.n_samples,
                    seed: self.seed,
                },
                &|| {},
            )?
            .layers
        };
        // Both lists are sorted by key: merge, taking a re-sampled layer where there is one.
        let mut fresh = fresh.into_iter().peekable();
        let layers: Vec<Layer> = self
            .layers
            .iter()
            .map(|layer| match fresh.next_if(|f| f.key == layer.key) {
                Some(resampled) => resampled,
                None => layer.clone(),
            })
            .collect();
        Ok(Resampled {
            star_map: StarMap {
                grid: self.grid.clone(),
                n_samples: self.n_samples,
                seed: self.seed,
                layers,
            },
            resampled_tags: changed,
        })
    }
}

#[cfg(test)]
mod tests;
