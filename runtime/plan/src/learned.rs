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
use coco_doubt::model::DoubtModel;
use coco_doubt::schema::{DoubtSchema, FeatureDomain, FeatureValue, OutOfDomain, Theta};
use coco_eval::grid::Grid;

/// The doubt feature the speed layer sets, and the one the move's heading sets.
pub const SPEED_FEATURE: &str = "velocity";
pub const HEADING_FEATURE: &str = "heading";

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
                let context = self.context(schema, speed, heading_of_class(class))?;
                calibrate(raster, self.model, &context, &self.config)
                    .map(|calibrated| calibrated.values)
                    .map_err(|error| PlanError::Input(error.to_string()))
            })
            .collect()
    }

    fn describe(&self) -> String {
        format!(
            "learned doubt model {} (FFT convolution per speed and heading class)",
            self.name
        )
    }
}
