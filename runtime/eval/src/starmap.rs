//! StaR Maps (statistical relational maps): the per-cell statistics of spatial relations over randomly
//! transformed copies of an uncertain map.
//!
//! [`build`] draws `n_samples` copies of the map ([`sample`]: every feature moved by its tag's random
//! transform, seeded), evaluates the deterministic relations on every copy at every grid cell centre
//! ([`raster`]) and keeps the mean and the unbiased sample variance per cell (Welford's update, copies in
//! index order). Only the requested [`RelationKey`]s are computed. `over(X, Tag)` is the fraction of copies
//! in which the centre lies inside a polygon of the tag; `distance(X, Tag)` and `depth(X, Tag)` become
//! normals `N(mean, max(sqrt(variance), min_sigma))`, the floor keeping sigma positive where every copy
//! agrees. A tag that the map does not have gives over = 0, distance = [`FAR`] and depth = 0.
//!
//! The copies are drawn first (in parallel over copies), then the rows of the grid are evaluated in
//! parallel; each row walks the copies in order, so the result is bit-for-bit the same for every thread
//! count. A StaR Map can be written to bytes and read back ([`file`]) so repeated evaluations skip the
//! sampling.

mod buckets;
pub mod file;
mod raster;
mod resample;
mod row_bands;
mod sample;

pub use resample::Resampled;

use crate::grid::Grid;
use crate::map::{Map, MapConfig, MapError};
use rayon::prelude::*;
use std::collections::BTreeSet;
use std::fmt;

/// The distance mean of a tag that is not on the map: far beyond any threshold, yet finite, so a
/// comparison `distance(X, T) > d` evaluates to 1 rather than to the NaN of `inf - inf`.
pub const FAR: f64 = 1.0e12;

/// The default floor on the sigma of a normal relation (metres).
pub const DEFAULT_MIN_SIGMA: f64 = 1.0e-3;

/// The map relations are the compiler's typed builtins (`coco_compiler::MapRelation`).
pub use coco_compiler::MapRelation as Relation;

/// One relation of one tag: `distance(X, yellow)`.
#[derive(Clone, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct RelationKey {
    pub relation: Relation,
    pub tag: String,
}

impl fmt::Display for RelationKey {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}(X, {})", self.relation.name(), self.tag)
    }
}

/// The per-cell statistics of one relation.
#[derive(Clone, Debug, PartialEq)]
pub struct Layer {
    pub key: RelationKey,
    pub mean: Vec<f64>,
    pub variance: Vec<f64>,
}

#[derive(Clone, Debug, PartialEq)]
pub struct StarMap {
    pub grid: Grid,
    pub n_samples: usize,
    pub seed: u64,
    /// Sorted by key.
    pub layers: Vec<Layer>,
}

/// How many copies to draw, and from which seed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SampleConfig {
    pub n_samples: usize,
    pub seed: u64,
}

impl StarMap {
    pub fn layer(&self, key: &RelationKey) -> Option<&Layer> {
        self.layers
            .binary_search_by(|layer| layer.key.cmp(key))
            .ok()
            .and_then(|idx| self.layers.get(idx))
    }
}

impl StarMap {
    /// The rows `rows` of this StaR Map as a StaR Map over [`Grid::row_band`] (a tile of a saved map).
    pub fn row_band(&self, rows: std::ops::Range<usize>) -> Option<StarMap> {
        let grid = self.grid.row_band(rows.clone())?;
        let cells = rows.start * self.grid.n_x..rows.end * self.grid.n_x;
        let layers = self
            .layers
            .iter()
            .map(|layer| {
                Some(Layer {
                    key: layer.key.clone(),
                    mean: layer.mean.get(cells.clone())?.to_vec(),
                    variance: layer.variance.get(cells.clone())?.to_vec(),
                })
            })
            .collect::<Option<Vec<Layer>>>()?;
        Some(StarMap {
            grid,
            n_samples: self.n_samples,
            seed: self.seed,
            layers,
        })
    }
}

impl Layer {
    /// `max(sqrt(variance), min_sigma)` per cell.
    pub fn sigma(&self, min_sigma: f64) -> Vec<f64> {
        self.variance
            .iter()
            .map(|variance| variance.max(0.0).sqrt().max(min_sigma))
            .collect()
    }
}

/// Every relation of every tag (depth only where a feature has the depth property).
pub fn all_keys(map: &Map, config: &MapConfig) -> Vec<RelationKey> {
    let mut keys = Vec::new();
    for tag in map.tags() {
        keys.push(RelationKey {
            relation: Relation::Over,
            tag: tag.clone(),
        });
        keys.push(RelationKey {
            relation: Relation::Distance,
            tag: tag.clone(),
        });
        let has_depth = map.features.iter().any(|feature| {
            feature.tag == tag && feature.properties.contains_key(config.depth_property())
        });
        if has_depth {
            keys.push(RelationKey {
                relation: Relation::Depth,
                tag,
            });
        }
    }
    keys
}

