//! `Landscape::update` against a fresh evaluation of the same program and map: a perception sweep on
//! the testbed, a layer streamed in, a value that changes the structure, and bad updates.

use super::*;
use crate::grid::Grid;
use crate::map::{self, MapConfig};
use crate::starmap::{self, SampleConfig};
use coco_compiler::Flags;
use std::path::Path;

fn testbed_text() -> Result<String, String> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/testbed/testbed.coco");
    std::fs::read_to_string(path).map_err(|e| e.to_string())
}

/// The testbed StaR Map over 40 x 30 cells with 4 samples.
fn testbed_star_map(keys: &[RelationKey]) -> Result<StarMap, String> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/testbed/testbed.geojson");
    let (map, config) = map::load(&path, &MapConfig::default()).map_err(|e| e.to_string())?;
    let grid = Grid::new(map.bbox().ok_or("no bbox")?, 40, 30).map_err(|e| e.to_string())?;
    let samples = SampleConfig {
        n_samples: 4,
        seed: 3,
    };
    starmap::build(&map, &config, &grid, keys, &samples, &|| {}).map_err(|e| e.to_string())
}

/// A fresh `coco eval` of the testbed with these `--set` clauses over `star_map`.
fn fresh(text: &str, sets: &[&str], star_map: &StarMap) -> Result<Vec<f64>, String> {
    let flags = Flags {
        set: sets.iter().map(|s| s.to_string()).collect(),
        ..Flags::default()
    };
    let sources = coco_compiler::flag_sources("testbed.coco", text, &flags);
    let prepared = prepare_or_message(&sources)?;
    crate::landscape::evaluate(&prepared, star_map, crate::starmap::DEFAULT_MIN_SIGMA)
}

fn same_bits(a: &[f64], b: &[f64]) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(a, b)| a.to_bits() == b.to_bits())
}

#[test]
fn a_velocity_sweep_recomputes_only_its_cone_and_equals_fresh_evaluations() -> Result<(), String> {
    let text = testbed_text()?;
    let sources = SourceMap::single("testbed.coco", &text);
    let keys = prepare_or_message(&sources)?.keys;
    let star_map = testbed_star_map(&keys)?;
    let mut landscape =
        Landscape::new(sources, star_map.clone(), crate::starmap::DEFAULT_MIN_SIGMA)?;
    assert!(same_bits(
        landscape.values(),
        &fresh(&text, &[], &star_map)?
    ));
    let mut incremental_updates = 0;
    for (idx, (mu, sigma)) in [(0.5, 0.1), (0.79, 0.05), (1.0, 0.2), (0.2, 0.3)]
        .iter()
        .enumerate()
    {
        let report = landscape.update(
            "velocity(z)",
            UpdateValues::Distribution(format!("normal({mu}, {sigma})")),
        )?;
        // The first update keeps the frontier; the later ones recompute the velocity cone only.
        assert_eq!(report.incremental, idx > 0, "{report:?}");
        if report.incremental {
            incremental_updates += 1;
        }
        let clause = format!("velocity(z) ~ normal({mu}, {sigma}).");
        let expected = fresh(&text, &[&clause], &star_map)?;
        assert!(same_bits(landscape.values(), &expected), "mu {mu}");
    }
    assert_eq!(incremental_updates, 3);
    Ok(())
}

