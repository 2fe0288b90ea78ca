//! `coco validate FILE --map MAP --track flight.csv [--threshold T] [--interpolate V,...] -o out.csv
//! [--png F]`: the instantaneous compliance P(C_t) along a track (the CSV `coco plan` writes, or a flight
//! log), evaluated exactly per row with the perception set from the row's measured speed, or with
//! `--interpolate` from per-speed landscapes (`coco_plan::validate`). Prints min / mean / time below the
//! threshold; exits 3 when compliance drops below `--threshold` anywhere (for CI or an emergency routine).

use crate::common::Failure;
use crate::output::{write_line, Outcome, Stream};
use crate::plan::{file_title, parse_speeds, plan_failure, read_constitution, PlanningMap};
use crate::starmap::MapArgs;
use coco_eval::landscape_output::{write_png, LandscapeMeta};
use coco_plan::landscapes::{speed_landscapes, DEFAULT_PERCEPTION};
use coco_plan::output::write_atomically;
use coco_plan::picture::{overlay_of, validation_picture, Backdrop, TrackPoint};
use coco_plan::validate::{read_track_in, validate, Evaluation};
use std::path::PathBuf;

#[derive(Debug, clap::Args)]
pub struct ValidateArgs {
    /// The constitution (`.coco`).
    #[arg(value_name = "FILE")]
    file: PathBuf,
    /// The map: `.geojson`/`.json`, or a `.csv` of detected boxes (with --map-config).
    #[arg(long, value_name = "MAP")]
    map: PathBuf,
    #[command(flatten)]
    map_args: MapArgs,
    /// The track: columns time,x,y,v (as `coco plan` writes; time,lon,lat,v for a lon/lat map), or a
    /// flight log (timestamp, stateEstimateX, stateEstimateY, velocity).
    #[arg(long, value_name = "CSV")]
    track: PathBuf,
    /// Exit 3 when P(C_t) drops below this anywhere along the track.
    #[arg(long, value_name = "T", default_value_t = 0.0)]
    threshold: f64,
    /// The perception clause per row, `{v}` standing for the measured speed.
    #[arg(long, value_name = "CLAUSE", default_value = DEFAULT_PERCEPTION)]
    perception: String,
    /// The query (default: the file's query or constitution(X, z)).
    #[arg(long, value_name = "ATOM")]
    query: Option<String>,
    /// Interpolate landscapes at these speeds instead of evaluating every row exactly.
    #[arg(long, value_name = "V,...")]
    interpolate: Option<String>,
    /// Per-row results as CSV: time,x,y,v,p,below (and lon,lat for a lon/lat map).
    #[arg(short, long, value_name = "out.csv")]
    output: PathBuf,
    /// The track on the landscape (at the track's median speed) and P(C_t) over time, as PNG.
    #[arg(long, value_name = "FILE")]
    png: Option<PathBuf>,
    #[command(flatten)]
    picture: crate::picture::PictureArgs,
}

pub fn run(args: &ValidateArgs) -> Result<Outcome, Failure> {
    let style = args.picture.style()?;
    if !(0.0..=1.0).contains(&args.threshold) {
        return Err(Failure::usage(format!(
            "--threshold {} must be within 0..=1",
            args.threshold
        )));
    }
    let constitution = read_constitution(&args.file)?;
    let planning_map = PlanningMap::load(&args.map, &args.map_args)?;
    let PlanningMap {
        map, grid, frame, ..
    } = &planning_map;
    let track_name = args.track.display().to_string();
    let track_text = std::fs::read_to_string(&args.track)
        .map_err(|error| Failure::usage(format!("cannot read '{track_name}': {error}")))?;
    // A lon/lat map's track is read in lon/lat, as `coco plan` writes it for such a map.
    let rows = read_track_in(&track_text, &track_name, frame).map_err(plan_failure)?;
    let source = planning_map.source();
    let mut speeds: Vec<f64> = rows.iter().map(|row| row.speed).collect();
    speeds.sort_by(f64::total_cmp);
    let median = speeds.get(speeds.len() / 2).copied().unwrap_or(0.0);
    let landscape_speeds = match &args.interpolate {
        Some(text) => parse_speeds(text, "--interpolate")?,
        None => vec![(median * 1000.0).round() / 1000.0],
    };
    let landscapes = if args.interpolate.is_some() || args.png.is_some() {
        Some(
            speed_landscapes(
                &constitution,
                &args.perception,
                &landscape_speeds,
                args.query.as_deref(),
                &source,
            )
            .map_err(plan_failure)?,
        )
    } else {
        None
    };
    let evaluation = match &landscapes {
        Some(landscapes) if args.interpolate.is_some() => Evaluation::Interpolated {
            grid,
            speeds: &landscapes.speeds,
            landscapes: &landscapes.values,
        },
        _ => Evaluation::Exact {
            constitution: &constitution,
            template: &args.perception,
            query: args.query.as_deref(),
            source: source.clone(),
        },
    };
    let report = validate(&rows, &evaluation, args.threshold).map_err(plan_failure)?;
    write_atomically(&args.output, report.to_csv_in(frame).as_bytes()).map_err(plan_failure)?;
    if let (Some(file), Some(landscapes)) = (&args.png, &landscapes) {
        let points: Vec<TrackPoint> = report
            .rows
            .iter()
            .map(|row| TrackPoint {
                time: row.row.time,
                x: row.row.x,
                y: row.row.y,
                compliance: row.compliance,
            })
            .collect();
        let meta = LandscapeMeta {
            title: format!("{}: {}", file_title(&args.file), file_title(&args.track)),
            query: format!(
                "landscape at {} m/s; {}",
                landscapes.speeds.first().copied().unwrap_or(0.0),
                report.summary_line()
            ),
        };
        let landscape = landscapes.values.first().map_or(&[][..], Vec::as_slice);
        let backdrop = Backdrop {
            grid,
            landscape,
            overlay: &overlay_of(map),
            meta: &meta,
            style: &style,
        };
        let image = validation_picture(&backdrop, &points, args.threshold);
        write_png(file, &image).map_err(|error| Failure::usage(error.to_string()))?;
    }
    if !crate::output::quiet() {
        write_line(Stream::Stdout, &report.summary_line());
    }
    if args.threshold > 0.0 {
        if let Some(time) = report.first_below {
            write_line(
                Stream::Stderr,
                &format!("compliance dropped below {} at {time:.2} s", args.threshold),
            );
            return Ok(Outcome::BelowThreshold);
        }
    }
    Ok(Outcome::Success)
}
