//! The conditional Gaussian baseline: δ(e | c) = N(e; μ(c), L(c) L(c)ᵀ), the yardstick the flow must beat.
//!
//! In standardised error space (see `Standardisation`) the mean is affine in the context vector c,
//! `μ = W_μ c + b_μ`, and so are the three free entries of the lower-triangular Cholesky factor,
//! `(log L00, L10, log L11) = W_L c + b_L`; the logarithms keep the diagonal positive, so every parameter
//! value is a valid covariance and maximum likelihood is an unconstrained problem (solved with Adam in
//! `train.rs`, the same loop as the flow's). The log density uses the factor directly: with
//! `w = L⁻¹ (e - μ)` (forward substitution), `log δ = -log 2π - log L00 - log L11 - |w|² / 2`; a sample is
//! `μ + L z` with z standard normal.
//!
//! Tensors in the model file: `gaussian.mean.weight` (2 x C), `gaussian.mean.bias` (2),
//! `gaussian.cholesky.weight` (3 x C), `gaussian.cholesky.bias` (3), all in standardised space.

use crate::error::DoubtError;
use crate::model::{
    context_fits, take_tensor, DoubtModel, ModelHeader, NamedTensor, Standardisation, TensorMap,
};
use crate::schema::DoubtSchema;
use nalgebra::{Matrix2, Vector2};
use rand::Rng;
use rand_distr::{Distribution, StandardNormal};
use std::path::Path;

pub const MEAN_WEIGHT: &str = "gaussian.mean.weight";
pub const MEAN_BIAS: &str = "gaussian.mean.bias";
pub const CHOLESKY_WEIGHT: &str = "gaussian.cholesky.weight";
pub const CHOLESKY_BIAS: &str = "gaussian.cholesky.bias";

#[derive(Clone, Debug)]
pub struct ConditionalGaussian {
    pub schema: DoubtSchema,
    pub standardisation: Standardisation,
    /// Row-major 2 x C.
    pub mean_weight: Vec<f64>,
    pub mean_bias: [f64; 2],
    /// Row-major 3 x C.
    pub cholesky_weight: Vec<f64>,
    pub cholesky_bias: [f64; 3],
}

/// The Gaussian at one context, in metres.
#[derive(Clone, Copy, Debug)]
pub struct GaussianAtContext {
    pub mean: Vector2<f64>,
    /// Lower-triangular Cholesky factor of the covariance.
    pub cholesky: Matrix2<f64>,
}

impl GaussianAtContext {
    pub fn covariance(&self) -> Matrix2<f64> {
        self.cholesky * self.cholesky.transpose()
    }

    pub fn log_prob(&self, error: [f64; 2]) -> f64 {
        let l = &self.cholesky;
        let d0 = error[0] - self.mean[0];
        let d1 = error[1] - self.mean[1];
        let w0 = d0 / l[(0, 0)];
        let w1 = (d1 - l[(1, 0)] * w0) / l[(1, 1)];
        -(2.0 * std::f64::consts::PI).ln()
            - l[(0, 0)].ln()
            - l[(1, 1)].ln()
            - 0.5 * (w0 * w0 + w1 * w1)
    }
}

impl ConditionalGaussian {
    pub fn from_tensors(
        path: &Path,
        header: &ModelHeader,
        tensors: &TensorMap,
    ) -> Result<ConditionalGaussian, DoubtError> {
        let width = header.schema.context_width();
        let mean_weight = take_tensor(path, tensors, MEAN_WEIGHT, &[2, width])?;
        let mean_bias = take_tensor(path, tensors, MEAN_BIAS, &[2])?;
        let cholesky_weight = take_tensor(path, tensors, CHOLESKY_WEIGHT, &[3, width])?;
        let cholesky_bias = take_tensor(path, tensors, CHOLESKY_BIAS, &[3])?;
        Ok(ConditionalGaussian {
            schema: header.schema.clone(),
            standardisation: header.standardisation,
            mean_weight,
            mean_bias: [mean_bias[0], mean_bias[1]],
            cholesky_weight,
            cholesky_bias: [cholesky_bias[0], cholesky_bias[1], cholesky_bias[2]],
        })
    }

