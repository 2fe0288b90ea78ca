//! Synthetic flight logs: a drone tracking a figure-eight, with a position error whose spread grows with the
//! commanded speed and whose shape turns with the heading, written in the testbed's CSV layout.
//!
//! The target moves along the lemniscate `(A sin τ, A sin τ cos τ)` at a constant commanded speed (the
//! parameter τ advances by `v dt / |dp/dτ|`), sampled at `rate_hz`. The heading is the direction of the
//! target velocity. The error (target - estimate) is drawn in the frame of the motion, along-track a and
//! cross-track c, and then rotated by the heading:
//!
//! - `Banana`: with σ = base + per_speed v and z0, z1 standard normal, c = σ z1 and
//!   a = σ (lag + along z0 + bend (z1² - 1)): the drone lags behind its target, and the more it is off to
//!   the side the further it lags, a curved (banana-shaped) density that no Gaussian fits.
//! - `Gaussian`: heading-independent, mean `(m0 + m1 v, 0)` and independent axes with standard deviations
//!   `exp(s0 + s1 v)`, `exp(t0 + t1 v)`, which the Gaussian baseline can represent exactly (a test recovers
//!   them).
//!
//! The estimate is the target minus the error; the other columns are filled consistently (z hovers at
//! 0.35 m, the Kalman state equals the estimate).

use crate::error::{write_atomically, DoubtError};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};
use std::fmt::Write as _;
use std::path::Path;

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ErrorShape {
    Banana {
        base: f64,
        per_speed: f64,
        lag: f64,
        along: f64,
        bend: f64,
    },
    Gaussian {
        mean: [f64; 2],
        log_sigma_x: [f64; 2],
        log_sigma_y: [f64; 2],
    },
}

impl ErrorShape {
    /// A banana whose median error is near the testbed's (about 0.09, 0.19, 0.39 m at 0.2, 0.5, 1.0 m/s).
    pub const TESTBED_LIKE: ErrorShape = ErrorShape::Banana {
        base: 0.02,
        per_speed: 0.26,
        lag: 0.6,
        along: 0.35,
        bend: 0.6,
    };

    /// One error drawn for a commanded speed and heading.
    pub fn draw(&self, speed: f64, heading: f64, rng: &mut ChaCha8Rng) -> [f64; 2] {
        let z0: f64 = StandardNormal.sample(rng);
        let z1: f64 = StandardNormal.sample(rng);
        match *self {
            ErrorShape::Banana {
                base,
                per_speed,
                lag,
                along,
                bend,
            } => {
                let sigma = base + per_speed * speed;
                let cross = sigma * z1;
                let along_track = sigma * (lag + along * z0 + bend * (z1 * z1 - 1.0));
                let (sin, cos) = heading.sin_cos();
                [
                    along_track * cos - cross * sin,
                    along_track * sin + cross * cos,
                ]
            }
            ErrorShape::Gaussian {
                mean,
                log_sigma_x,
                log_sigma_y,
            } => [
                mean[0] + mean[1] * speed + (log_sigma_x[0] + log_sigma_x[1] * speed).exp() * z0,
                (log_sigma_y[0] + log_sigma_y[1] * speed).exp() * z1,
            ],
        }
    }
}

#[derive(Clone, Debug)]
pub struct FlightConfig {
    pub speed: f64,
    pub seconds: f64,
    pub rate_hz: f64,
    /// Half-width of the figure-eight, metres.
    pub amplitude: f64,
    pub centre: [f64; 2],
    pub shape: ErrorShape,
    pub seed: u64,
}

impl FlightConfig {
    pub fn new(speed: f64, seconds: f64, shape: ErrorShape, seed: u64) -> FlightConfig {
        FlightConfig {
            speed,
            seconds,
            rate_hz: 10.0,
            amplitude: 1.2,
            centre: [1.8, 1.5],
            shape,
            seed,
        }
    }
}

/// One row of a simulated log.
#[derive(Clone, Copy, Debug)]
pub struct FlightRow {
    pub time: f64,
    pub target: [f64; 2],
    pub target_velocity: [f64; 2],
    pub error: [f64; 2],
}

/// Simulates one flight.
pub fn simulate_flight(config: &FlightConfig) -> Vec<FlightRow> {
    let mut rng = ChaCha8Rng::seed_from_u64(config.seed);
    let dt = 1.0 / config.rate_hz.max(1e-3);
    let n_rows = (config.seconds / dt).round().max(0.0) as usize;
    let amplitude = config.amplitude;
    let position = |tau: f64| {
        [
            config.centre[0] + amplitude * tau.sin(),
            config.centre[1] + amplitude * tau.sin() * tau.cos(),
        ]
    };
    let derivative = |tau: f64| [amplitude * tau.cos(), amplitude * (2.0 * tau).cos()];
    let mut tau = 0.0f64;
    let mut rows = Vec::with_capacity(n_rows);
    for step in 0..n_rows {
        let tangent = derivative(tau);
        let tangent_norm = tangent[0].hypot(tangent[1]).max(1e-9);
        let velocity = [
            config.speed * tangent[0] / tangent_norm,
            config.speed * tangent[1] / tangent_norm,
        ];
        let heading = velocity[1].atan2(velocity[0]);
        rows.push(FlightRow {
            time: step as f64 * dt,
            target: position(tau),
            target_velocity: velocity,
            error: config.shape.draw(config.speed, heading, &mut rng),
        });
        tau += config.speed * dt / tangent_norm;
    }
    rows
}

