//! The learned doubt model as the planner's [`Calibrator`]: each speed's landscape convolved with the
//! model's error density at that speed and at the heading of each of the 8 move classes.
//!
//! The context of a calibration is the user's theta (e.g. `controller=tuning_0`) with the program's
//! `velocity` and `heading` doubt features set from the speed layer and the heading class (headings are
//! clamped into the declared range: the testbed declares [-3.14, 3.14], and a class may sit at pi). Each
//! calibration is the doubt crate's FFT convolution (`coco_doubt::calibrate`), with off-grid offsets
//! reading the border, as `coco eval --doubt` does.

use crate::calibrate::Calibrator;
use crate::error::PlanError;
use crate::graph::{heading_of_class, N_HEADINGS};
use coco_doubt::calibrate::{calibrate, CalibrationConfig, Raster};
use coco_doubt::commands::load_model_for_program;
use coco_doubt::model::DoubtModel;
use coco_doubt::schema::{DoubtSchema, FeatureDomain, FeatureValue, OutOfDomain, Theta};
use coco_eval::grid::Grid;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::path::Path;

/// The doubt feature the speed layer sets, and the one the move's heading sets.
pub const SPEED_FEATURE: &str = "velocity";
pub const HEADING_FEATURE: &str = "heading";

/// A doubt model loaded for a program, with the user's values of its other features: what `coco plan
/// --doubt MODEL --theta ...` and the experiment's `doubt`/`theta` keys build their calibrator from.
pub struct LoadedDoubt {
    pub model: Box<dyn DoubtModel>,
    pub theta: Theta,
    pub name: String,
}

impl LoadedDoubt {
    /// Loads the model, checks its schema against the program's, and parses `theta`
    /// (`controller=tuning_0`; velocity and heading are set per speed layer and move).
    pub fn load(
        model_path: &Path,
        program_text: &str,
        theta: &str,
    ) -> Result<LoadedDoubt, PlanError> {
        let (model, _) = load_model_for_program(model_path, program_text)
            .map_err(|error| PlanError::Input(error.to_string()))?;
        let theta = Theta::parse(theta).map_err(|error| PlanError::Config(error.to_string()))?;
        Ok(LoadedDoubt {
            model,
            theta,
            name: model_path.display().to_string(),
        })
    }

    /// The calibrator with the doubt crate's default FFT settings (as `coco eval --doubt`).
    pub fn calibrator(&self) -> LearnedDoubt<'_> {
        LearnedDoubt {
            model: self.model.as_ref(),
            theta: self.theta.clone(),
            config: CalibrationConfig::default(),
            name: self.name.clone(),
        }
    }
}

/// Each speed's landscape calibrated per heading class: the layers of
/// `Landscapes::per_speed_and_heading`.
pub fn calibrate_speeds(
    calibrator: &dyn Calibrator,
    grid: &Grid,
    speeds: &[f64],
    landscapes: &[Vec<f64>],
) -> Result<Vec<Vec<Vec<f64>>>, PlanError> {
    speeds
        .iter()
        .zip(landscapes)
        .map(|(&speed, values)| calibrator.calibrate(grid, values, speed))
        .collect()
}

pub struct LearnedDoubt<'a> {
    pub model: &'a dyn DoubtModel,
    /// The user's values of the other doubt features.
    pub theta: Theta,
    pub config: CalibrationConfig,
    /// Shown in reports: the model file.
    pub name: String,
}

impl LearnedDoubt<'_> {
    /// The model's context for one speed layer and move heading; the heading is clamped into its
    /// declared range, every other value must lie in its own.
    fn context(
        &self,
        schema: &DoubtSchema,
        speed: f64,
        heading: f64,
    ) -> Result<Vec<f64>, PlanError> {
        let mut theta = self.theta.clone();
        if schema.feature(SPEED_FEATURE).is_some() {
            theta = theta.with(SPEED_FEATURE, FeatureValue::Number(speed));
        }
        if let Some(feature) = schema.feature(HEADING_FEATURE) {
            let heading = match feature.domain {
                FeatureDomain::Continuous { lo, hi } => heading.clamp(lo, hi),
                FeatureDomain::Categorical(_) => heading,
            };
            theta = theta.with(HEADING_FEATURE, FeatureValue::Number(heading));
        }
        schema
            .context(&theta, OutOfDomain::Error)
            .map(|(context, _)| context)
            .map_err(|error| PlanError::Input(error.to_string()))
    }
}