    pub fn to_tensors(&self) -> TensorMap {
        let width = self.schema.context_width();
        TensorMap::from([
            (
                MEAN_WEIGHT.to_string(),
                NamedTensor {
                    shape: vec![2, width],
                    values: self.mean_weight.clone(),
                },
            ),
            (
                MEAN_BIAS.to_string(),
                NamedTensor {
                    shape: vec![2],
                    values: self.mean_bias.to_vec(),
                },
            ),
            (
                CHOLESKY_WEIGHT.to_string(),
                NamedTensor {
                    shape: vec![3, width],
                    values: self.cholesky_weight.clone(),
                },
            ),
            (
                CHOLESKY_BIAS.to_string(),
                NamedTensor {
                    shape: vec![3],
                    values: self.cholesky_bias.to_vec(),
                },
            ),
        ])
    }

    /// The Gaussian at a context, in metres (the standardisation undone).
    pub fn at(&self, context: &[f64]) -> GaussianAtContext {
        let width = self.schema.context_width();
        let affine = |weights: &[f64], bias: f64, row: usize| -> f64 {
            bias + (0..width)
                .map(|col| weights[row * width + col] * context[col])
                .sum::<f64>()
        };
        let standard_mean = [
            affine(&self.mean_weight, self.mean_bias[0], 0),
            affine(&self.mean_weight, self.mean_bias[1], 1),
        ];
        let log_l00 = affine(&self.cholesky_weight, self.cholesky_bias[0], 0);
        let l10 = affine(&self.cholesky_weight, self.cholesky_bias[1], 1);
        let log_l11 = affine(&self.cholesky_weight, self.cholesky_bias[2], 2);
        let standard_cholesky = Matrix2::new(log_l00.exp(), 0.0, l10, log_l11.exp());
        let std = Matrix2::new(
            self.standardisation.std[0],
            0.0,
            0.0,
            self.standardisation.std[1],
        );
        let mean = self.standardisation.inverse(standard_mean);
        GaussianAtContext {
            mean: Vector2::new(mean[0], mean[1]),
            // e = D s + m with s ~ N(μ_s, L_s L_sᵀ), so the factor in metres is D L_s (still lower-triangular).
            cholesky: std * standard_cholesky,
        }
    }
}

impl DoubtModel for ConditionalGaussian {
    fn schema(&self) -> &DoubtSchema {
        &self.schema
    }

    fn log_prob(&self, errors: &[[f64; 2]], context: &[f64]) -> Vec<f64> {
        if !context_fits(&self.schema, context) {
            return vec![f64::NAN; errors.len()];
        }
        let gaussian = self.at(context);
        errors
            .iter()
            .map(|error| gaussian.log_prob(*error))
            .collect()
    }

    fn log_prob_each(&self, errors: &[[f64; 2]], contexts: &[f64]) -> Vec<f64> {
        let width = self.schema.context_width();
        if contexts.len() != errors.len() * width {
            return vec![f64::NAN; errors.len()];
        }
        errors
            .iter()
            .enumerate()
            .map(|(row, error)| {
                self.at(&contexts[row * width..(row + 1) * width])
                    .log_prob(*error)
            })
            .collect()
    }

    fn sample(&self, n: usize, context: &[f64], rng: &mut dyn Rng) -> Vec<[f64; 2]> {
        if !context_fits(&self.schema, context) {
            return vec![[f64::NAN; 2]; n];
        }
        let gaussian = self.at(context);
        (0..n)
            .map(|_| {
                let z = Vector2::new(
                    StandardNormal.sample(&mut *rng),
                    StandardNormal.sample(&mut *rng),
                );
                let error = gaussian.mean + gaussian.cholesky * z;
                [error[0], error[1]]
            })
            .collect()
    }
}
