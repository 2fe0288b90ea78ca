//! The session's map: `:map`, the grid settings, landscapes and points, `:plot` and `:explain`.
//!
//! The StaR Map of the relations the queries read is sampled once and reused (a query that reads a new
//! relation adds its layer) until the map, the grid, the bounding box, the number of samples or the seed
//! changes; a query over the whole map then costs one compilation and one batch evaluation. A
//! point is evaluated as the one cell of a grid centred on it (`coco_eval::point`), which equals the
//! landscape at a cell centre.

use super::Session;
use coco_compiler::FrontConfig;
use coco_eval::explain::{self, ExplainConfig};
use coco_eval::grid::{parse_bbox, parse_grid_size, Grid, MAX_CELLS};
use coco_eval::landscape::{self, Prepared};
use coco_eval::landscape_output::{self, render_terminal, LandscapeMeta, Overlay};
use coco_eval::map::{self, Map, MapConfig};
use coco_eval::point;
use coco_eval::query;
use coco_eval::render::render_text;
use coco_eval::starmap::{self, RelationKey, SampleConfig, StarMap};
use coco_grammar::ast::{Term, TermKind};
use coco_grammar::{Code, Diagnostic, SourceMap, Span};
use std::collections::BTreeSet;
use std::path::PathBuf;
use std::sync::Arc;
use std::time::Instant;

/// Where a query is to be evaluated.
#[derive(Clone, Debug, PartialEq)]
pub(super) enum Location {
    /// Every cell of the grid (the location is a variable).
    Everywhere,
    /// One point written as `(X, Y)`.
    Point([f64; 2]),
    /// A point named with `:point`.
    Named(String, [f64; 2]),
}

/// The map attached to the session, its grid settings and the cached StaR Map. The map, the StaR Map and
/// the last landscape are shared (`Arc`), so that cloning the session for a query that may be cancelled
/// copies no grid.
#[derive(Clone, Debug)]
pub(super) struct MapState {
    attached: Option<Arc<Attached>>,
    grid_size: (usize, usize),
    bbox: Option<[f64; 4]>,
    samples: usize,
    seed: u64,
    cache: Option<Arc<StarMap>>,
    last: Option<Arc<LastLandscape>>,
    /// The last point a query was evaluated at (`:explain` without a point uses it).
    last_point: Option<[f64; 2]>,
}

#[derive(Debug)]
struct Attached {
    path: PathBuf,
    map: Map,
    config: MapConfig,
}

#[derive(Debug)]
struct LastLandscape {
    grid: Grid,
    values: Vec<f64>,
    query: String,
}

impl Default for MapState {
    fn default() -> MapState {
        MapState {
            attached: None,
            grid_size: (300, 300),
            bbox: None,
            samples: 25,
            seed: 0,
            cache: None,
            last: None,
            last_point: None,
        }
    }
}

impl MapState {
    pub(super) fn set_last_point(&mut self, point: Option<[f64; 2]>) {
        self.last_point = point;
    }

    pub(super) fn is_attached(&self) -> bool {
        self.attached.is_some()
    }

    pub(super) fn tags(&self) -> Vec<String> {
        self.attached
            .as_ref()
            .map(|attached| attached.map.tags().into_iter().collect())
            .unwrap_or_default()
    }

    /// Attaches a map (its embedded uncertainty config is read as `coco eval` reads it).
    pub(super) fn attach(&mut self, path: &str) -> String {
        if path.is_empty() {
            return match &self.attached {
                Some(attached) => format!(
                    "map '{}': {} features, tags {}\n",
                    attached.path.display(),
                    attached.map.features.len(),
                    self.tags().join(", ")
                ),
                None => {
                    "usage: :map MAP   (.geojson, or a .csv of boxes with its config)\n".to_string()
                }
            };
        }
        self.attach_with(PathBuf::from(path), &MapConfig::default())
    }

