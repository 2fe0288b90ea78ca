//! `coco plan FILE --map MAP --from X,Y --to X,Y [--speeds 0.2,0.5,1.0] [--fixed-speed V]
//! [--perception CLAUSE] [--alpha A] [--beta B] [--min-compliance P] -o path.csv [--geojson F] [--png F]`:
//! one landscape per speed (the perception template filled with each speed), A* over (x, y, v)
//! (`coco_plan`), the path as CSV, GeoJSON and PNG. Without a doubt model the landscapes are used as
//! they are; with one (`--doubt`) they are calibrated per speed and heading class and the plan is
//! repaired around the corners the model's tracking lag cuts (`coco_plan::repair`). The summary on
//! stderr gives cost, length, time, the lowest compliance and the timings.

use crate::common::Failure;
use crate::output::Outcome;
use crate::starmap::{grid_for, load_map, MapArgs};
use coco_eval::landscape_output::{write_png, Frame, LandscapeMeta};
use coco_eval::starmap::{SampleConfig, DEFAULT_MIN_SIGMA};
use coco_plan::astar::astar;
use coco_plan::calibrate::first_order_tracking;
use coco_plan::graph::{Landscapes, PlanConfig, PlanGraph};
use coco_plan::landscapes::{speed_landscapes, Constitution, LandscapeSource, DEFAULT_PERCEPTION};
use coco_plan::path::Path;
use coco_plan::picture::{overlay_of, path_picture, Backdrop};
use coco_plan::repair::{
    plan_clear_of_cut_corners, RepairOutcome, TrackingCheck, DEFAULT_TRACK_COMPLIANCE,
};
use coco_plan::PlanError;
use std::path::PathBuf;
use std::time::Instant;

#[derive(Debug, clap::Args)]
pub struct PlanArgs {
    /// The constitution (`.coco`).
    #[arg(value_name = "FILE")]
    file: PathBuf,
    /// The map: `.geojson`/`.json`, or a `.csv` of detected boxes (with --map-config).
    #[arg(long, value_name = "MAP")]
    map: PathBuf,
    #[command(flatten)]
    map_args: MapArgs,
    /// Start `X,Y` in metres, or `LON,LAT` in degrees for a lon/lat map.
    #[arg(long, value_name = "X,Y", allow_hyphen_values = true)]
    from: String,
    /// Goal `X,Y` in metres, or `LON,LAT` in degrees for a lon/lat map.
    #[arg(long, value_name = "X,Y", allow_hyphen_values = true)]
    to: String,
    /// The speeds the planner may choose from per segment, m/s.
    #[arg(long, value_name = "V,...", default_value = "0.2,0.5,1.0")]
    speeds: String,
    /// Fly at this one speed instead of choosing per segment.
    #[arg(long, value_name = "V")]
    fixed_speed: Option<f64>,
    /// The perception clause per speed, `{v}` standing for the speed.
    #[arg(long, value_name = "CLAUSE", default_value = DEFAULT_PERCEPTION)]
    perception: String,
    /// The query, its first argument the location (default: the file's query or constitution(X, z)).
    #[arg(long, value_name = "ATOM")]
    query: Option<String>,
    /// Weight of -ln P (0: time only).
    #[arg(long, default_value_t = 2.0, allow_hyphen_values = true)]
    alpha: f64,
    /// Weight of the travel time.
    #[arg(long, default_value_t = 1.0, allow_hyphen_values = true)]
    beta: f64,
    /// Weight of the energy term length * v^2.
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    energy: f64,
    /// Cells whose compliance is below this at every heading are forbidden.
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    min_compliance: f64,
    /// A doubt model (`coco doubt fit`): each speed's landscape is calibrated by it per move heading.
    #[arg(long, value_name = "MODEL")]
    doubt: Option<PathBuf>,
    /// The other doubt features for the model, e.g. controller=tuning_0 (velocity and heading are set
    /// per speed layer and move).
    #[arg(long, value_name = "THETA", requires = "doubt")]
    theta: Option<String>,
    /// With --doubt: re-plan until the drone's nominal track (the model's tracking lag, which cuts
    /// corners) keeps this share of its set-point path's compliance.
    #[arg(long, value_name = "SHARE", default_value_t = DEFAULT_TRACK_COMPLIANCE, requires = "doubt")]
    track_compliance: f64,
    /// With --doubt: how many plans the corner repair may make (1: plan once).
    #[arg(long, value_name = "N", default_value_t = 30, requires = "doubt")]
    repair_rounds: usize,
    /// The path as CSV: x,y,v,heading,p,cost,time.
    #[arg(short, long, value_name = "path.csv")]
    output: PathBuf,
    /// Also write the path as a GeoJSON LineString with the speeds as properties.
    #[arg(long, value_name = "FILE")]
    geojson: Option<PathBuf>,
    /// Also draw the path on the landscape of the fastest speed as PNG.
    #[arg(long, value_name = "FILE")]
    png: Option<PathBuf>,
    #[command(flatten)]
    picture: crate::picture::PictureArgs,
}

