//! The paper's flight experiment: plan on the testbed map with the baseline and with CoCo at each
//! commanded speed, fly every plan in simulation with recorded tracking errors, count the crashes.
//!
//! The config is TOML ([`ExperimentConfig`], e.g. examples/testbed/experiment.toml); its paths are
//! relative to the config file. The run: one StaR Map of the map and one landscape per speed
//! ([`crate::landscapes::speed_landscapes`]); the recorded errors of the flight logs by speed
//! ([`crate::flight_log`]); then per speed a baseline plan (the planner's `[baseline]` weights on the
//! uncalibrated landscape: by default alpha = 0, the shortest time through every cell that is compliant
//! enough, as a planner without doubt does) and a CoCo plan (the `[coco]` weights on the landscapes
//! calibrated per heading by a [`Calibrator`]: the learned doubt model of the config's `doubt` key, or
//! without one the empirical error blur of the recorded errors); finally the dynamic-speed
//! mode, where CoCo plans over all speeds at once and picks the speed per segment. Every plan is flown
//! `flights` times ([`crate::simulate`]); the seed of each run is derived from the config's seed, the
//! planner and the speed, so each row of the table is reproducible by itself. The table, a CSV of it,
//! and a PNG per plan are written to the output folder.

use crate::astar::{astar, Plan};
use crate::calibrate::{first_order_tracking, Calibrator, EmpiricalErrorBlur};
use crate::error::PlanError;
use crate::flight_log::{read_folder, ErrorLibrary, LogFilter, DEFAULT_MIN_HEIGHT};
use crate::graph::{Landscapes, PlanConfig, PlanGraph};
use crate::landscapes::{speed_landscapes, Constitution, LandscapeSource, DEFAULT_PERCEPTION};
use crate::learned::{calibrate_speeds, LoadedDoubt};
use crate::output::write_atomically;
use crate::path::Path;
use crate::picture::{overlay_of, path_picture};
use crate::repair::{plan_clear_of_cut_corners, TrackingCheck, DEFAULT_TRACK_COMPLIANCE};
use crate::simulate::{fly_many, Obstacles, SimulationConfig};
use coco_eval::grid::Grid;
use coco_eval::landscape_output::{write_png, LandscapeMeta};
use coco_eval::map::{self, MapConfig};
use coco_eval::starmap::{SampleConfig, DEFAULT_MIN_SIGMA};
use serde::Deserialize;
use std::path::{Path as FilePath, PathBuf};

/// The weights of one planner.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct PlannerWeights {
    pub alpha: f64,
    #[serde(default = "one")]
    pub beta: f64,
    #[serde(default)]
    pub min_compliance: f64,
    #[serde(default)]
    pub energy_weight: f64,
    #[serde(default = "speed_change_time")]
    pub speed_change_time: f64,
}

fn one() -> f64 {
    1.0
}

fn speed_change_time() -> f64 {
    0.1
}

impl PlannerWeights {
    fn config(&self) -> PlanConfig {
        PlanConfig {
            alpha: self.alpha,
            beta: self.beta,
            energy_weight: self.energy_weight,
            speed_change_time: self.speed_change_time,
            min_compliance: self.min_compliance,
        }
    }
}

/// `experiment.toml`.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ExperimentConfig {
    pub constitution: PathBuf,
    pub map: PathBuf,
    /// The flights folder (`<planner>-<speed>/*.csv`).
    pub logs: PathBuf,
    /// Where the table and the pictures go.
    pub output: PathBuf,
    pub start: [f64; 2],
    pub goal: [f64; 2],
    pub speeds: Vec<f64>,
    pub flights: usize,
    pub seed: u64,
    /// Columns x rows of the planning grid over `bbox`.
    pub grid: [usize; 2],
    /// The flying area `[x_min, y_min, x_max, y_max]`; without it the map's bounding box.
    pub bbox: Option<[f64; 4]>,
    #[serde(default = "default_samples")]
    pub samples: usize,
    #[serde(default = "default_perception")]
    pub perception: String,
    /// The drone's footprint radius, metres.
    pub radius: f64,
    /// Tags the footprint must not touch (obstacles with height).
    pub obstacle_tags: Vec<String>,
    /// Tags the centre must not enter (no-fly zones on the floor).
    #[serde(default)]
    pub no_fly_tags: Vec<String>,
    /// A map config (TOML or JSON) for reading the map, e.g. the pixel scale of a box CSV.
    pub map_config: Option<PathBuf>,
    #[serde(default = "default_time_step")]
    pub time_step: f64,
    #[serde(default = "default_offsets")]
    pub calibration_offsets: usize,
    #[serde(default = "default_min_height")]
    pub min_height: f64,
    /// A flight log ends at its first error longer than this (metres): after a collision the drone's
    /// records are no tracking errors. Without it every cruising row counts.
    pub max_tracking_error: Option<f64>,
    /// How many times CoCo may re-plan around corners its tracking lag would cut (1: never).
    #[serde(default = "default_repair_rounds")]
    pub repair_rounds: usize,
    /// The share of its set-point path's compliance CoCo's nominal track must keep in the repair loop
    /// (`repair::TrackingCheck::threshold`).
    #[serde(default = "default_track_compliance")]
    pub track_compliance: f64,
    /// The table reports where each path crosses this x (which route it took).
    pub route_probe_x: Option<f64>,
    /// A learned doubt model (`coco doubt fit`) that calibrates CoCo's landscapes per speed and move
    /// heading; without it the recorded errors of `logs` are the stand-in ([`EmpiricalErrorBlur`]).
    pub doubt: Option<PathBuf>,
    /// The model's other doubt features, e.g. `controller=tuning_0` (velocity and heading are set per
    /// speed layer and move).
    #[serde(default)]
    pub theta: String,
    pub baseline: PlannerWeights,
    pub coco: PlannerWeights,
}

