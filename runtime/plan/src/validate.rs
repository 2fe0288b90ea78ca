//! Online validation: the instantaneous compliance P(C_t) along a flown or planned track.
//!
//! A track is a CSV with one row per time step: either the planner's own columns (`time`, `x`, `y`, `v`,
//! as `coco plan` writes them) or the testbed's flight-log columns (`timestamp` in ns, `stateEstimateX`,
//! `stateEstimateY`, `velocity`). For a lon/lat map ([`Frame::LonLat`]) the planner's rows are read from
//! their `lon`,`lat` columns (the ones `coco plan` writes beside x,y for such a map, or a GPS track's) and
//! projected into the grid's metres with the map's own projection, so a track lands where the plan
//! said; the report then gives lon,lat again. Each row is evaluated in one of two documented ways:
//!
//! - [`Evaluation::Exact`]: the constitution itself at the row's position, with the perception set from
//!   the row's measured speed (the template clause, `velocity(z) ~ normal({v}, 0.05).`, as in planning),
//!   on a StaR Map of one cell centred on the point. Speeds are rounded to 1 mm/s so that a flight
//!   compiles the program once per distinct speed rather than once per row.
//! - [`Evaluation::Interpolated`]: bilinear interpolation between the four nearest cell centres of the
//!   per-speed landscapes, and linear interpolation between the two speeds that bracket the measured one
//!   (clamped to the speed range); cheap, for long tracks.
//!
//! Both give, at a grid cell centre and a speed of the set, the landscape's value there. The summary is
//! the minimum and mean P(C_t), the time below the threshold (each row counts until the next row's
//! time), and when compliance first dropped below it.

use crate::error::PlanError;
use crate::landscapes::{point_compliance, prepare_for_speed, Constitution, LandscapeSource};
use coco_eval::grid::Grid;
use coco_eval::landscape::Prepared;
use coco_eval::landscape_output::Frame;
use std::collections::BTreeMap;

/// One row of a track.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TrackRow {
    /// Seconds from the first row.
    pub time: f64,
    pub x: f64,
    pub y: f64,
    /// Measured speed, m/s.
    pub speed: f64,
}

/// One validated row.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ValidatedRow {
    pub row: TrackRow,
    pub compliance: f64,
}

#[derive(Clone, Debug, PartialEq)]
pub struct ValidationReport {
    pub rows: Vec<ValidatedRow>,
    pub threshold: f64,
    pub min: f64,
    pub mean: f64,
    pub time_below: f64,
    pub first_below: Option<f64>,
}

/// How P(C_t) is computed per row.
pub enum Evaluation<'a> {
    Exact {
        constitution: &'a Constitution,
        template: &'a str,
        query: Option<&'a str>,
        source: LandscapeSource<'a>,
    },
    Interpolated {
        grid: &'a Grid,
        speeds: &'a [f64],
        landscapes: &'a [Vec<f64>],
    },
}

/// Reads a track CSV of a metric map (planner or flight-log columns); a bad row is named by file and line.
pub fn read_track(text: &str, file_name: &str) -> Result<Vec<TrackRow>, PlanError> {
    read_track_in(text, file_name, &Frame::LocalMetric)
}

