//! How to read a map and how uncertain its features are: the map config, from TOML or JSON.
//!
//! ```toml
//! tag_property = "color"        # the feature property that holds the tag (default "tag")
//! frame = "metric"              # "metric" (local metres) or "lonlat" (WGS84, projected; GeoJSON default)
//! origin = [11.575, 48.137]     # lonlat only: the projection's centre (lon, lat); default the map's centre
//! depth_property = "depth"      # the numeric property read by depth/2 (default "depth")
//! osm_tags = ["building=* -> building", "leisure=park -> park"]   # OpenStreetMap only (see osm.rs)
//! pixel_scale = [0.002989, 0.002941]   # box CSV only: metres per pixel in x and y
//! image_height = 1000           # box CSV only: image height in pixels (image y grows downwards)
//! [uncertainty.yellow]          # per tag; the key "*" applies to every tag not listed
//! sigma = 0.05                  # isotropic translation standard deviation (m), or instead
//! covariance = [[0.0025, 0.0], [0.0, 0.0025]]   # the 2x2 translation covariance (m^2)
//! rotation = 0.02               # standard deviation of a random rotation about the feature centre (rad)
//! scale = 0.01                  # standard deviation of a random relative scale about the centre
//! ```
//!
//! Configs layer: [`MapConfig::overlay`] lets every field set in the upper config win (uncertainty per
//! tag). Validation turns each tag's entry into an [`Uncertainty`] with the Cholesky factor of its
//! covariance, refusing a covariance that is not symmetric positive semi-definite or a negative
//! standard deviation.

use super::MapError;
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::Path;

/// The tag key that applies to every tag without an entry of its own.
pub const ANY_TAG: &str = "*";

#[derive(Clone, Debug, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MapConfig {
    pub tag_property: Option<String>,
    pub frame: Option<String>,
    /// The longitude and latitude (degrees) of the transverse Mercator's origin for a lon/lat map. The
    /// readers fill it in with the centre of the map's bounding box when it is not given, so the
    /// effective config says where the local frame sits on Earth (for the GeoTIFF's CRS and lon/lat CSV).
    pub origin: Option<[f64; 2]>,
    pub depth_property: Option<String>,
    /// OpenStreetMap extracts: the rules `KEY=VALUE -> TAG` that turn OSM tags into map tags (`osm.rs`).
    pub osm_tags: Option<Vec<String>>,
    pub pixel_scale: Option<[f64; 2]>,
    pub image_height: Option<f64>,
    #[serde(default)]
    pub uncertainty: BTreeMap<String, TagUncertainty>,
}

/// One tag's uncertainty as written.
#[derive(Clone, Debug, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TagUncertainty {
    pub sigma: Option<f64>,
    pub covariance: Option<[[f64; 2]; 2]>,
    pub rotation: Option<f64>,
    pub scale: Option<f64>,
}

/// One tag's uncertainty, validated: a translation `L z` with `z ~ N(0, I)` and `L L^T` the covariance,
/// a rotation `rotation_sigma * z`, a scale `1 + scale_sigma * z`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Uncertainty {
    pub translation_factor: [[f64; 2]; 2],
    pub rotation_sigma: f64,
    pub scale_sigma: f64,
}

impl Uncertainty {
    pub fn is_certain(&self) -> bool {
        *self == Uncertainty::default()
    }
}

impl MapConfig {
    /// Reads a config file: `.toml` as TOML, anything else as JSON.
    pub fn from_file(path: &Path) -> Result<MapConfig, MapError> {
        let name = path.display().to_string();
        let text = std::fs::read_to_string(path)
            .map_err(|error| MapError::new(format!("cannot read map config '{name}': {error}")))?;
        let is_toml = path
            .extension()
            .is_some_and(|extension| extension.eq_ignore_ascii_case("toml"));
        let config = if is_toml {
            toml::from_str(&text).map_err(|error| {
                MapError::new(format!("map config '{name}': {}", error.message()))
            })?
        } else {
            MapConfig::from_json(
                serde_json::from_str(&text)
                    .map_err(|error| MapError::new(format!("map config '{name}': {error}")))?,
            )
            .map_err(|error| MapError::new(format!("map config '{name}': {error}")))?
        };
        config.validate()?;
        Ok(config)
    }

    /// A config from a JSON value (a config file, or the `coco` member of a GeoJSON file).
    pub fn from_json(value: serde_json::Value) -> Result<MapConfig, MapError> {
        serde_json::from_value(value).map_err(|error| MapError::new(error.to_string()))
    }

    /// `self` with every field that `upper` sets replaced by `upper`'s.
    pub fn overlay(&self, upper: &MapConfig) -> MapConfig {
        let mut uncertainty = self.uncertainty.clone();
        uncertainty.extend(upper.uncertainty.clone());
        MapConfig {
            tag_property: upper.tag_property.clone().or(self.tag_property.clone()),
            frame: upper.frame.clone().or(self.frame.clone()),
            origin: upper.origin.or(self.origin),
            depth_property: upper.depth_property.clone().or(self.depth_property.clone()),
            osm_tags: upper.osm_tags.clone().or(self.osm_tags.clone()),
            pixel_scale: upper.pixel_scale.or(self.pixel_scale),
            image_height: upper.image_height.or(self.image_height),
            uncertainty,
        }
    }

    pub fn tag_property(&self) -> &str {
        self.tag_property.as_deref().unwrap_or("tag")
    }

    pub fn depth_property(&self) -> &str {
        self.depth_property.as_deref().unwrap_or("depth")
    }