    /// Attaches a map read with `config` (the command line's map flags).
    pub(super) fn attach_with(&mut self, path: PathBuf, config: &MapConfig) -> String {
        match map::load(&path, config) {
            Ok((map, config)) => {
                let n_features = map.features.len();
                self.attached = Some(Arc::new(Attached {
                    path: path.clone(),
                    map,
                    config,
                }));
                self.cache = None;
                self.last = None;
                format!(
                    "map '{}': {n_features} features, tags {}\n",
                    path.display(),
                    self.tags().join(", ")
                )
            }
            Err(error) => format!("error: {}\n", error.message),
        }
    }

    pub(super) fn set_grid(&mut self, text: &str) -> String {
        if text.is_empty() {
            let (n_x, n_y) = self.grid_size;
            return format!("grid {n_x}x{n_y}\n");
        }
        match parse_grid_size(text) {
            Ok((n_x, n_y)) if n_x.saturating_mul(n_y) <= MAX_CELLS => {
                self.grid_size = (n_x, n_y);
                self.cache = None;
                format!("grid {n_x}x{n_y}\n")
            }
            Ok((n_x, n_y)) => {
                format!("error: a {n_x}x{n_y} grid has more than {MAX_CELLS} cells\n")
            }
            Err(reason) => format!("error: {reason}\n"),
        }
    }

    pub(super) fn set_bbox(&mut self, text: &str) -> String {
        if text.is_empty() {
            self.bbox = None;
            self.cache = None;
            return "bbox: the map's bounding box\n".to_string();
        }
        match parse_bbox(text) {
            Ok(bbox) => match Grid::new(bbox, 1, 1) {
                Ok(_) => {
                    self.bbox = Some(bbox);
                    self.cache = None;
                    format!("bbox {},{},{},{}\n", bbox[0], bbox[1], bbox[2], bbox[3])
                }
                Err(error) => format!("error: {error}\n"),
            },
            Err(reason) => format!("error: {reason}\n"),
        }
    }

    pub(super) fn set_samples(&mut self, text: &str) -> String {
        match text.parse::<usize>() {
            Ok(n) if (1..=100_000).contains(&n) => {
                self.samples = n;
                self.cache = None;
                format!("samples {n}\n")
            }
            _ if text.is_empty() => format!("samples {}\n", self.samples),
            _ => "usage: :samples N   (1 to 100000 map copies)\n".to_string(),
        }
    }

    pub(super) fn set_seed(&mut self, text: &str) -> String {
        match text.parse::<u64>() {
            Ok(seed) => {
                self.seed = seed;
                self.cache = None;
                format!("seed {seed}\n")
            }
            _ if text.is_empty() => format!("seed {}\n", self.seed),
            _ => "usage: :seed S   (a non-negative integer)\n".to_string(),
        }
    }

    fn sample_config(&self) -> SampleConfig {
        SampleConfig {
            n_samples: self.samples,
            seed: self.seed,
        }
    }

    fn grid(&self, attached: &Attached) -> Result<Grid, String> {
        let bbox = match self.bbox {
            Some(bbox) => bbox,
            None => attached
                .map
                .bbox()
                .ok_or_else(|| "the map has no coordinates".to_string())?,
        };
        let (n_x, n_y) = self.grid_size;
        Grid::new(bbox, n_x, n_y).map_err(|error| error.to_string())
    }