fn default_samples() -> usize {
    25
}

fn default_perception() -> String {
    DEFAULT_PERCEPTION.to_string()
}

fn default_time_step() -> f64 {
    0.1
}

fn default_offsets() -> usize {
    64
}

fn default_repair_rounds() -> usize {
    30
}

fn default_track_compliance() -> f64 {
    DEFAULT_TRACK_COMPLIANCE
}

fn default_min_height() -> f64 {
    DEFAULT_MIN_HEIGHT
}

impl ExperimentConfig {
    /// Parses the TOML text; paths stay as written (see [`ExperimentConfig::resolve`]).
    pub fn from_toml(text: &str, file_name: &str) -> Result<ExperimentConfig, PlanError> {
        let config: ExperimentConfig = toml::from_str(text)
            .map_err(|error| PlanError::Input(format!("{file_name}: {error}")))?;
        config.check(file_name)?;
        Ok(config)
    }

    fn check(&self, file_name: &str) -> Result<(), PlanError> {
        let problem = |message: String| Err(PlanError::Input(format!("{file_name}: {message}")));
        if self.speeds.is_empty() || self.speeds.iter().any(|v| !(v.is_finite() && *v > 0.0)) {
            return problem("`speeds` must be a non-empty list of positive m/s".to_string());
        }
        if self.flights == 0 {
            return problem("`flights` must be at least 1".to_string());
        }
        if !(self.radius.is_finite() && self.radius > 0.0) {
            return problem(format!("`radius` must be positive, got {}", self.radius));
        }
        if !(self.time_step.is_finite() && self.time_step > 0.0) {
            return problem(format!(
                "`time_step` must be positive, got {}",
                self.time_step
            ));
        }
        if let Some([x_min, y_min, x_max, y_max]) = self.bbox {
            if !([x_min, y_min, x_max, y_max].iter().all(|v| v.is_finite())
                && x_min < x_max
                && y_min < y_max)
            {
                return problem(format!(
                    "`bbox` must be [x_min, y_min, x_max, y_max] with min < max, got {:?}",
                    [x_min, y_min, x_max, y_max]
                ));
            }
        }
        if !(self.track_compliance > 0.0 && self.track_compliance <= 1.0) {
            return problem(format!(
                "`track_compliance` must be a share in (0, 1], got {}",
                self.track_compliance
            ));
        }
        if self.grid[0] == 0
            || self.grid[1] == 0
            || self.samples == 0
            || self.calibration_offsets == 0
        {
            return problem(
                "`grid`, `samples` and `calibration_offsets` must be positive".to_string(),
            );
        }
        Ok(())
    }

    /// Makes the relative paths relative to the folder of the config file.
    pub fn resolve(&mut self, config_folder: &FilePath) {
        for path in [
            &mut self.constitution,
            &mut self.map,
            &mut self.logs,
            &mut self.output,
        ]
        .into_iter()
        .chain(self.map_config.as_mut())
        .chain(self.doubt.as_mut())
        {
            if path.is_relative() {
                *path = config_folder.join(&*path);
            }
        }
    }
}