    /// Checks every field that can be checked without the map.
    pub fn validate(&self) -> Result<(), MapError> {
        if let Some(frame) = &self.frame {
            if frame != "metric" && frame != "lonlat" {
                return Err(MapError::new(format!(
                    "frame `{frame}` must be `metric` or `lonlat`"
                )));
            }
        }
        if let Some(rules) = &self.osm_tags {
            super::osm::validate_rules(rules)?;
        }
        if let Some([lon, lat]) = self.origin {
            super::projection::LocalTransverseMercator::new(lon, lat)?;
        }
        if let Some(scale) = self.pixel_scale {
            if scale.iter().any(|s| !s.is_finite() || *s <= 0.0) {
                return Err(MapError::new("pixel_scale must be two positive numbers"));
            }
        }
        for tag in self.uncertainty.keys() {
            self.uncertainty_of(tag)?;
        }
        Ok(())
    }

    /// The validated uncertainty of a tag (its own entry, else the `*` entry, else none).
    pub fn uncertainty_of(&self, tag: &str) -> Result<Uncertainty, MapError> {
        let Some(entry) = self
            .uncertainty
            .get(tag)
            .or_else(|| self.uncertainty.get(ANY_TAG))
        else {
            return Ok(Uncertainty::default());
        };
        let what = |field: &str| format!("uncertainty of `{tag}`: {field}");
        let non_negative = |value: Option<f64>, field: &str| match value {
            Some(v) if !v.is_finite() || v < 0.0 => Err(MapError::new(format!(
                "{} must be a non-negative number",
                what(field)
            ))),
            other => Ok(other.unwrap_or(0.0)),
        };
        let translation_factor = match (entry.sigma, entry.covariance) {
            (Some(_), Some(_)) => {
                return Err(MapError::new(format!(
                    "{} give either `sigma` or `covariance`, not both",
                    what("")
                )))
            }
            (sigma, None) => {
                let sigma = non_negative(sigma, "sigma")?;
                [[sigma, 0.0], [0.0, sigma]]
            }
            (None, Some(covariance)) => cholesky(covariance).ok_or_else(|| {
                MapError::new(format!(
                    "{} must be symmetric positive semi-definite",
                    what("covariance")
                ))
            })?,
        };
        Ok(Uncertainty {
            translation_factor,
            rotation_sigma: non_negative(entry.rotation, "rotation")?,
            scale_sigma: non_negative(entry.scale, "scale")?,
        })
    }
}

/// The lower-triangular `L` with `L L^T = covariance`; `None` unless symmetric positive semi-definite.
fn cholesky(covariance: [[f64; 2]; 2]) -> Option<[[f64; 2]; 2]> {
    let [[a, b], [c, d]] = covariance;
    let finite = [a, b, c, d].iter().all(|value| value.is_finite());
    let tolerance = 1e-12 * (a.abs() + d.abs()).max(1e-300);
    if !finite || (b - c).abs() > tolerance || a < 0.0 || d < 0.0 {
        return None;
    }
    let l11 = a.sqrt();
    let l21 = if l11 > 0.0 {
        b / l11
    } else if b.abs() <= tolerance {
        0.0
    } else {
        return None;
    };
    let rest = d - l21 * l21;
    if rest < -tolerance {
        return None;
    }
    Some([[l11, 0.0], [l21, rest.max(0.0).sqrt()]])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn toml_config_layers_and_validates() -> Result<(), MapError> {
        let lower: MapConfig = toml::from_str(
            "tag_property = \"color\"\n[uncertainty.\"*\"]\nsigma = 0.1\n[uncertainty.red]\nsigma = 0.2\n",
        )
        .map_err(|error| MapError::new(error.to_string()))?;
        let upper: MapConfig = toml::from_str(
            "frame = \"metric\"\n[uncertainty.red]\ncovariance = [[4.0, 2.0], [2.0, 2.0]]\nrotation = 0.1\n",
        )
        .map_err(|error| MapError::new(error.to_string()))?;
        let merged = lower.overlay(&upper);
        assert_eq!(merged.tag_property(), "color");
        assert_eq!(merged.frame.as_deref(), Some("metric"));
        let red = merged.uncertainty_of("red")?;
        assert_eq!(red.translation_factor, [[2.0, 0.0], [1.0, 1.0]]);
        assert_eq!(red.rotation_sigma, 0.1);
        assert_eq!(
            merged.uncertainty_of("blue")?.translation_factor,
            [[0.1, 0.0], [0.0, 0.1]]
        );
        assert!(MapConfig::default().uncertainty_of("x")?.is_certain());
        Ok(())
    }

    #[test]
    fn bad_configs_are_refused() {
        let not_psd = MapConfig {
            uncertainty: BTreeMap::from([(
                "a".to_string(),
                TagUncertainty {
                    covariance: Some([[1.0, 2.0], [2.0, 1.0]]),
                    ..TagUncertainty::default()
                },
            )]),
            ..MapConfig::default()
        };
        assert!(not_psd.validate().is_err());
        let negative = MapConfig {
            uncertainty: BTreeMap::from([(
                "a".to_string(),
                TagUncertainty {
                    sigma: Some(-1.0),
                    ..TagUncertainty::default()
                },
            )]),
            ..MapConfig::default()
        };
        assert!(negative.validate().is_err());
        let frame = MapConfig {
            frame: Some("utm".into()),
            ..MapConfig::default()
        };
        assert!(frame.validate().is_err());
        assert!(toml::from_str::<MapConfig>("colour = 1").is_err());
    }
}