impl Calibrator for LearnedDoubt<'_> {
    fn calibrate(
        &self,
        grid: &Grid,
        landscape: &[f64],
        speed: f64,
    ) -> Result<Vec<Vec<f64>>, PlanError> {
        let schema = self.model.schema();
        let raster = Raster {
            values: landscape,
            n_x: grid.n_x,
            n_y: grid.n_y,
            cell_width: grid.cell_width(),
            cell_height: grid.cell_height(),
        };
        (0..N_HEADINGS)
            .map(|class| {
                let heading = heading_of_class(class);
                let context = self.context(schema, speed, heading)?;
                let direction = [heading.cos(), heading.sin()];
                let lag_removed =
                    LagRemoved::new(self.model, &context, direction, self.config.seed);
                calibrate(raster, &lag_removed, &context, &self.config)
                    .map(|calibrated| calibrated.values)
                    .map_err(|error| PlanError::Input(error.to_string()))
            })
            .collect()
    }

    fn describe(&self) -> String {
        format!(
            "learned doubt model {} (FFT convolution per speed and heading class, mean lag removed)",
            self.name
        )
    }

    fn time_constant(&self, speed: f64) -> Option<f64> {
        if speed <= 0.0 {
            return None;
        }
        let context = self.context(self.model.schema(), speed, 0.0).ok()?;
        let lag = mean_lag(self.model, &context, [1.0, 0.0], self.config.seed);
        Some(lag.max(0.0) / speed)
    }
}

/// The mean along-track error of a context (metres along `direction`), from seeded draws.
fn mean_lag(model: &dyn DoubtModel, context: &[f64], direction: [f64; 2], seed: u64) -> f64 {
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x006c_6167);
    let along: Vec<f64> = model
        .sample(LAG_SAMPLES, context, &mut rng)
        .iter()
        .map(|e| e[0] * direction[0] + e[1] * direction[1])
        .filter(|along| along.is_finite())
        .collect();
    if along.is_empty() {
        0.0
    } else {
        along.iter().sum::<f64>() / along.len() as f64
    }
}

/// Draws used to estimate the mean along-track error of a context.
const LAG_SAMPLES: usize = 4096;

/// The model's density with the mean along-track error (the controller's lag) of one context removed:
/// `δ'(e) = δ(e + lag u)` for the move's unit direction `u`. The planner's landscapes and the simulation
/// treat the lag as what it is, a delay along the drone's own path (see `crate::calibrate` and
/// `crate::simulate`); what moves the drone off its path is the spread around it and the cross-track
/// error, which this density keeps.
struct LagRemoved<'a> {
    inner: &'a dyn DoubtModel,
    shift: [f64; 2],
}

impl<'a> LagRemoved<'a> {
    fn new(
        inner: &'a dyn DoubtModel,
        context: &[f64],
        direction: [f64; 2],
        seed: u64,
    ) -> LagRemoved<'a> {
        let lag = mean_lag(inner, context, direction, seed);
        LagRemoved {
            inner,
            shift: [lag * direction[0], lag * direction[1]],
        }
    }

    fn shifted(&self, errors: &[[f64; 2]]) -> Vec<[f64; 2]> {
        errors
            .iter()
            .map(|e| [e[0] + self.shift[0], e[1] + self.shift[1]])
            .collect()
    }
}

impl DoubtModel for LagRemoved<'_> {
    fn schema(&self) -> &DoubtSchema {
        self.inner.schema()
    }

    fn log_prob(&self, errors: &[[f64; 2]], context: &[f64]) -> Vec<f64> {
        self.inner.log_prob(&self.shifted(errors), context)
    }

    fn log_prob_each(&self, errors: &[[f64; 2]], contexts: &[f64]) -> Vec<f64> {
        self.inner.log_prob_each(&self.shifted(errors), contexts)
    }

    fn sample(&self, n: usize, context: &[f64], rng: &mut dyn Rng) -> Vec<[f64; 2]> {
        self.inner
            .sample(n, context, rng)
            .into_iter()
            .map(|e| [e[0] - self.shift[0], e[1] - self.shift[1]])
            .collect()
    }
}