/// One row of the table.
#[derive(Clone, Debug, PartialEq)]
pub struct ExperimentRow {
    pub planner: String,
    /// `None` for the dynamic-speed mode.
    pub speed: Option<f64>,
    pub flights: usize,
    pub crashes: usize,
    pub length: f64,
    pub duration: f64,
    pub route_y: Option<f64>,
    /// Crashes by the tag hit, sorted by tag.
    pub crashes_by_tag: std::collections::BTreeMap<String, usize>,
    pub picture: PathBuf,
}

/// The experiment's result.
#[derive(Clone, Debug, PartialEq)]
pub struct ExperimentReport {
    pub rows: Vec<ExperimentRow>,
    pub calibrator: String,
    pub n_recorded_errors: Vec<(f64, usize)>,
    /// The simulated drone's tracking per speed (`SpeedErrors::dynamics`), described.
    pub tracking: Vec<(f64, String)>,
}

/// Where a path crosses `x` first (the y of the route taken).
fn crossing_y(path: &Path, x: f64) -> Option<f64> {
    path.waypoints.windows(2).find_map(|pair| {
        let (a, b) = (&pair[0], &pair[1]);
        if (a.x - x) * (b.x - x) <= 0.0 && a.x != b.x {
            Some(a.y + (x - a.x) / (b.x - a.x) * (b.y - a.y))
        } else {
            None
        }
    })
}

/// The per-run seed: the config's seed mixed with the planner and speed indices.
fn run_seed(seed: u64, planner: u64, speed_idx: u64) -> u64 {
    seed.wrapping_mul(0x9E37_79B9_7F4A_7C15)
        .wrapping_add(planner * 1_000_003 + speed_idx * 7919 + 1)
}

/// The worst heading's value per cell: what a picture of a heading-dependent landscape shows.
fn worst_heading(per_heading: &[Vec<f64>]) -> Vec<f64> {
    let n_cells = per_heading.first().map_or(0, Vec::len);
    (0..n_cells)
        .map(|cell| {
            per_heading
                .iter()
                .map(|layer| layer.get(cell).copied().unwrap_or(0.0))
                .fold(1.0, f64::min)
        })
        .collect()
}