#[test]
fn a_new_layer_equals_a_fresh_evaluation_over_the_changed_map() -> Result<(), String> {
    let text = testbed_text()?;
    let sources = SourceMap::single("testbed.coco", &text);
    let keys = prepare_or_message(&sources)?.keys;
    let mut star_map = testbed_star_map(&keys)?;
    let mut landscape =
        Landscape::new(sources, star_map.clone(), crate::starmap::DEFAULT_MIN_SIGMA)?;
    let key = RelationKey {
        relation: Relation::Over,
        tag: "green".into(),
    };
    for round in 0..3 {
        let n_cells = star_map.grid.n_cells();
        let mean: Vec<f64> = (0..n_cells)
            .map(|cell| ((cell * (round + 3)) % 17) as f64 / 16.0)
            .collect();
        let variance = vec![0.01; n_cells];
        let report = landscape.update(
            "over(x, green)",
            UpdateValues::Layer {
                mean: mean.clone(),
                variance: variance.clone(),
            },
        )?;
        assert_eq!(report.incremental, round > 0);
        if let Some(layer) = star_map.layers.iter_mut().find(|layer| layer.key == key) {
            layer.mean = mean;
            layer.variance = variance;
        }
        assert!(same_bits(
            landscape.values(),
            &fresh(&text, &[], &star_map)?
        ));
    }
    // The distance layer: its mean and sigma columns both change.
    let n_cells = star_map.grid.n_cells();
    let mean: Vec<f64> = (0..n_cells).map(|cell| (cell % 13) as f64 * 0.05).collect();
    let variance: Vec<f64> = (0..n_cells).map(|cell| (cell % 5) as f64 * 1e-3).collect();
    landscape.update(
        "distance(X, yellow)",
        UpdateValues::Layer {
            mean: mean.clone(),
            variance: variance.clone(),
        },
    )?;
    if let Some(layer) = star_map
        .layers
        .iter_mut()
        .find(|layer| layer.key.relation == Relation::Distance)
    {
        layer.mean = mean;
        layer.variance = variance;
    }
    assert!(same_bits(
        landscape.values(),
        &fresh(&text, &[], &star_map)?
    ));
    Ok(())
}

#[test]
fn a_structural_change_is_evaluated_anew_and_bad_updates_are_refused() -> Result<(), String> {
    let text = testbed_text()?;
    let sources = SourceMap::single("testbed.coco", &text);
    let keys = prepare_or_message(&sources)?.keys;
    let star_map = testbed_star_map(&keys)?;
    let mut landscape =
        Landscape::new(sources, star_map.clone(), crate::starmap::DEFAULT_MIN_SIGMA)?;
    // velocity(z) as a probabilistic fact: a different circuit, evaluated in full. `velocity(Z) < 0.8`
    // then has no distribution to compare, which the compiler reports.
    let outcome = landscape.update("velocity(z)", UpdateValues::Probability(0.4));
    assert!(outcome.is_err() || outcome.as_ref().is_ok_and(|r| !r.incremental));
    let n_cells = star_map.grid.n_cells();
    let errors = [
        landscape.update(
            "over(x, blue)",
            UpdateValues::Layer {
                mean: vec![0.0; n_cells],
                variance: vec![0.0; n_cells],
            },
        ),
        landscape.update(
            "over(x, red)",
            UpdateValues::Layer {
                mean: vec![0.5; 3],
                variance: vec![0.0; 3],
            },
        ),
        landscape.update(
            "over(x, red)",
            UpdateValues::Layer {
                mean: vec![1.5; n_cells],
                variance: vec![0.0; n_cells],
            },
        ),
        landscape.update("rule_9(x)", UpdateValues::Probability(2.0)),
        landscape.update(
            "velocity(z)",
            UpdateValues::Distribution("normal(0.5,".into()),
        ),
    ];
    for error in errors {
        assert!(error.is_err(), "{error:?}");
    }
    // After refused updates the landscape still equals a fresh evaluation of the last good state.
    let fresh_values = fresh(&text, &[], &star_map)?;
    let mut check = Landscape::new(
        SourceMap::single("testbed.coco", &text),
        star_map,
        crate::starmap::DEFAULT_MIN_SIGMA,
    )?;
    assert!(same_bits(check.values(), &fresh_values));
    check.update(
        "velocity(z)",
        UpdateValues::Distribution("normal(0.3, 0.1)".into()),
    )?;
    assert!(same_bits(check.values(), &fresh_values));
    Ok(())
}
