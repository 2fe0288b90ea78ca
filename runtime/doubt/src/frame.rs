//! The frame a doubt model describes the error in: the world's axes, or the axes of the agent's heading.
//!
//! A tracking controller errs mostly along its direction of travel (it lags) and a little across it;
//! in world axes that density turns with the heading, so a model conditioned on the heading has to
//! learn the rotation from data, and it only sees the headings that were flown (the testbed's flights
//! go mostly along the axes: a flow trained in world axes answered diagonal headings with densities
//! no flight showed). In the heading frame the error is `[along, cross]`: `along = e . u` and
//! `cross = e . n` for the heading's unit vector `u = (cos h, sin h)` and its left normal
//! `n = (-sin h, cos h)`. The rotation is exact for every heading, has Jacobian 1 (densities are
//! unchanged), and leaves the model to learn only what the rotation does not explain (the heading stays
//! in the context).
//!
//! [`ErrorFrame::Heading`] needs a continuous doubt feature named `heading` (radians); the model file's
//! header records the frame, and [`HeadingFramed`] wraps a model trained in it so that it answers in
//! world axes like any other. Old files have no frame entry and read as [`ErrorFrame::World`].

use crate::error::DoubtError;
use crate::model::DoubtModel;
use crate::schema::{DoubtSchema, FeatureDomain};
use rand::Rng;
use serde::{Deserialize, Serialize};

/// The feature whose value is the heading in radians.
pub const HEADING_FEATURE: &str = "heading";

#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ErrorFrame {
    /// Errors in the map's x and y.
    #[default]
    World,
    /// Errors as `[along, cross]` of the context's heading.
    Heading,
}

impl ErrorFrame {
    pub fn parse(text: &str) -> Result<ErrorFrame, DoubtError> {
        match text {
            "world" => Ok(ErrorFrame::World),
            "heading" => Ok(ErrorFrame::Heading),
            other => Err(DoubtError::Usage(format!(
                "--frame: unknown frame `{other}` (expected world or heading)"
            ))),
        }
    }

    /// The default for a schema: the heading frame when the schema has a heading to turn with.
    pub fn default_for(schema: &DoubtSchema) -> ErrorFrame {
        if HeadingSlot::of(schema).is_ok() {
            ErrorFrame::Heading
        } else {
            ErrorFrame::World
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            ErrorFrame::World => "world",
            ErrorFrame::Heading => "heading",
        }
    }
}

/// Where the heading sits in a context vector, and how it was scaled there.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HeadingSlot {
    offset: usize,
    lo: f64,
    hi: f64,
}

impl HeadingSlot {
    /// The slot of the continuous `heading` feature; an error when the schema has none.
    pub fn of(schema: &DoubtSchema) -> Result<HeadingSlot, DoubtError> {
        let mut offset = 0;
        for feature in &schema.features {
            if feature.name == HEADING_FEATURE {
                return match feature.domain {
                    FeatureDomain::Continuous { lo, hi } => Ok(HeadingSlot { offset, lo, hi }),
                    FeatureDomain::Categorical(_) => Err(DoubtError::Schema(format!(
                        "the heading frame needs `{HEADING_FEATURE}` to be a number in radians, it is categorical"
                    ))),
                };
            }
            offset += feature.width();
        }
        Err(DoubtError::Schema(format!(
            "the heading frame needs a doubt feature `{HEADING_FEATURE}` (radians); the program declares {}",
            schema.describe()
        )))
    }

    /// The heading of a context (the schema scales `[lo, hi]` onto `[-1, 1]`).
    pub fn heading(&self, context: &[f64]) -> f64 {
        let scaled = context.get(self.offset).copied().unwrap_or(f64::NAN);
        self.lo + (scaled + 1.0) * 0.5 * (self.hi - self.lo)
    }
}

/// `e` in the frame of heading `h`: `[along, cross]`.
pub fn to_heading_frame(error: [f64; 2], heading: f64) -> [f64; 2] {
    let (sin, cos) = heading.sin_cos();
    [
        error[0] * cos + error[1] * sin,
        -error[0] * sin + error[1] * cos,
    ]
}

/// `[along, cross]` of heading `h` back in world axes.
pub fn from_heading_frame(local: [f64; 2], heading: f64) -> [f64; 2] {
    let (sin, cos) = heading.sin_cos();
    [
        local[0] * cos - local[1] * sin,
        local[0] * sin + local[1] * cos,
    ]
}

/// A model trained on heading-frame errors, answering in world axes.
pub struct HeadingFramed {
    inner: Box<dyn DoubtModel>,
    slot: HeadingSlot,
}

impl HeadingFramed {
    pub fn new(inner: Box<dyn DoubtModel>) -> Result<HeadingFramed, DoubtError> {
        let slot = HeadingSlot::of(inner.schema())?;
        Ok(HeadingFramed { inner, slot })
    }
}

impl DoubtModel for HeadingFramed {
    fn schema(&self) -> &DoubtSchema {
        self.inner.schema()
    }

    fn log_prob(&self, errors: &[[f64; 2]], context: &[f64]) -> Vec<f64> {
        let heading = self.slot.heading(context);
        let local: Vec<[f64; 2]> = errors
            .iter()
            .map(|error| to_heading_frame(*error, heading))
            .collect();
        self.inner.log_prob(&local, context)
    }

    fn log_prob_each(&self, errors: &[[f64; 2]], contexts: &[f64]) -> Vec<f64> {
        let width = self.inner.schema().context_width().max(1);
        let local: Vec<[f64; 2]> = errors
            .iter()
            .zip(contexts.chunks(width))
            .map(|(error, context)| to_heading_frame(*error, self.slot.heading(context)))
            .collect();
        self.inner.log_prob_each(&local, contexts)
    }

    fn sample(&self, n: usize, context: &[f64], rng: &mut dyn Rng) -> Vec<[f64; 2]> {
        let heading = self.slot.heading(context);
        self.inner
            .sample(n, context, rng)
            .into_iter()
            .map(|local| from_heading_frame(local, heading))
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_rotation_is_orthonormal_and_inverts() {
        for heading in [-3.1, -1.0, 0.0, 0.7, 1.2, 3.0] {
            let error = [0.3, -0.12];
            let local = to_heading_frame(error, heading);
            assert!((local[0].hypot(local[1]) - error[0].hypot(error[1])).abs() < 1e-12);
            let back = from_heading_frame(local, heading);
            assert!((back[0] - error[0]).abs() < 1e-12 && (back[1] - error[1]).abs() < 1e-12);
        }
        // Heading north: an error pointing north is all along-track, one pointing west is to the left.
        let north = std::f64::consts::FRAC_PI_2;
        let along = to_heading_frame([0.0, 0.4], north);
        assert!((along[0] - 0.4).abs() < 1e-12 && along[1].abs() < 1e-12);
        let left = to_heading_frame([-0.1, 0.0], north);
        assert!(left[0].abs() < 1e-12 && (left[1] - 0.1).abs() < 1e-12);
    }
}
