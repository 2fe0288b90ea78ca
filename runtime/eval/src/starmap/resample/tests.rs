//! `StarMap::resample_changed` against a full re-sample of the edited map with the same seed: every
//! layer equal bit for bit, the untouched tags' layers the old ones, and only the edited tags re-sampled.

use super::super::{all_keys, build, SampleConfig, StarMap};
use crate::grid::Grid;
use crate::map::{Feature, Map, MapConfig, MapError, Part, TagUncertainty};
use std::collections::BTreeMap;

fn square(tag: &str, x: f64, y: f64, half: f64, depth: Option<f64>) -> Feature {
    Feature {
        tag: tag.to_string(),
        parts: vec![Part::Polygon(vec![vec![
            [x - half, y - half],
            [x + half, y - half],
            [x + half, y + half],
            [x - half, y + half],
        ]])],
        properties: depth
            .map(|d| BTreeMap::from([("depth".to_string(), d)]))
            .unwrap_or_default(),
    }
}

fn map() -> Map {
    Map {
        features: vec![
            square("red", 1.0, 1.0, 0.5, None),
            square("yellow", 3.0, 1.5, 0.3, Some(2.0)),
            square("green", 5.0, 3.0, 0.8, None),
            square("red", 2.0, 4.0, 0.4, None),
            Feature {
                tag: "yellow".into(),
                parts: vec![
                    Part::Line(vec![[0.5, 5.0], [4.0, 5.5]]),
                    Part::Point([5.5, 0.5]),
                ],
                properties: BTreeMap::new(),
            },
        ],
        frame_note: String::new(),
    }
}

fn config(green_sigma: f64) -> MapConfig {
    let uncertainty = |sigma: f64| TagUncertainty {
        sigma: Some(sigma),
        ..TagUncertainty::default()
    };
    MapConfig {
        uncertainty: BTreeMap::from([
            ("*".to_string(), uncertainty(0.1)),
            ("green".to_string(), uncertainty(green_sigma)),
        ]),
        ..MapConfig::default()
    }
}

fn star_map(map: &Map, config: &MapConfig) -> Result<StarMap, MapError> {
    let grid = Grid::new([0.0, 0.0, 6.0, 6.0], 24, 18).map_err(|e| MapError::new(e.to_string()))?;
    // The keys of the original map, so that a tag that disappears keeps its layers' place.
    let keys = all_keys(&self::map(), &self::config(0.2));
    let samples = SampleConfig {
        n_samples: 7,
        seed: 42,
    };
    build(map, config, &grid, &keys, &samples, &|| {})
}

/// Re-samples `old` for the edit, checks it against a full build, returns the re-sampled tags.
fn check(new_map: &Map, new_config: &MapConfig) -> Result<Vec<String>, MapError> {
    let (old_map, old_config) = (map(), config(0.2));
    let old = star_map(&old_map, &old_config)?;
    let resampled = old.resample_changed((&old_map, &old_config), (new_map, new_config))?;
    let full = star_map(new_map, new_config)?;
    assert_eq!(resampled.star_map.layers.len(), full.layers.len());
    for (layer, expected) in resampled.star_map.layers.iter().zip(&full.layers) {
        assert_eq!(layer.key, expected.key);
        let bits = |values: &[f64]| values.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&layer.mean), bits(&expected.mean), "{}", layer.key);
        assert_eq!(
            bits(&layer.variance),
            bits(&expected.variance),
            "{}",
            layer.key
        );
        if !resampled.resampled_tags.contains(&layer.key.tag) {
            let kept = old
                .layer(&layer.key)
                .ok_or_else(|| MapError::new("lost a layer"))?;
            assert_eq!(layer, kept);
        }
    }
    assert_eq!(resampled.star_map, full);
    Ok(resampled.resampled_tags)
}

#[test]
fn an_unchanged_map_re_samples_nothing() -> Result<(), MapError> {
    assert!(check(&map(), &config(0.2))?.is_empty());
    Ok(())
}

#[test]
fn moving_one_feature_re_samples_its_tag_only() -> Result<(), MapError> {
    let mut moved = map();
    moved.features[3] = square("red", 2.5, 3.5, 0.4, None);
    assert_eq!(check(&moved, &config(0.2))?, ["red"]);
    Ok(())
}

#[test]
fn a_new_uncertainty_re_samples_its_tag_only() -> Result<(), MapError> {
    assert_eq!(check(&map(), &config(0.35))?, ["green"]);
    Ok(())
}

#[test]
fn a_new_depth_or_an_appended_feature_re_samples_its_tag_only() -> Result<(), MapError> {
    let mut deeper = map();
    deeper.features[1] = square("yellow", 3.0, 1.5, 0.3, Some(3.0));
    assert_eq!(check(&deeper, &config(0.2))?, ["yellow"]);
    let mut appended = map();
    appended.features.push(square("green", 1.0, 5.0, 0.2, None));
    assert_eq!(check(&appended, &config(0.2))?, ["green"]);
    Ok(())
}

#[test]
fn inserting_or_removing_in_the_middle_re_samples_the_features_after_it() -> Result<(), MapError> {
    let mut inserted = map();
    inserted
        .features
        .insert(2, square("red", 4.0, 4.0, 0.3, None));
    // Red gains a feature; green and the second yellow feature move to other indices.
    assert_eq!(check(&inserted, &config(0.2))?, ["green", "red", "yellow"]);
    let mut removed = map();
    removed.features.remove(2);
    // Green is gone (its layers become those of a tag without features); red's second square moves.
    assert_eq!(check(&removed, &config(0.2))?, ["green", "red", "yellow"]);
    Ok(())
}
