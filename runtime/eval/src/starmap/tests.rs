//! StaR Map statistics against geometry computed by hand and against closed forms: a certain map gives
//! exact 0/1 and distances, and a single square under Gaussian translation gives over-probabilities and
//! distance moments that match a numerical integral over the translation density.

use super::*;
use crate::map::{Feature, Part, TagUncertainty};
use std::collections::BTreeMap;

fn key(relation: Relation, tag: &str) -> RelationKey {
    RelationKey {
        relation,
        tag: tag.to_string(),
    }
}

fn square_map(half: f64) -> Map {
    Map {
        features: vec![Feature {
            tag: "box".into(),
            parts: vec![Part::Polygon(vec![vec![
                [-half, -half],
                [half, -half],
                [half, half],
                [-half, half],
            ]])],
            properties: BTreeMap::from([("depth".to_string(), 4.0)]),
        }],
        frame_note: String::new(),
    }
}

fn config_with_sigma(sigma: f64) -> MapConfig {
    MapConfig {
        uncertainty: BTreeMap::from([(
            "box".to_string(),
            TagUncertainty {
                sigma: Some(sigma),
                ..TagUncertainty::default()
            },
        )]),
        ..MapConfig::default()
    }
}

#[test]
fn a_certain_map_gives_exact_relations() -> Result<(), MapError> {
    let map = square_map(1.0);
    // 4 x 1 cells over [-2, 2] x [-0.5, 0.5]: centres at x = -1.5, -0.5, 0.5, 1.5, y = 0.
    let grid = Grid::new([-2.0, -0.5, 2.0, 0.5], 4, 1).map_err(|e| MapError::new(e.to_string()))?;
    let keys = [
        key(Relation::Over, "box"),
        key(Relation::Distance, "box"),
        key(Relation::Depth, "box"),
        key(Relation::Over, "nothing"),
        key(Relation::Distance, "nothing"),
    ];
    let config = SampleConfig {
        n_samples: 3,
        seed: 1,
    };
    let star_map = build(&map, &MapConfig::default(), &grid, &keys, &config, &|| {})?;
    let mean = |k: &RelationKey| star_map.layer(k).map(|layer| layer.mean.clone());
    assert_eq!(mean(&keys[0]), Some(vec![0.0, 1.0, 1.0, 0.0]));
    assert_eq!(mean(&keys[1]), Some(vec![0.5, 0.0, 0.0, 0.5]));
    assert_eq!(mean(&keys[2]), Some(vec![0.0, 4.0, 4.0, 0.0]));
    assert_eq!(mean(&keys[3]), Some(vec![0.0; 4]));
    assert_eq!(mean(&keys[4]), Some(vec![FAR; 4]));
    let sigma = star_map
        .layer(&keys[1])
        .map(|layer| layer.sigma(DEFAULT_MIN_SIGMA));
    assert_eq!(sigma, Some(vec![DEFAULT_MIN_SIGMA; 4]));
    Ok(())
}

/// `E[over]`, `E[d]` and `Var[d]` at `point` for the square `[-1, 1]^2` moved by `t ~ N(0, sigma^2 I)`,
/// by the midpoint rule over `t` in `[-7 sigma, 7 sigma]^2`.
fn closed_form(point: [f64; 2], sigma: f64) -> [f64; 3] {
    let n = 600;
    let step = 14.0 * sigma / n as f64;
    let (mut total, mut over, mut d1, mut d2) = (0.0, 0.0, 0.0, 0.0);
    for i in 0..n {
        for j in 0..n {
            let t = [
                -7.0 * sigma + (i as f64 + 0.5) * step,
                -7.0 * sigma + (j as f64 + 0.5) * step,
            ];
            let weight = (-(t[0] * t[0] + t[1] * t[1]) / (2.0 * sigma * sigma)).exp();
            let (px, py) = (point[0] - t[0], point[1] - t[1]);
            let (dx, dy) = ((px.abs() - 1.0).max(0.0), (py.abs() - 1.0).max(0.0));
            let distance = (dx * dx + dy * dy).sqrt();
            total += weight;
            if px.abs() < 1.0 && py.abs() < 1.0 {
                over += weight;
            }
            d1 += weight * distance;
            d2 += weight * distance * distance;
        }
    }
    let mean = d1 / total;
    [over / total, mean, d2 / total - mean * mean]
}