/// The time step of the nominal track the corner repair checks, seconds (the experiment's default).
const REPAIR_TIME_STEP: f64 = 0.1;

/// A planner error as a failure: the input's fault (exit 1) or an IO problem (exit 2).
pub fn plan_failure(error: PlanError) -> Failure {
    if error.is_input_problem() {
        Failure::input(error.to_string().trim_end())
    } else {
        Failure::usage(error.to_string())
    }
}

/// Reads the constitution.
pub fn read_constitution(path: &std::path::Path) -> Result<Constitution, Failure> {
    let text = std::fs::read_to_string(path)
        .map_err(|error| Failure::usage(format!("cannot read '{}': {error}", path.display())))?;
    Ok(Constitution {
        file_name: path.display().to_string(),
        text,
    })
}

/// The map a plan or a validation works on: read, gridded, and placed on Earth (its frame), with the
/// `--samples`/`--seed` of its StaR Map, so that `coco plan` and `coco validate` see the same landscapes.
pub struct PlanningMap {
    pub map: coco_eval::map::Map,
    pub map_config: coco_eval::map::MapConfig,
    pub grid: coco_eval::grid::Grid,
    pub frame: Frame,
    sample_config: SampleConfig,
}

impl PlanningMap {
    pub fn load(path: &std::path::Path, map_args: &MapArgs) -> Result<PlanningMap, Failure> {
        let (map, map_config) = load_map(path, map_args)?;
        let frame =
            Frame::from_origin(map_config.origin).map_err(|error| Failure::input(error.message))?;
        let grid = grid_for(&map, map_args)?;
        Ok(PlanningMap {
            map,
            map_config,
            grid,
            frame,
            sample_config: SampleConfig {
                n_samples: map_args.samples.max(1),
                seed: map_args.seed,
            },
        })
    }

    /// What the landscapes are built from besides the constitution.
    pub fn source(&self) -> LandscapeSource<'_> {
        LandscapeSource {
            map: &self.map,
            map_config: &self.map_config,
            grid: &self.grid,
            sample_config: self.sample_config,
            min_sigma: DEFAULT_MIN_SIGMA,
        }
    }
}

/// The file name without its folders, for picture titles.
pub fn file_title(path: &std::path::Path) -> String {
    path.file_name().map_or_else(
        || path.display().to_string(),
        |name| name.to_string_lossy().into_owned(),
    )
}

/// Parses `X,Y` (negative numbers allowed) for the flag `flag`.
fn parse_point(text: &str, flag: &str) -> Result<[f64; 2], Failure> {
    coco_eval::grid::parse_point(text).ok_or_else(|| {
        Failure::usage(format!(
            "{flag} `{text}` is not a point X,Y in metres, e.g. 0.3,1.4"
        ))
    })
}

/// Parses a comma-separated list of positive speeds for the flag `flag`.
pub fn parse_speeds(text: &str, flag: &str) -> Result<Vec<f64>, Failure> {
    let speeds: Result<Vec<f64>, _> = text.split(',').map(|part| part.trim().parse()).collect();
    match speeds {
        Ok(speeds) if speeds.iter().all(|v: &f64| v.is_finite() && *v > 0.0) => Ok(speeds),
        _ => Err(Failure::usage(format!(
            "{flag} `{text}` is not a list of positive speeds in m/s, e.g. 0.2,0.5,1.0"
        ))),
    }
}

