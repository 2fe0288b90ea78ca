//! Landscapes of small programs over tiny certain maps, against values computed by hand.

use super::*;
use crate::grid::Grid;
use crate::map::{Feature, Map, MapConfig, Part};
use crate::starmap::{self, SampleConfig};
use coco_compiler::Flags;
use std::collections::BTreeMap;

/// The program with the flags, each a source of its own.
fn prepare_with(text: &str, flags: &Flags) -> (Option<Prepared>, Vec<Diagnostic>) {
    prepare(&coco_compiler::flag_sources("test.coco", text, flags))
}

fn messages(diagnostics: &[Diagnostic]) -> String {
    diagnostics
        .iter()
        .map(|diagnostic| format!("{}: {}", diagnostic.code, diagnostic.message))
        .collect::<Vec<_>>()
        .join("; ")
}

const PROGRAM: &str = "\
velocity(z) ~ normal(0.9, 0.1).
rule_1(X) :- \\+ over(X, red).
rule_2(X) :- distance(X, yellow) > 0.1.
rule_3(X, Z) :- \\+ over(X, green); velocity(Z) < 0.8.
constitution(X, Z) :- rule_1(X), rule_2(X), rule_3(X, Z).
";

fn square(tag: &str, x0: f64) -> Feature {
    Feature {
        tag: tag.into(),
        parts: vec![Part::Polygon(vec![vec![
            [x0, 0.0],
            [x0 + 1.0, 0.0],
            [x0 + 1.0, 1.0],
            [x0, 1.0],
        ]])],
        properties: BTreeMap::new(),
    }
}

/// The StaR Map of the program's keys over `map` on `grid`, with the default map configuration.
fn sample(
    map: &Map,
    grid: &Grid,
    prepared: &Prepared,
    n_samples: usize,
    seed: u64,
) -> Result<starmap::StarMap, String> {
    let config = SampleConfig { n_samples, seed };
    starmap::build(
        map,
        &MapConfig::default(),
        grid,
        &prepared.keys,
        &config,
        &|| {},
    )
    .map_err(|e| e.to_string())
}

/// Red over [0, 1], green over [1, 2], a yellow point at (2.55, 0.5); cells of 1 m along y = 0.5.
fn landscape(flags: &Flags) -> Result<Vec<f64>, String> {
    let map = Map {
        features: vec![
            square("red", 0.0),
            square("green", 1.0),
            Feature {
                tag: "yellow".into(),
                parts: vec![Part::Point([2.55, 0.5])],
                properties: BTreeMap::new(),
            },
        ],
        frame_note: String::new(),
    };
    let (prepared, diagnostics) = prepare_with(PROGRAM, flags);
    let prepared = prepared.ok_or_else(|| messages(&diagnostics))?;
    let grid = Grid::new([0.0, 0.0, 4.0, 1.0], 4, 1).map_err(|e| e.to_string())?;
    let star_map = sample(&map, &grid, &prepared, 2, 0)?;
    evaluate(&prepared, &star_map, starmap::DEFAULT_MIN_SIGMA)
}

fn close(actual: &[f64], expected: &[f64]) -> bool {
    actual.len() == expected.len()
        && actual
            .iter()
            .zip(expected)
            .all(|(a, e)| (a - e).abs() < 1e-6)
}

#[test]
fn cells_get_the_hand_computed_compliance() -> Result<(), String> {
    // Cell 0 is red; cell 1 is green and P(velocity < 0.8) = Phi(-1); cell 2 is 0.05 m from yellow;
    // cell 3 is 0.95 m from it.
    let values = landscape(&Flags::default())?;
    assert!(
        close(&values, &[0.0, 0.158_655_253_931, 0.0, 1.0]),
        "{values:?}"
    );
    Ok(())
}

#[test]
fn set_replaces_the_clauses_of_its_head() -> Result<(), String> {
    let request = Flags {
        set: vec!["velocity(z) ~ normal(0.5, 0.1).".into()],
        ..Flags::default()
    };
    let values = landscape(&request)?;
    // P(velocity < 0.8) = Phi(3).
    assert!(
        close(&values, &[0.0, 0.998_650_101_968, 0.0, 1.0]),
        "{values:?}"
    );
    Ok(())
}