/// Builds the StaR Map of `keys` over `grid`; `on_row` is called once per finished grid row (progress).
pub fn build(
    map: &Map,
    config: &MapConfig,
    grid: &Grid,
    keys: &[RelationKey],
    sample_config: &SampleConfig,
    on_row: &(dyn Fn() + Sync),
) -> Result<StarMap, MapError> {
    build_rows(map, config, grid, 0..grid.n_y, keys, sample_config, on_row)
}

/// The StaR Map of the rows `rows` of `grid` only (a tile of `coco eval --tile`), over
/// [`Grid::row_band`]. The copies depend on the seed and the copy index alone and every row is computed
/// from the full grid's cell centres, so the tiles of a grid, stacked, equal [`build`] bit for bit.
pub fn build_rows(
    map: &Map,
    config: &MapConfig,
    grid: &Grid,
    rows: std::ops::Range<usize>,
    keys: &[RelationKey],
    sample_config: &SampleConfig,
    on_row: &(dyn Fn() + Sync),
) -> Result<StarMap, MapError> {
    let Some(band) = grid.row_band(rows.clone()) else {
        return Err(MapError::new(format!(
            "rows {}..{} are not a band of a grid of {} rows",
            rows.start, rows.end, grid.n_y
        )));
    };
    if sample_config.n_samples == 0 {
        return Err(MapError::new("a StaR Map needs at least one sample"));
    }
    let keys: Vec<RelationKey> = keys
        .iter()
        .cloned()
        .collect::<BTreeSet<_>>()
        .into_iter()
        .collect();
    let tags: Vec<String> = keys
        .iter()
        .map(|key| key.tag.clone())
        .collect::<BTreeSet<_>>()
        .into_iter()
        .collect();
    let sampler = sample::Sampler::new(map, config, &tags)?;
    let distances: Vec<bool> = tags
        .iter()
        .map(|tag| {
            keys.iter()
                .any(|key| key.tag == *tag && key.relation == Relation::Distance)
        })
        .collect();
    let copies: Vec<Vec<raster::TagGeometry>> = (0..sample_config.n_samples as u64)
        .into_par_iter()
        .map(|sample_idx| {
            let features = sampler.sample(sample_config.seed, sample_idx);
            (0..tags.len())
                .map(|tag| raster::TagGeometry::new(&features, tag, distances[tag]))
                .collect()
        })
        .collect();
    let tag_of_key: Vec<usize> = keys
        .iter()
        .map(|key| tags.iter().position(|tag| *tag == key.tag).unwrap_or(0))
        .collect();
    let n_cells = band.n_cells();
    let mut layers: Vec<Layer> = keys
        .iter()
        .map(|key| Layer {
            key: key.clone(),
            mean: Vec::with_capacity(n_cells),
            variance: Vec::with_capacity(n_cells),
        })
        .collect();
    let n = sample_config.n_samples;
    // The rows are computed in parallel a block at a time and appended to the layers, so the row
    // statistics in flight are one block's (at most BLOCK_CELLS cells), not a second copy of the map.
    let rows: Vec<usize> = rows.collect();
    for block in rows.chunks(rows_per_block(grid.n_x)) {
        let stats: Vec<Vec<RowStats>> = block
            .par_iter()
            .map(|&iy| {
                let stats = row_stats(grid, iy, &keys, &tag_of_key, tags.len(), &copies);
                on_row();
                stats
            })
            .collect();
        for row in stats {
            for (layer, stats) in layers.iter_mut().zip(row) {
                layer.mean.extend_from_slice(&stats.mean);
                layer.variance.extend(stats.m2.iter().map(|m2| {
                    if n > 1 {
                        m2 / (n - 1) as f64
                    } else {
                        0.0
                    }
                }));
            }
        }
    }
    Ok(StarMap {
        grid: band,
        n_samples: n,
        seed: sample_config.seed,
        layers,
    })
}

/// The cells of the rows [`build_rows`] computes at once (2^20: 16 MiB of statistics per relation).
const BLOCK_CELLS: usize = 1 << 20;

/// Whole rows of `n_x` cells per block: as many as [`BLOCK_CELLS`] holds, at least one.
fn rows_per_block(n_x: usize) -> usize {
    (BLOCK_CELLS / n_x.max(1)).max(1)
}

