//! Landscapes of small programs over tiny certain maps, against values computed by hand.

use super::*;
use crate::grid::Grid;
use crate::map::{Feature, Map, MapConfig, Part};
use crate::starmap::{self, SampleConfig};
use std::collections::BTreeMap;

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

/// Red over [0, 1], green over [1, 2], a yellow point at (2.55, 0.5); cells of 1 m along y = 0.5.
fn landscape(request: &EvalRequest) -> Result<Vec<f64>, String> {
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
    let preparation = prepare(PROGRAM, request)?;
    let prepared = preparation
        .prepared
        .ok_or_else(|| format!("{:?}", preparation.diagnostics))?;
    let grid = Grid::new([0.0, 0.0, 4.0, 1.0], 4, 1).map_err(|e| e.to_string())?;
    let config = SampleConfig {
        n_samples: 2,
        seed: 0,
    };
    let star_map = starmap::build(
        &map,
        &MapConfig::default(),
        &grid,
        &prepared.keys,
        &config,
        &|| {},
    )
    .map_err(|e| e.to_string())?;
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
    let values = landscape(&EvalRequest::default())?;
    assert!(
        close(&values, &[0.0, 0.158_655_253_931, 0.0, 1.0]),
        "{values:?}"
    );
    Ok(())
}

#[test]
fn set_replaces_the_clauses_of_its_head() -> Result<(), String> {
    let request = EvalRequest {
        set_clauses: vec!["velocity(z) ~ normal(0.5, 0.1).".into()],
        ..EvalRequest::default()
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
    let prepared = prepare(PROGRAM, &EvalRequest::default())?
        .prepared
        .ok_or("no program")?;
    assert_eq!(prepared.query, "constitution(x,z)");
    let keys: Vec<String> = prepared.keys.iter().map(ToString::to_string).collect();
    assert_eq!(
        keys,
        ["over(X, green)", "over(X, red)", "distance(X, yellow)"]
    );
    let elsewhere = EvalRequest {
        query: Some("rule_1(home)".into()),
        set_clauses: vec!["constitution(X, Z) :- rule_1(home), rule_2(X), rule_3(X, Z).".into()],
        ..EvalRequest::default()
    };
    assert!(prepare(PROGRAM, &elsewhere).is_ok());
    let mixed = EvalRequest {
        set_clauses: vec!["constitution(X, Z) :- rule_1(home), rule_2(X), rule_3(X, Z).".into()],
        ..EvalRequest::default()
    };
    let error = prepare(PROGRAM, &mixed).err().unwrap_or_default();
    assert!(error.contains("reads the map at `home`"), "{error}");
    assert!(prepare(
        PROGRAM,
        &EvalRequest {
            query: Some("constitution(3, z)".into()),
            ..EvalRequest::default()
        }
    )
    .is_err());
    Ok(())
}

#[test]
fn a_missing_constitution_and_a_bad_set_clause_are_diagnostics() -> Result<(), String> {
    let preparation = prepare("a(X) :- over(X, red).\n", &EvalRequest::default())?;
    assert!(preparation.prepared.is_none());
    assert!(preparation
        .diagnostics
        .iter()
        .any(|diagnostic| diagnostic.is_error() && diagnostic.message.contains("constitution")));
    let bad_set = EvalRequest {
        set_clauses: vec!["velocity(z) ~ normal(0.5,".into()],
        ..EvalRequest::default()
    };
    let preparation = prepare(PROGRAM, &bad_set)?;
    assert!(preparation.prepared.is_none());
    let span = preparation
        .diagnostics
        .first()
        .map(|d| d.span.start)
        .unwrap_or(0);
    assert!(
        span as usize > PROGRAM.len(),
        "the diagnostic points into the set clause"
    );
    assert!(preparation.text.ends_with("velocity(z) ~ normal(0.5,"));
    Ok(())
}