/// Runs the experiment; `progress` receives one line per finished step.
pub fn run(
    config: &ExperimentConfig,
    library: Option<ErrorLibrary>,
    progress: &mut dyn FnMut(&str),
) -> Result<ExperimentReport, PlanError> {
    let text = std::fs::read_to_string(&config.constitution).map_err(|error| {
        PlanError::Io(format!(
            "cannot read '{}': {error}",
            config.constitution.display()
        ))
    })?;
    let constitution = Constitution {
        file_name: config.constitution.display().to_string(),
        text,
    };
    let base_config = match &config.map_config {
        Some(path) => {
            MapConfig::from_file(path).map_err(|error| PlanError::Input(error.message))?
        }
        None => MapConfig::default(),
    };
    let (map, map_config) =
        map::load(&config.map, &base_config).map_err(|error| PlanError::Input(error.message))?;
    let bbox = match config.bbox {
        Some(bbox) => bbox,
        None => map
            .bbox()
            .ok_or_else(|| PlanError::Input("the map has no coordinates".to_string()))?,
    };
    let grid = Grid::new(bbox, config.grid[0], config.grid[1])
        .map_err(|error| PlanError::Input(error.to_string()))?;
    let source = LandscapeSource {
        map: &map,
        map_config: &map_config,
        grid: &grid,
        sample_config: SampleConfig {
            n_samples: config.samples,
            seed: config.seed,
        },
        min_sigma: DEFAULT_MIN_SIGMA,
    };
    let landscapes = speed_landscapes(
        &constitution,
        &config.perception,
        &config.speeds,
        None,
        &source,
    )?;
    progress(&format!(
        "landscapes: {} speeds over {}x{} cells",
        config.speeds.len(),
        grid.n_x,
        grid.n_y
    ));
    let library = match library {
        Some(library) => library,
        None => read_folder(
            &config.logs,
            &LogFilter {
                min_height: config.min_height,
                max_error: config.max_tracking_error.unwrap_or(f64::INFINITY),
            },
        )?,
    };
    let n_recorded_errors: Vec<(f64, usize)> = library
        .speeds
        .iter()
        .map(|errors| (errors.speed, errors.n_errors()))
        .collect();
    let tracking: Vec<(f64, String)> = library
        .speeds
        .iter()
        .map(|errors| {
            let described = errors.dynamics().map_or("none".to_string(), |dynamics| {
                format!(
                    "{} (lag {:.2} m)",
                    dynamics.describe(),
                    dynamics.steady_lag(errors.speed)
                )
            });
            (errors.speed, described)
        })
        .collect();
    let empirical = EmpiricalErrorBlur {
        library: &library,
        n_offsets: config.calibration_offsets,
        seed: config.seed,
    };
    let loaded = match &config.doubt {
        Some(model_path) => Some(LoadedDoubt::load(
            model_path,
            &constitution.text,
            &config.theta,
        )?),
        None => None,
    };
    let learned = loaded.as_ref().map(LoadedDoubt::calibrator);
    let calibrator: &dyn Calibrator = match &learned {
        Some(learned) => learned,
        None => &empirical,
    };
    let calibrated = calibrate_speeds(calibrator, &grid, &config.speeds, &landscapes.values)?;
    progress(&format!("calibrated: {}", calibrator.describe()));
    let obstacles = Obstacles::from_map(&map, &config.obstacle_tags, &config.no_fly_tags);
    if obstacles.is_empty() {
        return Err(PlanError::Input(format!(
            "the map has no polygons tagged {} to crash into",
            [config.obstacle_tags.clone(), config.no_fly_tags.clone()]
                .concat()
                .join(", ")
        )));
    }
    let simulation = SimulationConfig {
        radius: config.radius,
        time_step: config.time_step,
    };
    let overlay = overlay_of(&map);
    let mut rows = Vec::new();
    let mut fly_and_record = |planner: &str,
                              planner_idx: u64,
                              speed_idx: usize,
                              speed: Option<f64>,
                              graph: &PlanGraph,
                              plan: &Plan,
                              picture_landscape: &[f64]|
     -> Result<(), PlanError> {
        let path = Path::from_plan(graph, plan);
        let outcomes = fly_many(
            &path,
            &library,
            &obstacles,
            &simulation,
            config.flights,
            run_seed(config.seed, planner_idx, speed_idx as u64),
        )?;
        let crashes = outcomes.iter().filter(|o| o.crash.is_some()).count();
        let mut crashes_by_tag = std::collections::BTreeMap::new();
        for (tag, _, _) in outcomes.iter().filter_map(|outcome| outcome.crash.as_ref()) {
            *crashes_by_tag.entry(tag.clone()).or_insert(0) += 1;
        }
        let label = speed.map_or("dynamic".to_string(), |v| format!("{v}"));
        let picture = config.output.join(format!("{planner}-{label}.png"));
        let meta = LandscapeMeta {
            title: format!(
                "{planner} {}: {crashes} of {} flights crash",
                speed.map_or("at dynamic speed".to_string(), |v| format!("at {v} m/s")),
                config.flights
            ),
            query: format!(
                "alpha {}, beta {}, length {:.2} m, {:.1} s",
                graph.config.alpha,
                graph.config.beta,
                path.length(),
                path.duration()
            ),
        };
        let image = path_picture(
            &grid,
            picture_landscape,
            &overlay,
            &meta,
            &[&path],
            &config.speeds,
            &outcomes,
        );
        write_png(&picture, &image).map_err(|error| PlanError::Io(error.to_string()))?;
        path.write_csv(&config.output.join(format!("{planner}-{label}.csv")))?;
        progress(&format!(
            "{planner} {label}: {crashes}/{} crashes, {:.2} m, {:.1} s",
            config.flights,
            path.length(),
            path.duration()
        ));
        rows.push(ExperimentRow {
            planner: planner.to_string(),
            speed,
            flights: config.flights,
            crashes,
            length: path.length(),
            duration: path.duration(),
            route_y: config.route_probe_x.and_then(|x| crossing_y(&path, x)),
            crashes_by_tag,
            picture,
        });
        Ok(())
    };
    if !config.output.is_dir() {
        std::fs::create_dir_all(&config.output).map_err(|error| {
            PlanError::Io(format!(
                "cannot create '{}': {error}",
                config.output.display()
            ))
        })?;
    }
    for (speed_idx, (&speed, values)) in config.speeds.iter().zip(&landscapes.values).enumerate() {
        let graph = PlanGraph::new(
            grid.clone(),
            vec![speed],
            Landscapes::per_speed(vec![values.clone()]),
            config.baseline.config(),
        )?;
        let plan = astar(&graph, config.start, config.goal)?;
        fly_and_record("baseline", 0, speed_idx, Some(speed), &graph, &plan, values)?;
    }
    // CoCo re-plans around the corners its own tracking lag would cut (`repair`), with the time
    // constant its calibrator knows.
    let dynamics_of = first_order_tracking(calibrator, &config.speeds);
    let check = TrackingCheck {
        dynamics_of: &dynamics_of,
        time_step: config.time_step,
        max_rounds: config.repair_rounds,
        threshold: config.track_compliance,
    };
    let mut repairs = Vec::new();
    for (speed_idx, (&speed, per_heading)) in config.speeds.iter().zip(&calibrated).enumerate() {
        let repaired = plan_clear_of_cut_corners(
            &grid,
            &[speed],
            vec![per_heading.clone()],
            &config.coco.config(),
            config.start,
            config.goal,
            &check,
        )?;
        repairs.push((Some(speed), repaired.report.clone()));
        fly_and_record(
            "coco",
            1,
            speed_idx,
            Some(speed),
            &repaired.graph,
            &repaired.plan,
            &worst_heading(per_heading),
        )?;
    }
    let repaired = plan_clear_of_cut_corners(
        &grid,
        &config.speeds,
        calibrated.clone(),
        &config.coco.config(),
        config.start,
        config.goal,
        &check,
    )?;
    repairs.push((None, repaired.report.clone()));
    let fastest = config
        .speeds
        .iter()
        .enumerate()
        .max_by(|a, b| a.1.total_cmp(b.1))
        .map_or(0, |(idx, _)| idx);
    let picture_landscape = calibrated
        .get(fastest)
        .map(|layers| worst_heading(layers))
        .unwrap_or_default();
    fly_and_record(
        "coco",
        2,
        config.speeds.len(),
        None,
        &repaired.graph,
        &repaired.plan,
        &picture_landscape,
    )?;
    for (speed, report) in &repairs {
        progress(&format!(
            "coco {}: {} plan(s), {} states penalised around cut corners, {:?}",
            speed.map_or("dynamic".to_string(), |v| format!("{v}")),
            report.rounds,
            report.penalised_states,
            report.outcome
        ));
    }
    let report = ExperimentReport {
        rows,
        calibrator: calibrator.describe(),
        n_recorded_errors,
        tracking,
    };
    write_atomically(&config.output.join("table.txt"), report.table().as_bytes())?;
    write_atomically(&config.output.join("table.csv"), report.to_csv().as_bytes())?;
    Ok(report)
}

