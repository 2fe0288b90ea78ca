//! Tiles of a landscape (`coco eval --tile I/N`) against the single run, on the testbed.
//!
//! A grid is cut into row bands of uneven heights; each band's StaR Map is built on its own
//! (`starmap::build_rows`, the copies drawn afresh from the seed in every band, as a separate process
//! would), and the bands stacked must equal the full StaR Map and the full landscape bit for bit. A
//! different seed must change the landscape, so the equality is not that of two constant arrays.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use coco_compiler::Flags;
use coco_eval::grid::Grid;
use coco_eval::landscape::{self, Prepared};
use coco_eval::map::{self, Map, MapConfig};
use coco_eval::starmap::{self, SampleConfig, StarMap, DEFAULT_MIN_SIGMA};
use std::path::Path;

fn testbed() -> (Prepared, Map, MapConfig, Grid) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/testbed");
    let text = std::fs::read_to_string(root.join("testbed.coco")).unwrap();
    let sources = coco_compiler::flag_sources("testbed.coco", &text, &Flags::default());
    let (prepared, diagnostics) = landscape::prepare(&sources);
    let prepared = prepared.unwrap_or_else(|| panic!("testbed does not compile: {diagnostics:?}"));
    let (map, config) = map::load(&root.join("testbed.geojson"), &MapConfig::default()).unwrap();
    let grid = Grid::new(map.bbox().unwrap(), 37, 29).unwrap();
    (prepared, map, config, grid)
}

fn star_map(
    setup: &(Prepared, Map, MapConfig, Grid),
    rows: std::ops::Range<usize>,
    seed: u64,
) -> StarMap {
    let (prepared, map, config, grid) = setup;
    let sample_config = SampleConfig { n_samples: 6, seed };
    starmap::build_rows(
        map,
        config,
        grid,
        rows,
        &prepared.keys,
        &sample_config,
        &|| {},
    )
    .unwrap()
}

fn bits(values: &[f64]) -> Vec<u64> {
    values.iter().map(|value| value.to_bits()).collect()
}

#[test]
fn tiles_stacked_equal_the_single_run_bit_for_bit() {
    let setup = testbed();
    let prepared = &setup.0;
    let full = star_map(&setup, 0..29, 7);
    let full_values = landscape::evaluate(prepared, &full, DEFAULT_MIN_SIGMA).unwrap();
    let bands = [0..1, 1..10, 10..11, 11..29];
    let mut stacked_values = Vec::new();
    let mut stacked_means: Vec<Vec<f64>> = vec![Vec::new(); full.layers.len()];
    for band in bands {
        let tile = star_map(&setup, band.clone(), 7);
        assert_eq!(tile.grid, setup.3.row_band(band.clone()).unwrap());
        assert_eq!(tile.grid.n_cells(), band.len() * 37);
        for (stacked, layer) in stacked_means.iter_mut().zip(&tile.layers) {
            stacked.extend_from_slice(&layer.mean);
        }
        // The tile of a saved StaR Map is the same as a tile sampled on its own.
        assert_eq!(full.row_band(band.clone()).unwrap(), tile);
        stacked_values.extend(landscape::evaluate(prepared, &tile, DEFAULT_MIN_SIGMA).unwrap());
    }
    for (stacked, layer) in stacked_means.iter().zip(&full.layers) {
        assert_eq!(bits(stacked), bits(&layer.mean), "layer {}", layer.key);
    }
    assert_eq!(bits(&stacked_values), bits(&full_values));

    let other_seed = landscape::evaluate(prepared, &star_map(&setup, 0..29, 8), DEFAULT_MIN_SIGMA);
    assert_ne!(bits(&other_seed.unwrap()), bits(&full_values));
}

#[test]
fn bands_outside_the_grid_are_refused() {
    let setup = testbed();
    let (prepared, map, config, grid) = &setup;
    let sample_config = SampleConfig {
        n_samples: 2,
        seed: 0,
    };
    #[allow(clippy::reversed_empty_ranges)]
    let bands = [0..0, 5..3, 20..30];
    for band in bands {
        let result = starmap::build_rows(
            map,
            config,
            grid,
            band.clone(),
            &prepared.keys,
            &sample_config,
            &|| {},
        );
        assert!(result.is_err(), "band {band:?} was accepted");
        assert!(grid.row_band(band).is_none());
    }
    assert_eq!(grid.row_band(0..29).as_ref(), Some(grid));
}

#[test]
fn tile_rows_cover_the_grid_once_in_order() {
    let grid = Grid::new([0.0, 0.0, 1.0, 1.0], 3, 29).unwrap();
    for tiles in 1..=29 {
        let bands: Vec<_> = (1..=tiles)
            .map(|tile| grid.tile_rows(tile, tiles).unwrap())
            .collect();
        assert_eq!(bands.first().unwrap().start, 0);
        assert_eq!(bands.last().unwrap().end, 29);
        for pair in bands.windows(2) {
            assert_eq!(pair[0].end, pair[1].start);
            assert!(!pair[0].is_empty());
        }
    }
    assert_eq!(grid.tile_rows(2, 3), Some(9..19));
    assert_eq!(grid.tile_rows(0, 3), None);
    assert_eq!(grid.tile_rows(4, 3), None);
    assert_eq!(grid.tile_rows(1, 30), None);
}