/// Reads a track CSV in the map's frame: for a lon/lat map the position is the row's `lon`,`lat`,
/// projected to the grid's metres (a flight log's local x,y has no place on such a map).
pub fn read_track_in(
    text: &str,
    file_name: &str,
    frame: &Frame,
) -> Result<Vec<TrackRow>, PlanError> {
    let mut reader = csv::ReaderBuilder::new()
        .flexible(false)
        .from_reader(text.as_bytes());
    let headers = reader
        .headers()
        .map_err(|error| PlanError::Input(format!("{file_name}: {error}")))?
        .clone();
    let find = |names: &[&str]| {
        headers
            .iter()
            .position(|header| names.iter().any(|name| header.trim() == *name))
    };
    let is_log = find(&["timestamp"]).is_some() && find(&["stateEstimateX"]).is_some();
    let lon_lat = matches!(frame, Frame::LonLat(_));
    if lon_lat && is_log {
        return Err(PlanError::Input(format!(
            "{file_name}:1: the map is in lon/lat but a flight log's stateEstimateX/Y are local metres with no place on it (give a track with time,lon,lat,v columns)"
        )));
    }
    let columns = if is_log {
        [
            find(&["timestamp"]),
            find(&["stateEstimateX"]),
            find(&["stateEstimateY"]),
            find(&["velocity"]),
        ]
    } else if lon_lat {
        [
            find(&["time", "t"]),
            find(&["lon", "longitude"]),
            find(&["lat", "latitude"]),
            find(&["v", "speed"]),
        ]
    } else {
        [
            find(&["time", "t"]),
            find(&["x"]),
            find(&["y"]),
            find(&["v", "speed"]),
        ]
    };
    let names = if is_log {
        ["timestamp", "stateEstimateX", "stateEstimateY", "velocity"]
    } else if lon_lat {
        ["time", "lon", "lat", "v"]
    } else {
        ["time", "x", "y", "v"]
    };
    let expected = if lon_lat {
        "expected time,lon,lat,v for a lon/lat map, as `coco plan` writes"
    } else {
        "expected time,x,y,v or a flight log with timestamp,stateEstimateX,stateEstimateY,velocity"
    };
    let mut indices = [0usize; 4];
    for ((slot, column), name) in indices.iter_mut().zip(columns).zip(names) {
        *slot = column.ok_or_else(|| {
            PlanError::Input(format!(
                "{file_name}:1: the track has no `{name}` column ({expected})"
            ))
        })?;
    }
    let mut rows = Vec::new();
    let mut first_time = None;
    for (record_idx, record) in reader.records().enumerate() {
        let line = record_idx + 2;
        let record =
            record.map_err(|error| PlanError::Input(format!("{file_name}:{line}: {error}")))?;
        let mut values = [0.0f64; 4];
        for ((value, &column), name) in values.iter_mut().zip(&indices).zip(names) {
            let field = record.get(column).unwrap_or("").trim();
            *value = field
                .parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| {
                    PlanError::Input(format!(
                        "{file_name}:{line}: `{name}` is not a finite number: `{field}`"
                    ))
                })?;
        }
        let [time, x, y, speed] = values;
        let [x, y] = match frame {
            Frame::LonLat(projection) => projection.forward([x, y]),
            Frame::LocalMetric => [x, y],
        };
        let time = if is_log {
            let start = *first_time.get_or_insert(time);
            (time - start) * 1e-9
        } else {
            time
        };
        if let Some(previous) = rows.last().map(|row: &TrackRow| row.time) {
            if time < previous {
                return Err(PlanError::Input(format!(
                    "{file_name}:{line}: time {time} goes back from {previous}"
                )));
            }
        }
        rows.push(TrackRow {
            time,
            x,
            y,
            speed: speed.abs(),
        });
    }
    if rows.is_empty() {
        return Err(PlanError::Input(format!(
            "{file_name}: the track has no rows"
        )));
    }
    Ok(rows)
}

/// Bilinear interpolation of a landscape at a point between the cell centres (clamped at the edges).
pub fn bilinear(grid: &Grid, values: &[f64], point: [f64; 2]) -> f64 {
    let fx = ((point[0] - grid.x_min) / grid.cell_width() - 0.5).clamp(0.0, (grid.n_x - 1) as f64);
    let fy = ((point[1] - grid.y_min) / grid.cell_height() - 0.5).clamp(0.0, (grid.n_y - 1) as f64);
    if !(fx.is_finite() && fy.is_finite()) {
        return f64::NAN;
    }
    let (ix, iy) = (fx.floor() as usize, fy.floor() as usize);
    let (jx, jy) = ((ix + 1).min(grid.n_x - 1), (iy + 1).min(grid.n_y - 1));
    let (tx, ty) = (fx - ix as f64, fy - iy as f64);
    let value = |x: usize, y: usize| values.get(y * grid.n_x + x).copied().unwrap_or(f64::NAN);
    let south = value(ix, iy) * (1.0 - tx) + value(jx, iy) * tx;
    let north = value(ix, jy) * (1.0 - tx) + value(jx, jy) * tx;
    south * (1.0 - ty) + north * ty
}

/// Linear interpolation in speed between the per-speed bilinear values.
fn interpolated(grid: &Grid, speeds: &[f64], landscapes: &[Vec<f64>], row: &TrackRow) -> f64 {
    let mut order: Vec<usize> = (0..speeds.len()).collect();
    order.sort_by(|a, b| speeds[*a].total_cmp(&speeds[*b]));
    let at = |idx: usize| {
        landscapes
            .get(idx)
            .map_or(f64::NAN, |values| bilinear(grid, values, [row.x, row.y]))
    };
    let (Some(&lowest), Some(&highest)) = (order.first(), order.last()) else {
        return f64::NAN;
    };
    if row.speed <= speeds[lowest] {
        return at(lowest);
    }
    if row.speed >= speeds[highest] {
        return at(highest);
    }
    for pair in order.windows(2) {
        let (slow, fast) = (speeds[pair[0]], speeds[pair[1]]);
        if row.speed >= slow && row.speed <= fast {
            let t = (row.speed - slow) / (fast - slow);
            return at(pair[0]) * (1.0 - t) + at(pair[1]) * t;
        }
    }
    f64::NAN
}

