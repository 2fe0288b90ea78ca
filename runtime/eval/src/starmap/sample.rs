//! Drawing one randomly transformed copy of a map.
//!
//! Every feature of copy `s` moves by its own random rigid-ish transform about the centre `c` of its
//! bounding box: `p' = c + k R(θ) (p - c) + L z`, with `z ~ N(0, I)` in 2D, `L` the Cholesky factor of the
//! tag's translation covariance, `θ ~ N(0, σ_rot²)` and `k = 1 + σ_scale * N(0, 1)`. The random numbers of
//! copy `s` come from a ChaCha8 stream `s` of the seed, drawn for every feature in map order whatever the
//! program asks for, so a copy is the same for every program, thread count and order of evaluation.
//! Normal deviates are made by the Box-Muller transform from two uniforms.

use crate::map::{Map, MapConfig, MapError, Part, Uncertainty};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::collections::BTreeMap;

/// One feature of one sampled copy: its tag index and moved geometry, and its depth property (if any).
#[derive(Clone, Debug, PartialEq)]
pub struct SampledFeature {
    pub tag: usize,
    pub parts: Vec<Part>,
    pub depth: Option<f64>,
}

/// Per-tag uncertainties, validated once, indexed like `tags`.
pub struct Sampler<'a> {
    map: &'a Map,
    tag_index: BTreeMap<String, usize>,
    uncertainty: Vec<Uncertainty>,
    depth_property: String,
}

impl<'a> Sampler<'a> {
    /// Validates the uncertainty of every tag of the map; `tags` are the map's tags in a fixed order.
    pub fn new(map: &'a Map, config: &MapConfig, tags: &[String]) -> Result<Sampler<'a>, MapError> {
        let uncertainty = tags
            .iter()
            .map(|tag| config.uncertainty_of(tag))
            .collect::<Result<Vec<_>, _>>()?;
        Ok(Sampler {
            map,
            tag_index: tags
                .iter()
                .enumerate()
                .map(|(idx, tag)| (tag.clone(), idx))
                .collect(),
            uncertainty,
            depth_property: config.depth_property().to_string(),
        })
    }

    /// Copy `sample_idx` of the map under `seed`.
    pub fn sample(&self, seed: u64, sample_idx: u64) -> Vec<SampledFeature> {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        rng.set_stream(sample_idx);
        let mut features = Vec::with_capacity(self.map.features.len());
        for feature in &self.map.features {
            let z = [
                normal(&mut rng),
                normal(&mut rng),
                normal(&mut rng),
                normal(&mut rng),
            ];
            let Some(&tag) = self.tag_index.get(&feature.tag) else {
                continue;
            };
            let uncertainty = self.uncertainty.get(tag).copied().unwrap_or_default();
            let depth = feature.properties.get(&self.depth_property).copied();
            let parts = match (uncertainty.is_certain(), feature.bbox()) {
                (false, Some([x0, y0, x1, y1])) => {
                    let centre = [0.5 * (x0 + x1), 0.5 * (y0 + y1)];
                    let transform = Transform::draw(&uncertainty, centre, z);
                    feature
                        .parts
                        .iter()
                        .map(|part| transform.part(part))
                        .collect()
                }
                _ => feature.parts.clone(),
            };
            features.push(SampledFeature { tag, parts, depth });
        }
        features
    }
}

/// A standard normal deviate (Box-Muller; the uniform is kept off 0 so the logarithm is finite).
fn normal(rng: &mut ChaCha8Rng) -> f64 {
    let u1: f64 = 1.0 - rng.random::<f64>();
    let u2: f64 = rng.random::<f64>();
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

/// `p -> centre + k R (p - centre) + t`, as a 2x2 matrix and offset.
struct Transform {
    centre: [f64; 2],
    matrix: [[f64; 2]; 2],
    translation: [f64; 2],
}

impl Transform {
    fn draw(uncertainty: &Uncertainty, centre: [f64; 2], z: [f64; 4]) -> Transform {
        let [[l11, _], [l21, l22]] = uncertainty.translation_factor;
        let translation = [l11 * z[0], l21 * z[0] + l22 * z[1]];
        let angle = uncertainty.rotation_sigma * z[2];
        let scale = 1.0 + uncertainty.scale_sigma * z[3];
        let (sin, cos) = angle.sin_cos();
        Transform {
            centre,
            matrix: [[scale * cos, -scale * sin], [scale * sin, scale * cos]],
            translation,
        }
    }

    fn point(&self, [x, y]: [f64; 2]) -> [f64; 2] {
        let [cx, cy] = self.centre;
        let [[a, b], [c, d]] = self.matrix;
        let (dx, dy) = (x - cx, y - cy);
        [
            cx + a * dx + b * dy + self.translation[0],
            cy + c * dx + d * dy + self.translation[1],
        ]
    }

    fn part(&self, part: &Part) -> Part {
        match part {
            Part::Polygon(rings) => Part::Polygon(
                rings
                    .iter()
                    .map(|ring| ring.iter().map(|&p| self.point(p)).collect())
                    .collect(),
            ),
            Part::Line(line) => Part::Line(line.iter().map(|&p| self.point(p)).collect()),
            Part::Point(p) => Part::Point(self.point(*p)),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::map::{Feature, TagUncertainty};

    fn one_point_map() -> Map {
        Map {
            features: vec![Feature {
                tag: "a".into(),
                parts: vec![Part::Point([1.0, 2.0])],
                properties: BTreeMap::new(),
            }],
            frame_note: String::new(),
        }
    }

    #[test]
    fn translations_have_the_configured_covariance() -> Result<(), MapError> {
        let map = one_point_map();
        let config = MapConfig {
            uncertainty: BTreeMap::from([(
                "a".to_string(),
                TagUncertainty {
                    covariance: Some([[0.04, 0.01], [0.01, 0.09]]),
                    ..TagUncertainty::default()
                },
            )]),
            ..MapConfig::default()
        };
        let sampler = Sampler::new(&map, &config, &["a".to_string()])?;
        let n = 20_000;
        let mut sums = [0.0; 5];
        for s in 0..n {
            let Some(Part::Point([x, y])) = sampler.sample(7, s)[0].parts.first().cloned() else {
                return Err(MapError::new("expected a point"));
            };
            let (dx, dy) = (x - 1.0, y - 2.0);
            for (sum, value) in sums.iter_mut().zip([dx, dy, dx * dx, dy * dy, dx * dy]) {
                *sum += value;
            }
        }
        let mean = sums.map(|sum| sum / n as f64);
        assert!(mean[0].abs() < 0.005 && mean[1].abs() < 0.007, "{mean:?}");
        assert!((mean[2] - 0.04).abs() < 0.002, "{mean:?}");
        assert!((mean[3] - 0.09).abs() < 0.004, "{mean:?}");
        assert!((mean[4] - 0.01).abs() < 0.002, "{mean:?}");
        // The same seed and copy index give the same copy.
        assert_eq!(sampler.sample(7, 3), sampler.sample(7, 3));
        assert_ne!(sampler.sample(7, 3), sampler.sample(8, 3));
        Ok(())
    }
}
