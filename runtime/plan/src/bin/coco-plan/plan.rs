//! `coco-plan plan FILE --map MAP --from X,Y --to X,Y [--speeds 0.2,0.5,1.0] [--fixed-speed V]
//! [--perception CLAUSE] [--alpha A] [--beta B] [--min-compliance P] -o path.csv [--geojson F] [--png F]`:
//! one landscape per speed (the perception template filled with each speed), A* over (x, y, v), the path
//! as CSV (and GeoJSON, PNG). Without a doubt model the landscapes are used uncalibrated; the summary on
//! stderr gives cost, length, time, lowest compliance and the timings.

use crate::common::{parse_point, parse_speeds, read_constitution, read_map, Failure, MapFlags};
use coco_plan::astar::astar;
use coco_plan::graph::{Landscapes, PlanConfig, PlanGraph};
use coco_plan::landscapes::{speed_landscapes, LandscapeSource, DEFAULT_PERCEPTION};
use coco_plan::path::Path;
use coco_plan::picture::{overlay_of, path_picture};
use coco_runtime::landscape_output::{write_png, LandscapeMeta};
use coco_runtime::starmap::{SampleConfig, DEFAULT_MIN_SIGMA};
use std::path::PathBuf;
use std::time::Instant;

#[derive(Debug, clap::Args)]
pub struct PlanArgs {
    /// The constitution (`.coco`).
    #[arg(value_name = "FILE")]
    file: PathBuf,
    #[command(flatten)]
    map: MapFlags,
    /// Start `X,Y` in metres.
    #[arg(long, value_name = "X,Y", allow_hyphen_values = true)]
    from: String,
    /// Goal `X,Y` in metres.
    #[arg(long, value_name = "X,Y", allow_hyphen_values = true)]
    to: String,
    /// The speeds the planner may choose from, m/s.
    #[arg(long, value_name = "V,...", default_value = "0.2,0.5,1.0")]
    speeds: String,
    /// Fly at this one speed instead of choosing per segment.
    #[arg(long, value_name = "V", conflicts_with = "speeds")]
    fixed_speed: Option<f64>,
    /// The perception clause per speed, `{v}` standing for the speed.
    #[arg(long, value_name = "CLAUSE", default_value = DEFAULT_PERCEPTION)]
    perception: String,
    /// The query, its first argument the location (default: the file's query or constitution(X, z)).
    #[arg(long, value_name = "ATOM")]
    query: Option<String>,
    /// Weight of -ln P.
    #[arg(long, default_value_t = 2.0, allow_hyphen_values = true)]
    alpha: f64,
    /// Weight of the travel time.
    #[arg(long, default_value_t = 1.0, allow_hyphen_values = true)]
    beta: f64,
    /// Weight of the energy term length * v^2.
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    energy: f64,
    /// Cells below this compliance (at every heading) are forbidden.
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    min_compliance: f64,
    /// The path as CSV.
    #[arg(short, long, value_name = "path.csv")]
    output: PathBuf,
    /// Also write the path as GeoJSON.
    #[arg(long, value_name = "FILE")]
    geojson: Option<PathBuf>,
    /// Also draw the path on the landscape (of the fastest speed) as PNG.
    #[arg(long, value_name = "FILE")]
    png: Option<PathBuf>,
}

/// The file name without its folders, for picture titles.
pub fn file_title(path: &std::path::Path) -> String {
    path.file_name().map_or_else(
        || path.display().to_string(),
        |name| name.to_string_lossy().into_owned(),
    )
}

pub fn run(args: &PlanArgs) -> u8 {
    match run_inner(args) {
        Ok(()) => 0,
        Err(failure) => failure.report(),
    }
}

fn run_inner(args: &PlanArgs) -> Result<(), Failure> {
    let started = Instant::now();
    let start = parse_point(&args.from, "--from")?;
    let goal = parse_point(&args.to, "--to")?;
    let speeds = match args.fixed_speed {
        Some(speed) if speed.is_finite() && speed > 0.0 => vec![speed],
        Some(speed) => {
            return Err(Failure::usage(format!(
                "--fixed-speed {speed} is not a positive speed in m/s"
            )))
        }
        None => parse_speeds(&args.speeds)?,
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
    let constitution = read_constitution(&args.file)?;
    let (map, map_config, grid) = read_map(&args.map)?;
    let source = LandscapeSource {
        map: &map,
        map_config: &map_config,
        grid: &grid,
        sample_config: SampleConfig {
            n_samples: args.map.samples,
            seed: args.map.seed,
        },
        min_sigma: DEFAULT_MIN_SIGMA,
    };
    let landscapes = speed_landscapes(
        &constitution,
        &args.perception,
        &speeds,
        args.query.as_deref(),
        &source,
    )?;
    let evaluated = Instant::now();
    let graph = PlanGraph::new(
        grid.clone(),
        speeds.clone(),
        Landscapes::per_speed(landscapes.values.clone()),
        config,
    )?;
    let plan = astar(&graph, start, goal)?;
    let planned = Instant::now();
    let path = Path::from_plan(&graph, &plan);
    path.write_csv(&args.output)?;
    if let Some(file) = &args.geojson {
        path.write_geojson(file)?;
    }
    if let Some(file) = &args.png {
        let fastest = speeds
            .iter()
            .enumerate()
            .max_by(|a, b| a.1.total_cmp(b.1))
            .map_or(0, |(idx, _)| idx);
        let meta = LandscapeMeta {
            title: format!("{}: path", file_title(&args.file)),
            query: format!(
                "landscape at {} m/s; cost {:.3}, {:.2} m, {:.1} s",
                speeds[fastest],
                path.cost,
                path.length(),
                path.duration()
            ),
        };
        let landscape = landscapes
            .values
            .get(fastest)
            .map_or(&[][..], Vec::as_slice);
        let image = path_picture(
            &grid,
            landscape,
            &overlay_of(&map),
            &meta,
            &[&path],
            &speeds,
        );
        write_png(file, &image).map_err(|error| Failure::usage(error.to_string()))?;
    }
    eprintln!(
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
    );
    Ok(())
}