/// Running mean and sum of squared deviations of one relation along one row.
struct RowStats {
    mean: Vec<f64>,
    m2: Vec<f64>,
}

fn row_stats(
    grid: &Grid,
    iy: usize,
    keys: &[RelationKey],
    tag_of_key: &[usize],
    n_tags: usize,
    copies: &[Vec<raster::TagGeometry>],
) -> Vec<RowStats> {
    let n_x = grid.n_x;
    let mut stats: Vec<RowStats> = keys
        .iter()
        .map(|_| RowStats {
            mean: vec![0.0; n_x],
            m2: vec![0.0; n_x],
        })
        .collect();
    let wants = |tag: usize, relation: Relation| {
        keys.iter()
            .zip(tag_of_key)
            .any(|(key, &t)| t == tag && key.relation == relation)
    };
    let wants_depth: Vec<bool> = (0..n_tags).map(|t| wants(t, Relation::Depth)).collect();
    let wants_distance: Vec<bool> = (0..n_tags).map(|t| wants(t, Relation::Distance)).collect();
    let mut inside = vec![vec![false; n_x]; n_tags];
    let mut depth = vec![vec![0.0; n_x]; n_tags];
    let mut distance = vec![vec![0.0; n_x]; n_tags];
    let mut over = vec![0.0; n_x];
    let mut crossings = Vec::new();
    for (copy_idx, copy) in copies.iter().enumerate() {
        for (tag, geometry) in copy.iter().enumerate() {
            let (Some(inside), Some(depth), Some(distance)) = (
                inside.get_mut(tag),
                depth.get_mut(tag),
                distance.get_mut(tag),
            ) else {
                continue;
            };
            let depth_out = wants_depth.get(tag).copied().unwrap_or(false);
            geometry.fill_row(
                grid,
                iy,
                inside,
                depth_out.then_some(depth.as_mut_slice()),
                &mut crossings,
            );
            if wants_distance.get(tag).copied().unwrap_or(false) {
                if geometry.is_empty() {
                    distance.fill(FAR);
                } else {
                    geometry.distance_row(grid, iy, inside, distance);
                }
            }
        }
        let count = (copy_idx + 1) as f64;
        for ((key, &tag), stat) in keys.iter().zip(tag_of_key).zip(&mut stats) {
            let values: &[f64] = match key.relation {
                Relation::Over => {
                    for (value, &is_inside) in
                        over.iter_mut().zip(inside.get(tag).into_iter().flatten())
                    {
                        *value = if is_inside { 1.0 } else { 0.0 };
                    }
                    &over
                }
                Relation::Distance => distance.get(tag).map_or(&[], Vec::as_slice),
                Relation::Depth => depth.get(tag).map_or(&[], Vec::as_slice),
            };
            for ((mean, m2), &value) in stat.mean.iter_mut().zip(&mut stat.m2).zip(values) {
                let delta = value - *mean;
                *mean += delta / count;
                *m2 += delta * (value - *mean);
            }
        }
    }
    stats
}

/// The peak bytes [`build_rows`] holds for `n_cells` cells, estimated before anything is allocated (so
/// the command line can refuse a StaR Map the machine cannot hold): every sampled copy keeps each vertex
/// of the tags it reads as geometry, an R-tree entry and a structure-of-arrays segment (about 200 bytes,
/// plus a few hundred per feature), and the statistics are a mean and a variance per cell and relation,
/// plus those of the block of rows being computed (at most [`BLOCK_CELLS`] cells; a single row longer
/// than that, a grid over a million cells wide, is a block of its own and held twice).
pub fn estimated_bytes(map: &Map, keys: &[RelationKey], n_cells: usize, n_samples: usize) -> usize {
    let tags: BTreeSet<&str> = keys.iter().map(|key| key.tag.as_str()).collect();
    let vertices = |part: &crate::map::Part| match part {
        crate::map::Part::Polygon(rings) => rings.iter().map(Vec::len).sum(),
        crate::map::Part::Line(points) => points.len(),
        crate::map::Part::Point(_) => 1,
    };
    let per_copy: usize = map
        .features
        .iter()
        .filter(|feature| tags.contains(feature.tag.as_str()))
        .map(|feature| 320 + 200 * feature.parts.iter().map(vertices).sum::<usize>())
        .sum::<usize>()
        + 256 * tags.len();
    let statistics = n_cells
        .saturating_add(n_cells.min(BLOCK_CELLS))
        .saturating_mul(keys.len())
        .saturating_mul(2 * 8);
    per_copy
        .saturating_mul(n_samples)
        .saturating_add(statistics)
}

#[cfg(test)]
mod tests;