pub fn run(args: &PlanArgs) -> Result<Outcome, Failure> {
    let started = Instant::now();
    let style = args.picture.style()?;
    let start = parse_point(&args.from, "--from")?;
    let goal = parse_point(&args.to, "--to")?;
    let speeds = match args.fixed_speed {
        Some(speed) if speed.is_finite() && speed > 0.0 => vec![speed],
        Some(speed) => {
            return Err(Failure::usage(format!(
                "--fixed-speed {speed} is not a positive speed in m/s"
            )))
        }
        None => parse_speeds(&args.speeds, "--speeds")?,
    };
    let config = PlanConfig {
        alpha: args.alpha,
        beta: args.beta,
        energy_weight: args.energy,
        min_compliance: args.min_compliance,
        ..PlanConfig::default()
    };
    config
        .validate()
        .map_err(|error| Failure::usage(error.to_string()))?;
    // Flags are checked before the (slow) map and landscapes, so a typo fails at once.
    if args.doubt.is_some() && !(args.track_compliance > 0.0 && args.track_compliance <= 1.0) {
        return Err(Failure::usage(format!(
            "--track-compliance {} is not a share in (0, 1]",
            args.track_compliance
        )));
    }
    let constitution = read_constitution(&args.file)?;
    let planning_map = PlanningMap::load(&args.map, &args.map_args)?;
    let PlanningMap {
        map, grid, frame, ..
    } = &planning_map;
    // A lon/lat map is planned in its projected metres: --from/--to are lon,lat there, and the path's
    // files give lon/lat too.
    let (start, goal) = match frame {
        Frame::LonLat(projection) => (projection.forward(start), projection.forward(goal)),
        Frame::LocalMetric => (start, goal),
    };
    let source = planning_map.source();
    let landscapes = speed_landscapes(
        &constitution,
        &args.perception,
        &speeds,
        args.query.as_deref(),
        &source,
    )
    .map_err(plan_failure)?;
    let evaluated = Instant::now();
    let (graph, plan, repair) = match &args.doubt {
        None => {
            let layers = Landscapes::per_speed(landscapes.values.clone());
            let graph = PlanGraph::new(grid.clone(), speeds.clone(), layers, config)
                .map_err(plan_failure)?;
            let plan = astar(&graph, start, goal).map_err(plan_failure)?;
            (graph, plan, None)
        }
        Some(model_path) => {
            let doubt = coco_plan::learned::LoadedDoubt::load(
                model_path,
                &constitution.text,
                args.theta.as_deref().unwrap_or(""),
            )
            .map_err(plan_failure)?;
            let calibrator = doubt.calibrator();
            let per_speed = coco_plan::learned::calibrate_speeds(
                &calibrator,
                grid,
                &speeds,
                &landscapes.values,
            )
            .map_err(plan_failure)?;
            let dynamics_of = first_order_tracking(&calibrator, &speeds);
            let check = TrackingCheck {
                dynamics_of: &dynamics_of,
                time_step: REPAIR_TIME_STEP,
                max_rounds: args.repair_rounds,
                threshold: args.track_compliance,
            };
            let repaired =
                plan_clear_of_cut_corners(grid, &speeds, per_speed, &config, start, goal, &check)
                    .map_err(plan_failure)?;
            (repaired.graph, repaired.plan, Some(repaired.report))
        }
    };
    let planned = Instant::now();
    let path = Path::from_plan(&graph, &plan);
    path.write_csv_in(&args.output, frame)
        .map_err(plan_failure)?;
    if let Some(file) = &args.geojson {
        path.write_geojson_in(file, frame).map_err(plan_failure)?;
    }
    if let Some(file) = &args.png {
        let fastest = speeds
            .iter()
            .enumerate()
            .max_by(|a, b| a.1.total_cmp(b.1))
            .map_or(0, |(idx, _)| idx);
        let top = speeds.get(fastest).copied().unwrap_or(0.0);
        let meta = LandscapeMeta {
            title: format!("{}: path", file_title(&args.file)),
            query: format!(
                "landscape at {top} m/s; cost {:.3}, {:.2} m, {:.1} s",
                path.cost,
                path.length(),
                path.duration()
            ),
        };
        let landscape = landscapes
            .values
            .get(fastest)
            .map_or(&[][..], Vec::as_slice);
        let backdrop = Backdrop {
            grid,
            landscape,
            overlay: &overlay_of(map),
            meta: &meta,
            style: &style,
        };
        let image = path_picture(&backdrop, &[&path], &speeds, &[]);
        write_png(file, &image).map_err(|error| Failure::usage(error.to_string()))?;
    }
    crate::output::info_line(
        &format!(
            "wrote {}: {} waypoints, cost {:.4}, {:.3} m, {:.2} s, lowest P {:.4}; landscapes {:.3} s, plan {:.3} s ({} states expanded), total {:.3} s",
            args.output.display(),
            path.waypoints.len(),
            path.cost,
            path.length(),
            path.duration(),
            path.min_compliance(),
            (evaluated - started).as_secs_f64(),
            (planned - evaluated).as_secs_f64(),
            plan.expanded,
            started.elapsed().as_secs_f64()
        ),
    );
    if let Some(report) = repair {
        crate::output::info_line(&format!(
            "corner repair: {} plan(s), {} states penalised around cut corners, {}",
            report.rounds,
            report.penalised_states,
            match report.outcome {
                RepairOutcome::Clear => "the nominal track keeps the compliance",
                RepairOutcome::Stuck => "stuck: the nominal track still drops below the compliance",
                RepairOutcome::OutOfRounds =>
                    "out of rounds: the nominal track still drops below the compliance",
            }
        ));
    }
    Ok(Outcome::Success)
}
