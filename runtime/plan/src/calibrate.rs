//! Doubt calibration of landscapes: `P_theta(C | x) = E_e [P(C | x - e)]`, the compliance where the drone
//! really is when it is commanded to x, per speed and heading class.
//!
//! [`Calibrator`] is the seam: given the uncalibrated landscape of one speed, it returns one calibrated
//! landscape per heading class ([`crate::graph::N_HEADINGS`]), which the planner reads as
//! `Landscapes::per_speed_and_heading`. The learned doubt model (a conditional flow over the error given
//! speed and heading, issue 9) plugs in here; until then [`EmpiricalErrorBlur`] is a documented stand-in:
//! Monte Carlo over `n_offsets` tracking errors drawn (seeded) from the recorded errors of that speed,
//! each `[along, cross]` error rotated to the heading class and subtracted from the cell centre
//! (error = target - estimate), the landscape read at the nearest cell (clamped to the grid's edge), and
//! the values averaged. For a fixed speed and heading this is the convolution of the landscape with the
//! empirical error distribution. The mean along-track error (the controller's lag, 0.45 m at 1 m/s) is
//! removed first: it only delays the drone along the path it flies anyway, so counting it would shift
//! the landscape backwards along the heading (a set point inside a wall would look safe because the drone
//! is still 0.45 m behind it, and then flies into the wall); the spread of the lag around its mean and
//! the cross-track error are what move the drone off its path. What this stand-in cannot see is the
//! corner the lag cuts at a turn (it depends on the heading change, which a cell and its move heading do
//! not know); the simulation models it (`simulate`), the learned doubt model may with a heading-change
//! feature.

use crate::error::PlanError;
use crate::flight_log::{ErrorLibrary, SpeedErrors};
use crate::graph::{heading_of_class, N_HEADINGS};
use crate::tracking::TrackingDynamics;
use coco_eval::grid::Grid;
use rand::seq::IndexedRandom;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

/// Turns one speed's landscape into one landscape per heading class.
pub trait Calibrator {
    fn calibrate(
        &self,
        grid: &Grid,
        landscape: &[f64],
        speed: f64,
    ) -> Result<Vec<Vec<f64>>, PlanError>;

    /// A one-line description for reports.
    fn describe(&self) -> String;

    /// The time constant of the tracking (mean lag / speed, seconds) at a commanded speed, as far as
    /// the calibrator knows it: what `repair` simulates the nominal track with.
    fn time_constant(&self, speed: f64) -> Option<f64>;
}

/// Monte Carlo over recorded tracking errors of the speed (the stand-in until the doubt model lands).
pub struct EmpiricalErrorBlur<'a> {
    pub library: &'a ErrorLibrary,
    pub n_offsets: usize,
    pub seed: u64,
}

impl EmpiricalErrorBlur<'_> {
    /// The `n_offsets` errors used for `speed`: a seeded sample without replacement (all when fewer),
    /// with the mean along-track error removed.
    pub fn offsets(&self, speed: f64) -> Result<Vec<[f64; 2]>, PlanError> {
        let recorded = self.library.at_speed(speed);
        let errors = recorded.map(SpeedErrors::all_errors).unwrap_or_default();
        if errors.is_empty() {
            return Err(PlanError::Input(format!(
                "the flight logs have no cruising errors at {speed} m/s to calibrate with"
            )));
        }
        let mut rng = ChaCha8Rng::seed_from_u64(self.seed ^ (speed * 1000.0).round() as u64);
        let mean_along = recorded.and_then(SpeedErrors::mean_along).unwrap_or(0.0);
        let chosen: Vec<[f64; 2]> = errors
            .sample(&mut rng, self.n_offsets.min(errors.len()))
            .map(|[along, cross]| [along - mean_along, *cross])
            .collect();
        Ok(chosen)
    }
}

/// The landscape at the cell nearest to `point`, clamped to the grid.
fn nearest(grid: &Grid, landscape: &[f64], point: [f64; 2]) -> f64 {
    let ix = ((point[0] - grid.x_min) / grid.cell_width()).floor();
    let iy = ((point[1] - grid.y_min) / grid.cell_height()).floor();
    if !(ix.is_finite() && iy.is_finite()) {
        return 0.0;
    }
    let ix = (ix.max(0.0) as usize).min(grid.n_x - 1);
    let iy = (iy.max(0.0) as usize).min(grid.n_y - 1);
    let value = landscape.get(iy * grid.n_x + ix).copied().unwrap_or(0.0);
    if value.is_nan() {
        0.0
    } else {
        value
    }
}

/// The landscape blurred by `offsets` (world-frame displacements of the drone from its target).
pub fn blur(grid: &Grid, landscape: &[f64], offsets: &[[f64; 2]]) -> Vec<f64> {
    let scale = 1.0 / offsets.len().max(1) as f64;
    grid.centres()
        .par_iter()
        .map(|centre| {
            offsets
                .iter()
                .map(|offset| {
                    nearest(
                        grid,
                        landscape,
                        [centre[0] + offset[0], centre[1] + offset[1]],
                    )
                })
                .sum::<f64>()
                * scale
        })
        .collect()
}

/// `[along, cross]` errors as world-frame displacements of the drone (estimate - target) at a heading.
pub fn displacements(errors: &[[f64; 2]], heading: f64) -> Vec<[f64; 2]> {
    let (sin, cos) = heading.sin_cos();
    errors
        .iter()
        .map(|[along, cross]| {
            // error = target - estimate, so the drone sits at target - R(heading) [along, cross].
            let world_x = along * cos - cross * sin;
            let world_y = along * sin + cross * cos;
            [-world_x, -world_y]
        })
        .collect()
}

impl Calibrator for EmpiricalErrorBlur<'_> {
    fn calibrate(
        &self,
        grid: &Grid,
        landscape: &[f64],
        speed: f64,
    ) -> Result<Vec<Vec<f64>>, PlanError> {
        let offsets = self.offsets(speed)?;
        Ok((0..N_HEADINGS)
            .map(|class| {
                blur(
                    grid,
                    landscape,
                    &displacements(&offsets, heading_of_class(class)),
                )
            })
            .collect())
    }

    fn describe(&self) -> String {
        format!(
            "empirical error blur: {} recorded tracking errors per speed, Monte Carlo, seed {}",
            self.n_offsets, self.seed
        )
    }

    fn time_constant(&self, speed: f64) -> Option<f64> {
        self.library.at_speed(speed)?.time_constant()
    }
}

/// The first-order tracking the calibrator knows at each of `speeds` (`Calibrator::time_constant`),
/// looked up by speed: the dynamics `repair` checks a plan's nominal track with.
pub fn first_order_tracking(
    calibrator: &dyn Calibrator,
    speeds: &[f64],
) -> impl Fn(f64) -> Option<TrackingDynamics> {
    let known: Vec<(f64, Option<f64>)> = speeds
        .iter()
        .map(|&speed| (speed, calibrator.time_constant(speed)))
        .collect();
    move |speed: f64| {
        known
            .iter()
            .find(|(candidate, _)| (candidate - speed).abs() < 1e-9)
            .and_then(|(_, time_constant)| *time_constant)
            .map(|time_constant| TrackingDynamics::FirstOrder { time_constant })
    }
}