#[test]
fn a_square_under_gaussian_translation_matches_the_integral() -> Result<(), MapError> {
    let sigma = 0.4;
    let map = square_map(1.0);
    // Centres at x = 0.25, 0.75, 1.25, 1.75 on the line y = 0.75: inside, near the corner, outside.
    let grid = Grid::new([0.0, 0.5, 2.0, 1.0], 4, 1).map_err(|e| MapError::new(e.to_string()))?;
    let keys = [key(Relation::Over, "box"), key(Relation::Distance, "box")];
    let n_samples = 4000;
    let config = SampleConfig {
        n_samples,
        seed: 42,
    };
    let star_map = build(
        &map,
        &config_with_sigma(sigma),
        &grid,
        &keys,
        &config,
        &|| {},
    )?;
    let (Some(over), Some(distance)) = (star_map.layer(&keys[0]), star_map.layer(&keys[1])) else {
        return Err(MapError::new("missing layer"));
    };
    for cell in 0..4 {
        let [p_over, d_mean, d_var] = closed_form(grid.centre(cell), sigma);
        // Four standard errors of the Monte Carlo estimate (plus a little for the quadrature).
        let n = n_samples as f64;
        let over_tolerance = 4.0 * (p_over * (1.0 - p_over) / n).sqrt() + 1e-3;
        let mean_tolerance = 4.0 * (d_var / n).sqrt() + 1e-3;
        assert!(
            (over.mean[cell] - p_over).abs() < over_tolerance,
            "cell {cell}: over {} vs {p_over}",
            over.mean[cell]
        );
        assert!(
            (distance.mean[cell] - d_mean).abs() < mean_tolerance,
            "cell {cell}: distance mean {} vs {d_mean}",
            distance.mean[cell]
        );
        assert!(
            (distance.variance[cell] - d_var).abs() < 0.1 * d_var + 1e-3,
            "cell {cell}: distance variance {} vs {d_var}",
            distance.variance[cell]
        );
    }
    Ok(())
}

#[test]
fn the_result_does_not_depend_on_the_thread_count() -> Result<(), MapError> {
    let map = square_map(1.0);
    let grid = Grid::new([-2.0, -2.0, 2.0, 2.0], 9, 7).map_err(|e| MapError::new(e.to_string()))?;
    let keys = [key(Relation::Over, "box"), key(Relation::Distance, "box")];
    let config = SampleConfig {
        n_samples: 10,
        seed: 3,
    };
    let build_with = |threads: usize| -> Result<StarMap, MapError> {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .map_err(|error| MapError::new(error.to_string()))?;
        pool.install(|| build(&map, &config_with_sigma(0.3), &grid, &keys, &config, &|| {}))
    };
    assert_eq!(build_with(1)?, build_with(3)?);
    Ok(())
}

/// Rows are computed a block at a time (at most `BLOCK_CELLS` cells, at least one row): a grid of
/// three rows each wider than half a block is built in three blocks, and each row is the row built alone.
#[test]
fn rows_built_in_blocks_are_the_rows_built_alone() -> Result<(), MapError> {
    assert_eq!(rows_per_block(1), BLOCK_CELLS);
    assert_eq!(rows_per_block(5000), BLOCK_CELLS / 5000);
    assert_eq!(rows_per_block(BLOCK_CELLS * 3), 1);
    let n_x = BLOCK_CELLS / 2 + 1;
    assert_eq!(rows_per_block(n_x), 1);
    let map = square_map(1.0);
    let grid =
        Grid::new([-2.0, -2.0, 2.0, 2.0], n_x, 3).map_err(|e| MapError::new(e.to_string()))?;
    let keys = [key(Relation::Over, "box")];
    let config = SampleConfig {
        n_samples: 2,
        seed: 5,
    };
    let uncertain = config_with_sigma(0.3);
    let full = build(&map, &uncertain, &grid, &keys, &config, &|| {})?;
    for iy in 0..grid.n_y {
        let alone = build_rows(&map, &uncertain, &grid, iy..iy + 1, &keys, &config, &|| {})?;
        assert_eq!(full.row_band(iy..iy + 1), Some(alone), "row {iy}");
    }
    // The statistics held at the peak are the layers and one block, both counted by the estimate.
    let layers: usize = full
        .layers
        .iter()
        .map(|layer| (layer.mean.len() + layer.variance.len()) * 8)
        .sum();
    assert!(estimated_bytes(&map, &keys, grid.n_cells(), 2) >= layers + n_x * 16);
    Ok(())
}
