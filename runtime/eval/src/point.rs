//! Evaluating a program at single points of a map rather than over a grid: the REPL's
//! `?- constitution((1.2, 0.4), z).`, `:explain`, and validation along a track.
//!
//! A point is evaluated as the one cell of a 1 x 1 grid centred on it: the StaR Map's copies depend only
//! on the seed and the copy's index, never on the grid, so the value at a point equals the landscape's
//! value in the cell whose centre it is (a test checks this).

use crate::grid::Grid;
use crate::landscape::{self, Prepared};
use crate::map::{Map, MapConfig, MapError};
use crate::starmap::{self, RelationKey, SampleConfig, StarMap};

/// Half the side of the 1 x 1 grid around a point (metres): any positive size has the point as its centre.
const HALF_CELL: f64 = 1.0e-3;

/// The StaR Map of `keys` at one point.
pub fn starmap_at(
    map: &Map,
    config: &MapConfig,
    point: [f64; 2],
    keys: &[RelationKey],
    sample_config: &SampleConfig,
) -> Result<StarMap, MapError> {
    let [x, y] = point;
    let grid = Grid::new(
        [x - HALF_CELL, y - HALF_CELL, x + HALF_CELL, y + HALF_CELL],
        1,
        1,
    )
    .map_err(|error| MapError::new(format!("the point ({x}, {y}): {error}")))?;
    starmap::build(map, config, &grid, keys, sample_config, &|| {})
}

/// `P(query | evidence)` of a prepared program at one point.
pub fn probability_at(
    prepared: &Prepared,
    map: &Map,
    config: &MapConfig,
    point: [f64; 2],
    sample_config: &SampleConfig,
    min_sigma: f64,
) -> Result<f64, String> {
    let star_map = starmap_at(map, config, point, &prepared.keys, sample_config)
        .map_err(|error| error.message)?;
    let values = landscape::evaluate(prepared, &star_map, min_sigma)?;
    values.first().copied().ok_or_else(|| {
        "internal error: a one-cell landscape has no value, please report".to_string()
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::map::{Feature, Part, TagUncertainty};
    use coco_grammar::SourceMap;
    use std::collections::BTreeMap;

    #[test]
    fn a_point_at_a_cell_centre_equals_the_landscape_there() -> Result<(), String> {
        let program = "rule(X) :- \\+ over(X, red).\nnear(X) :- distance(X, red) < 0.4.\n\
                       constitution(X, z) :- rule(X), \\+ near(X).\n";
        let map = Map {
            features: vec![Feature {
                tag: "red".into(),
                parts: vec![Part::Polygon(vec![vec![
                    [1.0, 1.0],
                    [2.0, 1.0],
                    [2.0, 2.0],
                    [1.0, 2.0],
                ]])],
                properties: BTreeMap::new(),
            }],
            frame_note: String::new(),
        };
        let mut config = MapConfig::default();
        config.uncertainty.insert(
            "red".into(),
            TagUncertainty {
                sigma: Some(0.2),
                ..TagUncertainty::default()
            },
        );
        let (prepared, diagnostics) = landscape::prepare(&SourceMap::single("t.coco", program));
        let prepared = prepared.ok_or_else(|| format!("{diagnostics:?}"))?;
        let grid = Grid::new([0.0, 0.0, 3.0, 3.0], 6, 6).map_err(|e| e.to_string())?;
        let sample_config = SampleConfig {
            n_samples: 16,
            seed: 7,
        };
        let star_map = starmap::build(&map, &config, &grid, &prepared.keys, &sample_config, &|| {})
            .map_err(|e| e.message)?;
        let values = landscape::evaluate(&prepared, &star_map, starmap::DEFAULT_MIN_SIGMA)?;
        for cell in [0, 7, 14, 20, 35] {
            let point = grid.centre(cell);
            let at_point = probability_at(
                &prepared,
                &map,
                &config,
                point,
                &sample_config,
                starmap::DEFAULT_MIN_SIGMA,
            )?;
            assert!(
                (at_point - values[cell]).abs() < 1e-12,
                "cell {cell}: {at_point} vs {}",
                values[cell]
            );
        }
        Ok(())
    }
}