    /// The cached StaR Map for the landscape of `prepared`, (re)built when it lacks a relation the
    /// program reads. Its bytes are estimated before it is built, as `coco eval` does, with the landscape
    /// beside it (its computed columns and values, and the last landscape the session keeps), so one too
    /// large for the memory budget is an error naming its size instead of the session running out of
    /// memory.
    fn star_map(&mut self, prepared: &Prepared, memory_budget: usize) -> Result<&StarMap, String> {
        let keys = prepared.keys.as_slice();
        let attached = self
            .attached
            .as_ref()
            .ok_or_else(|| "no map is attached: use :map MAP".to_string())?;
        let has_all = self
            .cache
            .as_ref()
            .is_some_and(|cache| keys.iter().all(|key| cache.layer(key).is_some()));
        if !has_all {
            let grid = self.grid(attached)?;
            let mut all: BTreeSet<RelationKey> = starmap::all_keys(&attached.map, &attached.config)
                .into_iter()
                .collect();
            all.extend(keys.iter().cloned());
            if let Some(cache) = &self.cache {
                all.extend(cache.layers.iter().map(|layer| layer.key.clone()));
            }
            let all: Vec<RelationKey> = all.into_iter().collect();
            let beside = landscape::estimated_bytes(prepared, grid.n_cells())
                .saturating_add(grid.n_cells().saturating_mul(std::mem::size_of::<f64>()));
            let needed =
                starmap::estimated_bytes(&attached.map, &all, grid.n_cells(), self.samples)
                    .saturating_add(beside);
            if needed > memory_budget {
                let (needed_text, budget_text) =
                    crate::limits::bytes_over_budget_text(needed, memory_budget);
                return Err(format!(
                    "a StaR Map of {} cells x {} samples x {} relations and its landscape need about {}, more than the memory budget of {}; use fewer :samples or a coarser :grid, or start the REPL with a larger --memory-budget",
                    grid.n_cells(),
                    self.samples,
                    all.len(),
                    needed_text,
                    budget_text
                ));
            }
            let built = starmap::build(
                &attached.map,
                &attached.config,
                &grid,
                &all,
                &self.sample_config(),
                &|| {},
            )
            .map_err(|error| error.message)?;
            self.cache = Some(Arc::new(built));
        }
        self.cache
            .as_deref()
            .ok_or_else(|| "internal error: no StaR Map, please report".to_string())
    }

    /// `:plot OUT`: the last landscape with the `coco eval` writers (by extension).
    pub(super) fn plot(&self, path: &str, program_name: &str) -> String {
        if path.is_empty() {
            return "usage: :plot OUT   (.png, .npy, .tif or .csv)\n".to_string();
        }
        let Some(last) = &self.last else {
            return "no landscape yet: ask a query with the location as a variable first\n"
                .to_string();
        };
        let overlay = self
            .attached
            .as_ref()
            .map_or_else(Overlay::default, |attached| {
                Overlay::from_map(&attached.map)
            });
        let meta = LandscapeMeta {
            title: std::path::Path::new(program_name).file_name().map_or_else(
                || program_name.to_string(),
                |name| name.to_string_lossy().to_string(),
            ),
            query: format!("P({})", last.query),
        };
        match landscape_output::write_landscape(
            &PathBuf::from(path),
            &last.grid,
            &last.values,
            &overlay,
            &meta,
        ) {
            Ok(()) => format!("wrote {path}\n"),
            Err(error) => format!("error: {error}\n"),
        }
    }
}

impl Session {
    /// A query over the map: the landscape for a variable location, the value at a point otherwise.
    pub(super) fn answer_over_map(&mut self, goal: &str, location: Location) -> String {
        let started = Instant::now();
        let goal_text = match &location {
            Location::Named(name, [x, y]) => {
                replace_first_argument(goal, name, &format!("({x}, {y})"))
            }
            _ => goal.to_string(),
        };
        let (sources, _) = self.query_sources(&goal_text);
        let (prepared, diagnostics) =
            landscape::prepare_budgeted(&sources, &landscape_config(), &self.request());
        let errors: Vec<Diagnostic> = diagnostics.into_iter().filter(|d| d.is_error()).collect();
        let Some(prepared) = prepared.filter(|_| errors.is_empty()) else {
            let mut out = render_text(&errors, &sources, false);
            let unbound = variables_after_location(&goal_text);
            if !unbound.is_empty() {
                out.push_str(&format!(
                    "note: over a map only the location may be a variable; give {} a value (e.g. `constitution(X, z)`)\n",
                    unbound
                        .iter()
                        .map(|name| format!("`{name}`"))
                        .collect::<Vec<_>>()
                        .join(", ")
                ));
            }
            return out;
        };
        if !self.maps.is_attached() {
            if prepared.keys.is_empty() {
                // No relation of the map is read: the point does not matter.
                return self.answer_exactly(goal, &sources);
            }
            return "error: this query reads the map: attach one with `:map MAP` first\n"
                .to_string();
        }
        match prepared.point {
            Some(point) => self.answer_at_point(goal, &prepared, point),
            None => self.answer_landscape(goal, &prepared, started),
        }
    }