#[test]
fn the_query_location_must_be_the_cell() -> Result<(), String> {
    let (prepared, _) = prepare_with(PROGRAM, &Flags::default());
    let prepared = prepared.ok_or("no program")?;
    assert_eq!(prepared.query, "constitution(x,z)");
    let keys: Vec<String> = prepared.keys.iter().map(ToString::to_string).collect();
    assert_eq!(
        keys,
        ["over(X, green)", "over(X, red)", "distance(X, yellow)"]
    );
    let elsewhere = Flags {
        queries: vec!["rule_1(home)".into()],
        set: vec!["constitution(X, Z) :- rule_1(home), rule_2(X), rule_3(X, Z).".into()],
        ..Flags::default()
    };
    let (prepared, diagnostics) = prepare_with(PROGRAM, &elsewhere);
    assert!(prepared.is_some(), "{}", messages(&diagnostics));
    let mixed = Flags {
        set: vec!["constitution(X, Z) :- rule_1(home), rule_2(X), rule_3(X, Z).".into()],
        ..Flags::default()
    };
    let (prepared, diagnostics) = prepare_with(PROGRAM, &mixed);
    assert!(prepared.is_none());
    let misplaced = diagnostics
        .iter()
        .find(|diagnostic| diagnostic.code == Code::MapInputMisplaced)
        .ok_or_else(|| messages(&diagnostics))?;
    assert!(misplaced.message.contains("reads the map at `home`"));
    let numeric = Flags {
        queries: vec!["constitution(3, z)".into()],
        ..Flags::default()
    };
    let (prepared, diagnostics) = prepare_with(PROGRAM, &numeric);
    assert!(prepared.is_none());
    let landscape_query = diagnostics
        .iter()
        .find(|diagnostic| diagnostic.code == Code::LandscapeQuery)
        .ok_or_else(|| messages(&diagnostics))?;
    // The diagnostic points into the `--query` text, its own source.
    assert_eq!(landscape_query.span.file, FileId(1));
    Ok(())
}

#[test]
fn a_missing_constitution_and_a_bad_set_clause_are_diagnostics() -> Result<(), String> {
    let (prepared, diagnostics) = prepare_with("a(X) :- over(X, red).\n", &Flags::default());
    assert!(prepared.is_none());
    assert!(diagnostics
        .iter()
        .any(|diagnostic| diagnostic.is_error() && diagnostic.message.contains("constitution")));
    let bad_set = Flags {
        set: vec!["velocity(z) ~ normal(0.5,".into()],
        ..Flags::default()
    };
    let (prepared, diagnostics) = prepare_with(PROGRAM, &bad_set);
    assert!(prepared.is_none());
    let first = diagnostics.first().ok_or("no diagnostic")?;
    // The set clause is source 1, so the diagnostic points into it, under its own label.
    assert_eq!(first.span.file, FileId(1));
    let two_clauses = Flags {
        set: vec!["velocity(z) ~ normal(0.5, 0.1). extra.".into()],
        ..Flags::default()
    };
    let (_, diagnostics) = prepare_with(PROGRAM, &two_clauses);
    assert!(diagnostics.iter().any(
        |diagnostic| diagnostic.code == Code::NotOneClause && diagnostic.span.file == FileId(1)
    ));
    Ok(())
}

/// The estimate `coco eval` checks against the memory budget before sampling is what `evaluate`
/// allocates: the columns it computes (not the ones it reads from the layers in place) and the values.
#[test]
fn the_estimate_counts_the_computed_columns_and_the_values() -> Result<(), String> {
    let (prepared, diagnostics) = prepare_with(PROGRAM, &Flags::default());
    let prepared = prepared.ok_or_else(|| messages(&diagnostics))?;
    let map = Map {
        features: vec![
            square("red", 0.0),
            square("green", 1.0),
            square("yellow", 2.0),
        ],
        frame_note: String::new(),
    };
    let grid = Grid::new([0.0, 0.0, 40.0, 30.0], 40, 30).map_err(|e| e.to_string())?;
    let star_map = sample(&map, &grid, &prepared, 3, 7)?;
    let columns = borrowed_input_columns(&prepared, &star_map, starmap::DEFAULT_MIN_SIGMA)?;
    // over(red), over(green) and the mean of distance(yellow) are read in place; its sigma is computed.
    let owned: Vec<usize> = columns
        .iter()
        .filter(|column| matches!(column, std::borrow::Cow::Owned(_)))
        .map(|column| column.len())
        .collect();
    assert_eq!(owned, vec![grid.n_cells()], "{} inputs", columns.len());
    assert_eq!(columns.len(), 4);
    let values = evaluate(&prepared, &star_map, starmap::DEFAULT_MIN_SIGMA)?;
    let allocated = (owned.iter().sum::<usize>() + values.len()) * std::mem::size_of::<f64>();
    assert_eq!(estimated_bytes(&prepared, grid.n_cells()), allocated);
    // The borrowed columns give the owned ones' values.
    let copied = input_columns(&prepared, &star_map, starmap::DEFAULT_MIN_SIGMA)?;
    assert!(columns
        .iter()
        .zip(&copied)
        .all(|(column, copy)| column.as_ref() == copy.as_slice()));
    Ok(())
}