impl ExperimentReport {
    /// The table in the paper's form: per planner and speed the flights, crashes and their share, and a
    /// total per planner over the fixed speeds.
    pub fn table(&self) -> String {
        let mut text = format!(
            "{:<10} {:>9} {:>8} {:>8} {:>7} {:>9} {:>8} {:>8}  {}\n",
            "planner", "speed", "flights", "crashes", "%", "length m", "time s", "route y", "hit"
        );
        let mut planners: Vec<&str> = Vec::new();
        for row in &self.rows {
            if !planners.contains(&row.planner.as_str()) {
                planners.push(&row.planner);
            }
        }
        for planner in planners {
            let (mut flights, mut crashes) = (0, 0);
            for row in self.rows.iter().filter(|row| row.planner == planner) {
                let speed = row
                    .speed
                    .map_or("dynamic".to_string(), |v| format!("{v} m/s"));
                text.push_str(&format!(
                    "{:<10} {:>9} {:>8} {:>8} {:>7.1} {:>9.2} {:>8.1} {:>8}  {}\n",
                    row.planner,
                    speed,
                    row.flights,
                    row.crashes,
                    100.0 * row.crashes as f64 / row.flights.max(1) as f64,
                    row.length,
                    row.duration,
                    row.route_y.map_or("-".to_string(), |y| format!("{y:.2}")),
                    row.crashes_by_tag
                        .iter()
                        .map(|(tag, count)| format!("{tag} {count}"))
                        .collect::<Vec<_>>()
                        .join(", "),
                ));
                if row.speed.is_some() {
                    flights += row.flights;
                    crashes += row.crashes;
                }
            }
            text.push_str(&format!(
                "{:<10} {:>9} {:>8} {:>8} {:>7.1}\n",
                planner,
                "fixed sum",
                flights,
                crashes,
                100.0 * crashes as f64 / flights.max(1) as f64
            ));
        }
        text
    }

    pub fn to_csv(&self) -> String {
        let mut text =
            String::from("planner,speed,flights,crashes,percent,length,duration,route_y\n");
        for row in &self.rows {
            text.push_str(&format!(
                "{},{},{},{},{:.1},{:.4},{:.4},{}\n",
                row.planner,
                row.speed.map_or("dynamic".to_string(), |v| format!("{v}")),
                row.flights,
                row.crashes,
                100.0 * row.crashes as f64 / row.flights.max(1) as f64,
                row.length,
                row.duration,
                row.route_y.map_or(String::new(), |y| format!("{y:.4}")),
            ));
        }
        text
    }
}