    fn answer_at_point(&mut self, goal: &str, prepared: &Prepared, point: [f64; 2]) -> String {
        let Some(attached) = &self.maps.attached else {
            return "error: no map is attached: use :map MAP\n".to_string();
        };
        match point::probability_at(
            prepared,
            &attached.map,
            &attached.config,
            point,
            &self.maps.sample_config(),
            starmap::DEFAULT_MIN_SIGMA,
        ) {
            Ok(probability) => {
                self.maps.last_point = Some(point);
                format!("{goal}: {probability:.12}\n")
            }
            Err(reason) => format!("error: {reason}\n"),
        }
    }

    fn answer_landscape(&mut self, goal: &str, prepared: &Prepared, started: Instant) -> String {
        let memory_budget = self.memory_budget();
        let values = match self
            .maps
            .star_map(prepared, memory_budget)
            .and_then(|star_map| {
                landscape::evaluate(prepared, star_map, starmap::DEFAULT_MIN_SIGMA)
                    .map(|values| (star_map.grid.clone(), values))
            }) {
            Ok(result) => result,
            Err(reason) => return format!("error: {reason}\n"),
        };
        let (grid, values) = values;
        if self.is_cancelled() {
            return "interrupted\n".to_string();
        }
        let (values, calibration) = match self.calibrated(&grid, values) {
            Ok(calibrated) => calibrated,
            Err(reason) => return format!("error: {reason}\n"),
        };
        let mut out = summary(goal, &grid, &values);
        if let Some(line) = calibration {
            out.push_str(&line);
        }
        if self.config.timings {
            out.push_str(&format!("  ({:.3} s)\n", started.elapsed().as_secs_f64()));
        }
        out.push_str(&render_terminal(
            &grid,
            &values,
            self.config.heat_map_width,
            self.config.style,
        ));
        self.maps.last = Some(Arc::new(LastLandscape {
            grid,
            values,
            query: prepared.query.clone(),
        }));
        out
    }

    /// `:explain QUERY`: the answer broken down through the rules, at the query's point (or the last
    /// point asked when its location is a variable).
    pub(super) fn explain(&mut self, goal: &str) -> String {
        let goal = goal
            .trim()
            .trim_start_matches("?-")
            .trim()
            .trim_end_matches('.');
        if goal.is_empty() {
            return "usage: :explain QUERY   e.g. :explain constitution((1.8, 1.4), z)\n"
                .to_string();
        }
        let (sources, query_file) = self.query_sources(goal);
        let (atom, diagnostics) = coco_grammar::parse_atom(query_file, goal);
        let Some(mut atom) = atom else {
            return render_text(&diagnostics, &sources, false);
        };
        let location = self.location_of(&atom);
        let point = match location {
            Some(Location::Point(point)) | Some(Location::Named(_, point)) => Some(point),
            Some(Location::Everywhere) => match self.maps.last_point {
                Some(point) => Some(point),
                None => {
                    return "no point to explain at: give one, e.g. :explain constitution((1.8, 1.4), z)\n"
                        .to_string()
                }
            },
            None => None,
        };
        if let (Some([x, y]), TermKind::Compound(_, args)) = (point, &mut atom.kind) {
            if let Some(first) = args.first_mut() {
                let number = |value: f64| Term::new(TermKind::Float(value), first.span);
                *first = Term::new(
                    TermKind::Compound(",".to_string(), vec![number(x), number(y)]),
                    first.span,
                );
            }
        }
        let program_sources = self.program_sources();
        let analysis = self.program_analysis();
        let sample_config = self.maps.sample_config();
        let attached = self.maps.attached.as_ref();
        let request = self.request();
        let mut evaluate = |run: &SourceMap| -> Result<Vec<(String, f64)>, Vec<Diagnostic>> {
            match (point, attached) {
                (Some(_), Some(attached)) => {
                    let (prepared, diagnostics) =
                        landscape::prepare_budgeted(run, &landscape_config(), &request);
                    let prepared = prepared.ok_or(diagnostics)?;
                    let point = prepared.point.ok_or_else(|| vec![internal("no point")])?;
                    point::probability_at(
                        &prepared,
                        &attached.map,
                        &attached.config,
                        point,
                        &sample_config,
                        starmap::DEFAULT_MIN_SIGMA,
                    )
                    .map(|probability| vec![(prepared.query.clone(), probability)])
                    .map_err(|reason| vec![internal(&reason)])
                }
                _ => {
                    let (compiled, diagnostics) = query::compile(run, &request);
                    let compiled = compiled.ok_or(diagnostics)?;
                    let answers = query::answer(&compiled).map_err(|d| vec![*d])?;
                    Ok(answers
                        .into_iter()
                        .map(|answer| (answer.atom, answer.probability))
                        .collect())
                }
            }
        };
        let explained = explain::explain(
            &program_sources,
            analysis.program(),
            &atom,
            point.is_some(),
            ExplainConfig::default(),
            &mut evaluate,
        );
        match explained {
            Ok(explanation) => {
                let place = |span: Span| {
                    let line = program_sources
                        .get(span.file)
                        .map_or(0, |source| source.line_col(span.start).0);
                    format!("{}:{line}", program_sources.name(span.file))
                };
                explanation.render(&place)
            }
            Err(error) => {
                let errors: Vec<Diagnostic> = error
                    .diagnostics
                    .into_iter()
                    .filter(|d| d.is_error())
                    .collect();
                render_text(&errors, &error.sources, false)
            }
        }
    }
}