/// The testbed CSV header (an unnamed index column first, as pandas writes it).
pub const TESTBED_HEADER: &str = ",timestamp,stateEstimateX,stateEstimateY,stateEstimateZ,stateEstimateVX,stateEstimateVY,stateEstimateVZ,posCtltargetX,posCtltargetY,posCtltargetZ,posCtltargetVX,posCtltargetVY,posCtltargetVZ,kalmanStateX,kalmanStateY,kalmanStateZ,kalmanVarX,kalmanVarY,kalmanVarZ,velocity,errorX,errorY,errorZ,error";

/// The CSV text of a flight in the testbed layout.
pub fn flight_csv(rows: &[FlightRow]) -> String {
    let mut text = String::from(TESTBED_HEADER);
    text.push('\n');
    for (idx, row) in rows.iter().enumerate() {
        let estimate = [row.target[0] - row.error[0], row.target[1] - row.error[1]];
        let speed = row.target_velocity[0].hypot(row.target_velocity[1]);
        let timestamp = 1_700_000_000_000_000_000u64 + (row.time * 1e9) as u64;
        let _ = writeln!(
            text,
            "{idx},{timestamp},{:.5},{:.5},0.35,{:.4},{:.4},0.0,{:.5},{:.5},0.35,{:.4},{:.4},0.0,{:.5},{:.5},0.35,1e-06,1e-06,1e-06,{:.4},{:.5},{:.5},0.0,{:.5}",
            estimate[0],
            estimate[1],
            row.target_velocity[0],
            row.target_velocity[1],
            row.target[0],
            row.target[1],
            row.target_velocity[0],
            row.target_velocity[1],
            estimate[0],
            estimate[1],
            speed,
            row.error[0],
            row.error[1],
            row.error[0].hypot(row.error[1]),
        );
    }
    text
}

/// Simulates a flight and writes it to `path` (atomically).
pub fn write_flight(path: &Path, config: &FlightConfig) -> Result<usize, DoubtError> {
    let rows = simulate_flight(config);
    if let Some(parent) = path.parent() {
        if !parent.as_os_str().is_empty() {
            std::fs::create_dir_all(parent).map_err(|source| DoubtError::io(parent, source))?;
        }
    }
    write_atomically(path, flight_csv(&rows).as_bytes())?;
    Ok(rows.len())
}

/// Writes `flights_per_speed` flights for each speed under `folder/<prefix>-<speed>/<k>.csv`.
pub fn write_flight_folders(
    folder: &Path,
    prefix: &str,
    speeds: &[f64],
    flights_per_speed: usize,
    seconds: f64,
    shape: ErrorShape,
    seed: u64,
) -> Result<Vec<std::path::PathBuf>, DoubtError> {
    let mut written = Vec::new();
    for (speed_idx, speed) in speeds.iter().enumerate() {
        let speed_folder = folder.join(format!("{prefix}-{speed:.1}"));
        for flight in 0..flights_per_speed {
            let path = speed_folder.join(format!("{flight}.csv"));
            let flight_seed = seed
                .wrapping_mul(1_000_003)
                .wrapping_add((speed_idx * 1000 + flight) as u64);
            write_flight(
                &path,
                &FlightConfig::new(*speed, seconds, shape, flight_seed),
            )?;
            written.push(path);
        }
    }
    Ok(written)
}

/// A training set drawn directly (no CSV): `rows_per_condition` errors for each theta, whose `velocity`
/// (or `speed`) and `heading` numbers drive the error shape (0 when absent). All rows count as one file,
/// so training splits them by rows.
pub fn simulated_dataset(
    schema: &crate::schema::DoubtSchema,
    conditions: &[crate::schema::Theta],
    rows_per_condition: usize,
    shape: ErrorShape,
    seed: u64,
) -> Result<crate::logs::LogDataset, DoubtError> {
    use crate::schema::{FeatureValue, OutOfDomain};
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let number = |theta: &crate::schema::Theta, names: &[&str]| {
        names
            .iter()
            .find_map(|name| match theta.get(name) {
                Some(FeatureValue::Number(value)) => Some(*value),
                _ => None,
            })
            .unwrap_or(0.0)
    };
    let mut dataset = crate::logs::LogDataset {
        schema: schema.clone(),
        errors: Vec::new(),
        contexts: Vec::new(),
        speeds: Vec::new(),
        file_of_row: Vec::new(),
        files: vec![std::path::PathBuf::from("<simulated>")],
        skipped_rows: 0,
        standing_rows: 0,
        lost_rows: 0,
        clamped_values: 0,
    };
    for theta in conditions {
        let (context, _) = schema.context(theta, OutOfDomain::Error)?;
        let speed = number(theta, &["velocity", "speed"]);
        let heading = number(theta, &["heading"]);
        for _ in 0..rows_per_condition {
            dataset.errors.push(shape.draw(speed, heading, &mut rng));
            dataset.contexts.extend_from_slice(&context);
            dataset.speeds.push(speed);
            dataset.file_of_row.push(0);
        }
    }
    Ok(dataset)
}
