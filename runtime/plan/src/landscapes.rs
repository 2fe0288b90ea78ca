//! The compliance landscapes the planner reads, one per speed, from a constitution and a map.
//!
//! The speed enters the constitution through its perception: a template clause with the placeholder
//! `{v}`, e.g. `velocity(z) ~ normal({v}, 0.05).`, is filled in with each speed and replaces the file's
//! clauses of the same head (the `--set` mechanism of `coco eval`, `coco_eval::landscape::prepare`).
//! The program is compiled once per speed; the StaR Map of the relations it reads is sampled once and
//! shared by all speeds (the relations do not depend on the speed). [`point_compliance`] evaluates the
//! same program at one arbitrary point: a StaR Map of a single cell centred on the point, with the same
//! seed, so at a cell centre it gives the value the grid landscape has there.

use crate::error::PlanError;
use coco_eval::grid::Grid;
use coco_eval::landscape::{self, Prepared};
use coco_eval::map::{Map, MapConfig};
use coco_eval::starmap::{self, SampleConfig, StarMap};

/// The default perception template: the measured speed as a narrow normal around the commanded one.
pub const DEFAULT_PERCEPTION: &str = "velocity(z) ~ normal({v}, 0.05).";

/// A constitution's text and the name its diagnostics are reported under.
#[derive(Clone, Debug)]
pub struct Constitution {
    pub file_name: String,
    pub text: String,
}

/// The perception clause for one speed: `{v}` replaced by the speed in m/s.
pub fn perception_clause(template: &str, speed: f64) -> Result<String, PlanError> {
    if !template.contains("{v}") {
        return Err(PlanError::Config(format!(
            "the perception template `{template}` has no `{{v}}` for the speed"
        )));
    }
    Ok(template.replace("{v}", &format!("{speed}")))
}

/// Compiles the constitution with the perception set for `speed`; diagnostics become one error text.
pub fn prepare_for_speed(
    constitution: &Constitution,
    template: &str,
    speed: f64,
    query: Option<&str>,
) -> Result<Prepared, PlanError> {
    let flags = coco_compiler::Flags {
        set: vec![perception_clause(template, speed)?],
        queries: query.map(str::to_string).into_iter().collect(),
        evidence: Vec::new(),
    };
    let sources = coco_compiler::flag_sources(&constitution.file_name, &constitution.text, &flags);
    let (prepared, diagnostics) = landscape::prepare(&sources);
    let has_errors = diagnostics.iter().any(|diagnostic| diagnostic.is_error());
    match prepared {
        Some(prepared) if !has_errors => Ok(prepared),
        _ => Err(PlanError::Input(coco_eval::render::render_text(
            &diagnostics,
            &sources,
            false,
        ))),
    }
}

/// What the landscapes are built from besides the constitution.
#[derive(Clone, Debug)]
pub struct LandscapeSource<'a> {
    pub map: &'a Map,
    pub map_config: &'a MapConfig,
    pub grid: &'a Grid,
    pub sample_config: SampleConfig,
    pub min_sigma: f64,
}

/// One landscape per speed over the grid, and the StaR Map they share.
#[derive(Clone, Debug)]
pub struct SpeedLandscapes {
    pub speeds: Vec<f64>,
    pub values: Vec<Vec<f64>>,
    pub star_map: StarMap,
    /// The programs, one per speed (for point evaluations along tracks).
    pub programs: Vec<Prepared>,
}

/// Compiles per speed, samples the StaR Map once, evaluates every speed over the grid.
pub fn speed_landscapes(
    constitution: &Constitution,
    template: &str,
    speeds: &[f64],
    query: Option<&str>,
    source: &LandscapeSource<'_>,
) -> Result<SpeedLandscapes, PlanError> {
    let programs = speeds
        .iter()
        .map(|&speed| prepare_for_speed(constitution, template, speed, query))
        .collect::<Result<Vec<_>, _>>()?;
    let mut keys: Vec<_> = programs
        .iter()
        .flat_map(|program| program.keys.iter().cloned())
        .collect();
    keys.sort();
    keys.dedup();
    let star_map = starmap::build(
        source.map,
        source.map_config,
        source.grid,
        &keys,
        &source.sample_config,
        &|| {},
    )
    .map_err(|error| PlanError::Input(error.message))?;
    let values = programs
        .iter()
        .map(|program| {
            landscape::evaluate(program, &star_map, source.min_sigma).map_err(PlanError::Input)
        })
        .collect::<Result<Vec<_>, _>>()?;
    Ok(SpeedLandscapes {
        speeds: speeds.to_vec(),
        values,
        star_map,
        programs,
    })
}

/// `P(query)` of a compiled program at one point, from a StaR Map of one cell centred on it.
pub fn point_compliance(
    program: &Prepared,
    point: [f64; 2],
    source: &LandscapeSource<'_>,
) -> Result<f64, PlanError> {
    // Half a micrometre: small enough that the cell is the point, large enough to be a valid grid.
    let half = 5e-7 * (1.0 + point[0].abs().max(point[1].abs()));
    let grid = Grid::new(
        [
            point[0] - half,
            point[1] - half,
            point[0] + half,
            point[1] + half,
        ],
        1,
        1,
    )
    .map_err(|error| PlanError::Input(format!("({}, {}): {error}", point[0], point[1])))?;
    let star_map = starmap::build(
        source.map,
        source.map_config,
        &grid,
        &program.keys,
        &source.sample_config,
        &|| {},
    )
    .map_err(|error| PlanError::Input(error.message))?;
    let values =
        landscape::evaluate(program, &star_map, source.min_sigma).map_err(PlanError::Input)?;
    Ok(values.first().copied().unwrap_or(f64::NAN))
}