/// The front end's config for a session's map queries: the location bound per cell, no entry clause
/// required.
fn landscape_config() -> FrontConfig {
    FrontConfig {
        require_constitution: false,
        location_atom: Some(landscape::CELL_ATOM),
    }
}

impl Session {
    /// `:plan X1,Y1 X2,Y2`: A* over (x, y, v) through one landscape per speed (0.2, 0.5, 1.0 m/s, the
    /// perception `velocity(z) ~ normal(V, 0.05).`), as `coco plan` does with its defaults.
    pub(super) fn plan(&mut self, argument: &str) -> String {
        let usage = "usage: :plan X1,Y1 X2,Y2   (start and goal in metres)\n".to_string();
        let points: Vec<Option<[f64; 2]>> = argument
            .split_whitespace()
            .map(coco_eval::grid::parse_point)
            .collect();
        let [Some(start), Some(goal)] = points.as_slice() else {
            return usage;
        };
        let Some(attached) = &self.maps.attached else {
            return "error: no map is attached: use :map MAP\n".to_string();
        };
        let grid = match self.maps.grid(attached) {
            Ok(grid) => grid,
            Err(reason) => return format!("error: {reason}\n"),
        };
        let constitution = coco_plan::landscapes::Constitution {
            file_name: self.name(),
            text: self.program_text_for_tools(),
        };
        let source = coco_plan::landscapes::LandscapeSource {
            map: &attached.map,
            map_config: &attached.config,
            grid: &grid,
            sample_config: self.maps.sample_config(),
            min_sigma: starmap::DEFAULT_MIN_SIGMA,
        };
        let speeds = vec![0.2, 0.5, 1.0];
        let planned = coco_plan::landscapes::speed_landscapes(
            &constitution,
            coco_plan::landscapes::DEFAULT_PERCEPTION,
            &speeds,
            None,
            &source,
        )
        .and_then(|landscapes| {
            let graph = coco_plan::graph::PlanGraph::new(
                grid.clone(),
                speeds.clone(),
                coco_plan::graph::Landscapes::per_speed(landscapes.values),
                coco_plan::graph::PlanConfig::default(),
            )?;
            let plan = coco_plan::astar::astar(&graph, *start, *goal)?;
            Ok(coco_plan::path::Path::from_plan(&graph, &plan))
        });
        match planned {
            Ok(path) => {
                let lowest = path
                    .waypoints
                    .iter()
                    .map(|waypoint| waypoint.compliance)
                    .fold(f64::INFINITY, f64::min);
                let mut out = format!(
                    "path of {} waypoints: {:.2} m in {:.1} s, cost {:.3}, lowest compliance {lowest:.3}\n",
                    path.waypoints.len(),
                    path.length(),
                    path.duration(),
                    path.cost
                );
                // The speed segments: where the commanded speed changes.
                let mut previous = f64::NAN;
                for waypoint in &path.waypoints {
                    if waypoint.speed != previous {
                        out.push_str(&format!(
                            "  from ({:.2}, {:.2}) at {} m/s\n",
                            waypoint.x, waypoint.y, waypoint.speed
                        ));
                        previous = waypoint.speed;
                    }
                }
                out
            }
            Err(error) => format!("error: {}\n", error.to_string().trim_end()),
        }
    }
}

