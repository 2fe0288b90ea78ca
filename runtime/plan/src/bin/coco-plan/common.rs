//! What the planner's subcommands share: reading the constitution and the map, the grid flags, parsing
//! `X,Y` points and speed lists, and turning an error into a message and an exit code.

use coco_plan::landscapes::Constitution;
use coco_plan::PlanError;
use coco_runtime::grid::{parse_bbox, parse_grid_size, Grid, MAX_CELLS};
use coco_runtime::map::{self, Map, MapConfig};
use std::path::{Path, PathBuf};

/// Exit code for problems with the input.
pub const EXIT_INPUT: u8 = 1;
/// Exit code for usage and IO problems.
pub const EXIT_TROUBLE: u8 = 2;

/// A failed command: the message and its exit code.
pub struct Failure {
    pub message: String,
    pub code: u8,
}

impl Failure {
    pub fn usage(message: impl Into<String>) -> Failure {
        Failure {
            message: message.into(),
            code: EXIT_TROUBLE,
        }
    }

    /// Prints the message and returns the code.
    pub fn report(&self) -> u8 {
        eprintln!("error: {}", self.message.trim_end());
        self.code
    }
}

impl From<PlanError> for Failure {
    fn from(error: PlanError) -> Failure {
        Failure {
            code: if error.is_input_problem() {
                EXIT_INPUT
            } else {
                EXIT_TROUBLE
            },
            message: error.to_string(),
        }
    }
}

#[derive(Debug, clap::Args)]
pub struct MapFlags {
    /// The map: `.geojson`/`.json`, or a `.csv` of detected boxes (with --map-config).
    #[arg(long, value_name = "MAP")]
    pub map: PathBuf,
    /// Map config (TOML or JSON): tag property, pixel scale, per-tag uncertainty.
    #[arg(long, value_name = "FILE")]
    pub map_config: Option<PathBuf>,
    /// Grid size, columns x rows.
    #[arg(long, value_name = "WxH", default_value = "300x300")]
    pub grid: String,
    /// Grid extent `x_min,y_min,x_max,y_max` in metres (default: the map's bounding box).
    #[arg(long, value_name = "X0,Y0,X1,Y1", allow_hyphen_values = true)]
    pub bbox: Option<String>,
    /// Number of sampled map copies of the StaR Map.
    #[arg(long, value_name = "N", default_value_t = 25)]
    pub samples: usize,
    /// Seed of the map sampling.
    #[arg(long, value_name = "S", default_value_t = 0)]
    pub seed: u64,
}

/// Reads the constitution.
pub fn read_constitution(path: &Path) -> Result<Constitution, Failure> {
    let text = std::fs::read_to_string(path)
        .map_err(|error| Failure::usage(format!("cannot read '{}': {error}", path.display())))?;
    Ok(Constitution {
        file_name: path.display().to_string(),
        text,
    })
}

/// Reads the map with its config, and the grid of the flags.
pub fn read_map(flags: &MapFlags) -> Result<(Map, MapConfig, Grid), Failure> {
    if !flags.map.is_file() {
        return Err(Failure::usage(format!(
            "cannot read map '{}': no such file",
            flags.map.display()
        )));
    }
    let base = match &flags.map_config {
        Some(path) => MapConfig::from_file(path).map_err(|error| Failure {
            message: error.message,
            code: EXIT_INPUT,
        })?,
        None => MapConfig::default(),
    };
    let (map, config) = map::load(&flags.map, &base).map_err(|error| Failure {
        message: error.message,
        code: EXIT_INPUT,
    })?;
    let (n_x, n_y) = parse_grid_size(&flags.grid)
        .map_err(|reason| Failure::usage(format!("--grid: {reason}")))?;
    let bbox = match &flags.bbox {
        Some(text) => {
            parse_bbox(text).map_err(|reason| Failure::usage(format!("--bbox: {reason}")))?
        }
        None => map
            .bbox()
            .ok_or_else(|| Failure::usage("the map has no coordinates"))?,
    };
    let grid = Grid::new(bbox, n_x, n_y).map_err(|error| Failure {
        message: format!("{error} (give the grid extent with --bbox)"),
        code: EXIT_INPUT,
    })?;
    if grid.n_cells() > MAX_CELLS {
        return Err(Failure::usage(format!(
            "a {n_x}x{n_y} grid has more than {MAX_CELLS} cells"
        )));
    }
    if flags.samples == 0 {
        return Err(Failure::usage("--samples must be at least 1"));
    }
    Ok((map, config, grid))
}

/// Parses `X,Y` (negative numbers allowed) for the flag `flag`.
pub fn parse_point(text: &str, flag: &str) -> Result<[f64; 2], Failure> {
    let parts: Vec<&str> = text.split(',').map(str::trim).collect();
    let numbers: Vec<f64> = parts
        .iter()
        .filter_map(|part| part.parse::<f64>().ok().filter(|v| v.is_finite()))
        .collect();
    match (parts.len(), numbers.as_slice()) {
        (2, [x, y]) => Ok([*x, *y]),
        _ => Err(Failure::usage(format!(
            "{flag} `{text}` is not a point X,Y in metres, e.g. 0.3,1.4"
        ))),
    }
}

/// Parses a comma-separated list of positive speeds.
pub fn parse_speeds(text: &str) -> Result<Vec<f64>, Failure> {
    let speeds: Result<Vec<f64>, _> = text
        .split(',')
        .map(|part| part.trim().parse::<f64>())
        .collect();
    match speeds {
        Ok(speeds) if !speeds.is_empty() && speeds.iter().all(|v| v.is_finite() && *v > 0.0) => {
            Ok(speeds)
        }
        _ => Err(Failure::usage(format!(
            "--speeds `{text}` is not a list of positive speeds in m/s, e.g. 0.2,0.5,1.0"
        ))),
    }
}