/// P(C_t) for every row and the summary against `threshold`.
pub fn validate(
    rows: &[TrackRow],
    evaluation: &Evaluation<'_>,
    threshold: f64,
) -> Result<ValidationReport, PlanError> {
    let mut validated = Vec::with_capacity(rows.len());
    match evaluation {
        Evaluation::Exact {
            constitution,
            template,
            query,
            source,
        } => {
            let mut programs: BTreeMap<i64, Prepared> = BTreeMap::new();
            for row in rows {
                let millimetres = (row.speed * 1000.0).round() as i64;
                let program = match programs.entry(millimetres) {
                    std::collections::btree_map::Entry::Occupied(entry) => entry.into_mut(),
                    std::collections::btree_map::Entry::Vacant(entry) => {
                        entry.insert(prepare_for_speed(
                            constitution,
                            template,
                            millimetres as f64 / 1000.0,
                            *query,
                        )?)
                    }
                };
                let compliance = point_compliance(program, [row.x, row.y], source)?;
                validated.push(ValidatedRow {
                    row: *row,
                    compliance,
                });
            }
        }
        Evaluation::Interpolated {
            grid,
            speeds,
            landscapes,
        } => {
            for row in rows {
                validated.push(ValidatedRow {
                    row: *row,
                    compliance: interpolated(grid, speeds, landscapes, row),
                });
            }
        }
    }
    Ok(summarise(validated, threshold))
}

/// Min, mean, time below the threshold and its first time; NaN counts as 0 (no compliance known).
pub fn summarise(rows: Vec<ValidatedRow>, threshold: f64) -> ValidationReport {
    let value = |row: &ValidatedRow| {
        if row.compliance.is_nan() {
            0.0
        } else {
            row.compliance
        }
    };
    let min = rows.iter().map(value).fold(f64::INFINITY, f64::min);
    let mean = rows.iter().map(value).sum::<f64>() / rows.len().max(1) as f64;
    let mut time_below = 0.0;
    let mut first_below = None;
    for (idx, row) in rows.iter().enumerate() {
        if value(row) < threshold {
            first_below.get_or_insert(row.row.time);
            if let Some(next) = rows.get(idx + 1) {
                time_below += next.row.time - row.row.time;
            }
        }
    }
    ValidationReport {
        rows,
        threshold,
        min,
        mean,
        time_below,
        first_below,
    }
}

impl ValidationReport {
    /// True when compliance dropped below the threshold somewhere.
    pub fn is_below(&self) -> bool {
        self.first_below.is_some()
    }

    /// CSV: `time,x,y,v,p,below`.
    pub fn to_csv(&self) -> String {
        self.to_csv_in(&Frame::LocalMetric)
    }

    /// The per-row CSV in the map's frame: a lon/lat map's rows also give lon,lat (as `coco plan`'s
    /// path CSV does), x,y staying the grid's metres.
    pub fn to_csv_in(&self, frame: &Frame) -> String {
        let mut text = String::from("time,x,y,v,p,below");
        text.push_str(match frame {
            Frame::LonLat(_) => ",lon,lat\n",
            Frame::LocalMetric => "\n",
        });
        for row in &self.rows {
            text.push_str(&format!(
                "{:.6},{:.6},{:.6},{:.6},{:.6},{}",
                row.row.time,
                row.row.x,
                row.row.y,
                row.row.speed,
                row.compliance,
                u8::from(row.compliance.is_nan() || row.compliance < self.threshold)
            ));
            if let Frame::LonLat(projection) = frame {
                let [lon, lat] = projection.inverse([row.row.x, row.row.y]);
                text.push_str(&format!(",{lon:.9},{lat:.9}"));
            }
            text.push('\n');
        }
        text
    }

    /// One line: `P(C_t) min 0.412, mean 0.903, 1.20 s below 0.5 (first at 3.40 s), 120 rows`.
    pub fn summary_line(&self) -> String {
        let below = match self.first_below {
            Some(time) => format!(
                "{:.2} s below {} (first at {time:.2} s)",
                self.time_below, self.threshold
            ),
            None => format!("never below {}", self.threshold),
        };
        format!(
            "P(C_t) min {:.4}, mean {:.4}, {below}, {} rows",
            self.min,
            self.mean,
            self.rows.len()
        )
    }
}
