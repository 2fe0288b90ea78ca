//! `coco-plan validate FILE --map MAP --track flight.csv [--threshold T] [--interpolate] -o out.csv
//! [--png F]`: the instantaneous compliance P(C_t) along a track (the planner's CSV, or a flight log),
//! evaluated exactly per row with the perception set from the row's measured speed (or, with
//! `--interpolate`, from per-speed landscapes). Prints min / mean / time below the threshold; exits 3
//! when compliance drops below `--threshold` (for CI or an emergency routine).

use crate::common::{parse_speeds, read_constitution, read_map, Failure, MapFlags};
use coco_plan::landscapes::{speed_landscapes, LandscapeSource, DEFAULT_PERCEPTION};
use coco_plan::output::write_atomically;
use coco_plan::picture::{overlay_of, validation_picture, TrackPoint};
use coco_plan::validate::{read_track, validate, Evaluation};
use coco_runtime::landscape_output::{write_png, LandscapeMeta};
use coco_runtime::starmap::{SampleConfig, DEFAULT_MIN_SIGMA};
use std::path::PathBuf;

/// Exit code when compliance dropped below the threshold.
pub const EXIT_BELOW_THRESHOLD: u8 = 3;

#[derive(Debug, clap::Args)]
pub struct ValidateArgs {
    /// The constitution (`.coco`).
    #[arg(value_name = "FILE")]
    file: PathBuf,
    #[command(flatten)]
    map: MapFlags,
    /// The track: columns time,x,y,v (as `plan` writes) or a flight log (timestamp, stateEstimateX, ...).
    #[arg(long, value_name = "CSV")]
    track: PathBuf,
    /// Exit 3 when P(C_t) drops below this anywhere.
    #[arg(long, value_name = "T", default_value_t = 0.0)]
    threshold: f64,
    /// The perception clause per row, `{v}` standing for the measured speed.
    #[arg(long, value_name = "CLAUSE", default_value = DEFAULT_PERCEPTION)]
    perception: String,
    /// The query (default: the file's query or constitution(X, z)).
    #[arg(long, value_name = "ATOM")]
    query: Option<String>,
    /// Interpolate per-speed landscapes (these speeds) instead of evaluating every row exactly.
    #[arg(long, value_name = "V,...")]
    interpolate: Option<String>,
    /// Per-row results as CSV: time,x,y,v,p,below.
    #[arg(short, long, value_name = "out.csv")]
    output: PathBuf,
    /// The track on the landscape and P(C_t) over time as PNG.
    #[arg(long, value_name = "FILE")]
    png: Option<PathBuf>,
}

pub fn run(args: &ValidateArgs) -> u8 {
    match run_inner(args) {
        Ok(code) => code,
        Err(failure) => failure.report(),
    }
}

fn run_inner(args: &ValidateArgs) -> Result<u8, Failure> {
    if !(0.0..=1.0).contains(&args.threshold) {
        return Err(Failure::usage(format!(
            "--threshold {} must be within 0..=1",
            args.threshold
        )));
    }
    let constitution = read_constitution(&args.file)?;
    let (map, map_config, grid) = read_map(&args.map)?;
    let track_name = args.track.display().to_string();
    let track_text = std::fs::read_to_string(&args.track)
        .map_err(|error| Failure::usage(format!("cannot read '{track_name}': {error}")))?;
    let rows = read_track(&track_text, &track_name)?;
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
    // The picture's landscape, and the interpolation's: at the given speeds, else at the track's median.
    let mut speeds: Vec<f64> = rows.iter().map(|row| row.speed).collect();
    speeds.sort_by(f64::total_cmp);
    let median = speeds.get(speeds.len() / 2).copied().unwrap_or(0.0);
    let landscape_speeds = match &args.interpolate {
        Some(text) => parse_speeds(text)?,
        None => vec![(median * 1000.0).round() / 1000.0],
    };
    let needs_landscapes = args.interpolate.is_some() || args.png.is_some();
    let landscapes = if needs_landscapes {
        Some(speed_landscapes(
            &constitution,
            &args.perception,
            &landscape_speeds,
            args.query.as_deref(),
            &source,
        )?)
    } else {
        None
    };
    let evaluation = match &landscapes {
        Some(landscapes) if args.interpolate.is_some() => Evaluation::Interpolated {
            grid: &grid,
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
    let report = validate(&rows, &evaluation, args.threshold)?;
    write_atomically(&args.output, report.to_csv().as_bytes())?;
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
            title: format!(
                "{}: {}",
                crate::plan::file_title(&args.file),
                crate::plan::file_title(&args.track)
            ),
            query: format!(
                "landscape at {} m/s; {}",
                landscapes.speeds.first().copied().unwrap_or(0.0),
                report.summary_line()
            ),
        };
        let landscape = landscapes.values.first().map_or(&[][..], Vec::as_slice);
        let image = validation_picture(
            &grid,
            landscape,
            &overlay_of(&map),
            &meta,
            &points,
            args.threshold,
        );
        write_png(file, &image).map_err(|error| Failure::usage(error.to_string()))?;
    }
    println!("{}", report.summary_line());
    if report.is_below() && args.threshold > 0.0 {
        eprintln!(
            "compliance dropped below {} at {:.2} s",
            args.threshold,
            report.first_below.unwrap_or(0.0)
        );
        return Ok(EXIT_BELOW_THRESHOLD);
    }
    Ok(0)
}