fn internal(what: &str) -> Diagnostic {
    Diagnostic::new(
        Code::Internal,
        Span::default(),
        format!("internal error: {what}, please report"),
    )
}

/// The variables of a goal other than its first argument (the location), in order of appearance.
fn variables_after_location(goal: &str) -> Vec<String> {
    let (Some(atom), _) = coco_grammar::parse_atom(coco_grammar::FileId::default(), goal) else {
        return Vec::new();
    };
    let mut names = Vec::new();
    for arg in atom.args().iter().skip(1) {
        arg.collect_variables(&mut names);
    }
    names.retain(|name| name != "_");
    names
}

/// `goal` with its first argument (the text `name`) written as `replacement`.
fn replace_first_argument(goal: &str, name: &str, replacement: &str) -> String {
    match goal.split_once('(') {
        Some((functor, rest)) => {
            let rest = rest.trim_start();
            match rest.strip_prefix(name) {
                Some(after) => format!("{functor}({replacement}{after}"),
                None => goal.to_string(),
            }
        }
        None => goal.to_string(),
    }
}

/// One line of figures: min, mean, max, and the share of the area at or above 0.5 and 0.9.
fn summary(goal: &str, grid: &Grid, values: &[f64]) -> String {
    let finite: Vec<f64> = values.iter().copied().filter(|v| !v.is_nan()).collect();
    if finite.is_empty() {
        return format!("{goal}: no cell has a value (the evidence is impossible everywhere)\n");
    }
    let n = finite.len() as f64;
    let min = finite.iter().copied().fold(f64::INFINITY, f64::min);
    let max = finite.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let mean = finite.iter().sum::<f64>() / n;
    let share =
        |threshold: f64| 100.0 * finite.iter().filter(|&&v| v >= threshold).count() as f64 / n;
    format!(
        "{goal} over {}x{} cells: min {min:.3}, mean {mean:.3}, max {max:.3}; P >= 0.5 on {:.1}% of the area, P >= 0.9 on {:.1}%\n",
        grid.n_x,
        grid.n_y,
        share(0.5),
        share(0.9)
    )
}

#[cfg(test)]
mod tests {
    use super::super::Session;
    use coco_eval::query::QueryRequest;

    /// A landscape is refused before its StaR Map is sampled when the two do not fit the session's
    /// memory budget together, with the size in the message; a coarser grid then fits.
    #[test]
    fn a_landscape_over_the_memory_budget_is_an_error_naming_its_size() {
        let squares = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../tests/starmap/squares.geojson"
        );
        let purple = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../tests/starmap/purple.coco"
        );
        let limits = coco_compiler::Limits {
            max_bytes: 70 << 20,
            ..coco_compiler::Limits::default()
        };
        let mut session = Session::new().with_budget(QueryRequest {
            limits: Some(limits),
            ..QueryRequest::default()
        });
        for line in [
            format!(":map {squares}"),
            ":grid 1000x1000".to_string(),
            format!(":load {purple}"),
        ] {
            let (out, _) = session.eval_line(&line);
            assert!(!out.contains("error"), "{line}: {out}");
        }
        let (out, _) = session.eval_line("?- constitution(X, z).");
        assert!(
            out.contains("and its landscape need about")
                && out.contains("more than the memory budget of 70.0 MiB"),
            "{out}"
        );
        session.eval_line(":grid 100x100");
        let (out, _) = session.eval_line("?- constitution(X, z).");
        assert!(out.contains("over 100x100 cells"), "{out}");
    }
}
