//! The conditional masked autoregressive flow (MAF) of the paper, for inference (log densities, samples).
//!
//! The flow maps an error e (standardised, see `Standardisation`) to a standard normal z through K layers,
//! each a reverse permutation followed by a masked affine autoregressive transform:
//! `y = reverse(x)`, `z_i = s_i(y_<i, c) * y_i + t_i(y_<i, c)` with `s = softplus(u) + 1e-3`, so
//! `log δ(e | c) = log N(z; 0, I) + Σ_layers Σ_i log s_i + log |d standard / d e|`. The scale and shift of
//! coordinate i come from a MADE (masked autoencoder) that sees only the coordinates before i:
//!
//! ```text
//! h = W_in⊙M_in y + b_in + relu(W_c c + b_c)                    initial masked layer + context
//! per residual block: t = W_0 relu(h) + b_0 + (W_bc c + b_bc);  h = h + W_1 relu(t) + b_1
//! (u_0, t_0, u_1, t_1) = W_out⊙M_out h + b_out                   interleaved per coordinate
//! ```
//!
//! For two coordinates the masks are simple: every hidden unit has degree 1, so the initial layer sees
//! only y_0, the hidden-to-hidden masks are all ones, and the outputs of coordinate 0 see no hidden unit
//! (they are the biases: a function of the context alone). Inversion (sampling) is therefore two passes:
//! y_0 from the biases, then y_1 from a pass with y_0 known.
//!
//! The layout, names and formulas are those of nflows (`Flow(CompositeTransform([ReversePermutation,
//! MaskedAffineAutoregressiveTransform(features=2, hidden_features=H, context_features=C)] * K),
//! StandardNormal([2]))`, as in its 0.14 release): transform 2k is the permutation (buffer
//! `_transform._transforms.{2k}._permutation`), transform 2k+1 the MADE with tensors under
//! `_transform._transforms.{2k+1}.autoregressive_net.`: `initial_layer.{weight,bias,mask}`,
//! `context_layer.{weight,bias}`, `blocks.{j}.context_layer.{weight,bias}`,
//! `blocks.{j}.linear_layers.{0,1}.{weight,bias,mask}`, `final_layer.{weight,bias,mask}`. So an nflows
//! state dict exported to safetensors loads unchanged (its masks are checked against ours). The number of
//! layers, hidden units and blocks are read from the tensors. Batches of points go through nalgebra matrix
//! products, so a calibration kernel of thousands of offsets costs one pass per layer.

use crate::error::DoubtError;
use crate::model::{
    context_fits, take_tensor, DoubtModel, ModelHeader, NamedTensor, Standardisation, TensorMap,
};
use crate::schema::DoubtSchema;
use nalgebra::DMatrix;
use rand::Rng;
use rand_distr::{Distribution, StandardNormal};
use std::path::Path;

/// The scale floor of the affine transform (nflows' `_epsilon`).
pub const SCALE_EPSILON: f64 = 1e-3;

/// The tensor name prefix of transform `idx` of the composite transform.
pub fn transform_prefix(idx: usize) -> String {
    format!("_transform._transforms.{idx}.")
}

/// One residual block of a MADE; matrices are stored transposed (in x out) for `points * W`.
#[derive(Clone, Debug)]
pub struct ResidualBlock {
    pub context_t: DMatrix<f64>,
    pub context_bias: Vec<f64>,
    pub linear0_t: DMatrix<f64>,
    pub linear0_bias: Vec<f64>,
    pub linear1_t: DMatrix<f64>,
    pub linear1_bias: Vec<f64>,
}

/// One MADE (with its masks already applied to the weights).
#[derive(Clone, Debug)]
pub struct Made {
    pub initial_t: DMatrix<f64>,
    pub initial_bias: Vec<f64>,
    pub context_t: DMatrix<f64>,
    pub context_bias: Vec<f64>,
    pub blocks: Vec<ResidualBlock>,
    pub final_t: DMatrix<f64>,
    pub final_bias: Vec<f64>,
}

/// The shape of a flow.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct FlowShape {
    pub n_layers: usize,
    pub hidden: usize,
    pub n_blocks: usize,
}

impl FlowShape {
    /// The paper's flow: 5 layers, 100 hidden units (nflows' default of 2 residual blocks).
    pub const PAPER: FlowShape = FlowShape {
        n_layers: 5,
        hidden: 100,
        n_blocks: 2,
    };
}

#[derive(Clone, Debug)]
pub struct ConditionalFlow {
    pub schema: DoubtSchema,
    pub standardisation: Standardisation,
    pub shape: FlowShape,
    pub layers: Vec<Made>,
}

/// The MADE masks for two coordinates: (initial H x 2, final 4 x H), as nflows builds them.
pub fn made_masks(hidden: usize) -> (DMatrix<f64>, DMatrix<f64>) {
    // Input degrees are 1, 2; hidden degrees are all 1 (arange(H) % max(1, D-1) + min(1, D-1) with D = 2);
    // a hidden unit sees inputs of degree <= its own, an output of degree d sees hidden units of degree < d.
    let initial = DMatrix::from_fn(hidden, 2, |_, col| if col == 0 { 1.0 } else { 0.0 });
    let final_mask = DMatrix::from_fn(4, hidden, |row, _| if row >= 2 { 1.0 } else { 0.0 });
    (initial, final_mask)
}

fn softplus(value: f64) -> f64 {
    if value > 30.0 {
        value
    } else {
        value.exp().ln_1p()
    }
}

/// Adds `terms` (1 x H broadcast, or N x H) to `matrix` (N x H).
fn add_rows(matrix: &mut DMatrix<f64>, terms: &DMatrix<f64>) {
    if terms.nrows() == 1 {
        for (col, mut column) in matrix.column_iter_mut().enumerate() {
            let term = terms[(0, col)];
            column.iter_mut().for_each(|value| *value += term);
        }
    } else {
        *matrix += terms;
    }
}

fn add_bias(matrix: &mut DMatrix<f64>, bias: &[f64]) {
    for (col, mut column) in matrix.column_iter_mut().enumerate() {
        let term = bias[col];
        column.iter_mut().for_each(|value| *value += term);
    }
}

/// The context's contribution to one MADE, computed once per batch: R = 1 (one context) or N rows.
struct ContextTerms {
    initial: DMatrix<f64>,
    blocks: Vec<DMatrix<f64>>,
}

impl Made {
    fn context_terms(&self, contexts: &DMatrix<f64>) -> ContextTerms {
        let mut initial = contexts * &self.context_t;
        add_bias(&mut initial, &self.context_bias);
        initial.apply(|value| *value = value.max(0.0));
        let blocks = self
            .blocks
            .iter()
            .map(|block| {
                let mut term = contexts * &block.context_t;
                add_bias(&mut term, &block.context_bias);
                term
            })
            .collect();
        ContextTerms { initial, blocks }
    }

    /// The autoregressive parameters (N x 4: u_0, t_0, u_1, t_1) of the points `inputs` (N x 2).
    fn forward(&self, inputs: &DMatrix<f64>, terms: &ContextTerms) -> DMatrix<f64> {
        let mut hidden = inputs * &self.initial_t;
        add_bias(&mut hidden, &self.initial_bias);
        add_rows(&mut hidden, &terms.initial);
        for (block, block_term) in self.blocks.iter().zip(&terms.blocks) {
            let activated = hidden.map(|value| value.max(0.0));
            let mut temps = activated * &block.linear0_t;
            add_bias(&mut temps, &block.linear0_bias);
            add_rows(&mut temps, block_term);
            temps.apply(|value| *value = value.max(0.0));
            let mut temps = temps * &block.linear1_t;
            add_bias(&mut temps, &block.linear1_bias);
            hidden += temps;
        }
        let mut outputs = hidden * &self.final_t;
        add_bias(&mut outputs, &self.final_bias);
        outputs
    }
}

impl ConditionalFlow {
    /// Reads a flow from model-file tensors (ours or an nflows export).
    pub fn from_tensors(
        path: &Path,
        header: &ModelHeader,
        tensors: &TensorMap,
    ) -> Result<ConditionalFlow, DoubtError> {
        let width = header.schema.context_width();
        let mut layers = Vec::new();
        let mut shape: Option<FlowShape> = None;
        let mut transform_idx = 0;
        loop {
            let prefix = transform_prefix(transform_idx);
            let permutation_name = format!("{prefix}_permutation");
            let made_prefix = format!("{prefix}autoregressive_net.");
            let initial_name = format!("{made_prefix}initial_layer.weight");
            if let Some(permutation) = tensors.get(&permutation_name) {
                if permutation.values != [1.0, 0.0] {
                    return Err(DoubtError::model(
                        path,
                        format!(
                            "`{permutation_name}` is {:?}; only the reverse permutation [1, 0] of the paper's flow is supported",
                            permutation.values
                        ),
                    ));
                }
                if layers.len() * 2 != transform_idx {
                    return Err(DoubtError::model(path, format!("`{permutation_name}`: expected the nflows order (permutation, MADE) per layer")));
                }
            } else if let Some(initial) = tensors.get(&initial_name) {
                if layers.len() * 2 + 1 != transform_idx {
                    return Err(DoubtError::model(path, format!("`{initial_name}`: expected a reverse permutation before every MADE (nflows order)")));
                }
                let hidden = initial.shape.first().copied().unwrap_or(0);
                let made = read_made(path, tensors, &made_prefix, hidden, width)?;
                let this_shape = FlowShape {
                    n_layers: 0,
                    hidden,
                    n_blocks: made.blocks.len(),
                };
                if let Some(previous) = shape {
                    if previous.hidden != hidden || previous.n_blocks != made.blocks.len() {
                        return Err(DoubtError::model(path, format!("`{initial_name}`: every layer needs the same hidden size and block count")));
                    }
                }
                shape = Some(this_shape);
                layers.push(made);
            } else {
                break;
            }
            transform_idx += 1;
        }
        let Some(mut shape) = shape else {
            return Err(DoubtError::model(
                path,
                "no flow layers: expected tensors `_transform._transforms.1.autoregressive_net.*`",
            ));
        };
        shape.n_layers = layers.len();
        Ok(ConditionalFlow {
            schema: header.schema.clone(),
            standardisation: header.standardisation,
            shape,
            layers,
        })
    }

    /// `log δ` of standardised points (N x 2) with contexts (1 x C or N x C), without the jacobian of the
    /// standardisation.
    fn standard_log_prob(&self, points: DMatrix<f64>, contexts: &DMatrix<f64>) -> Vec<f64> {
        let n = points.nrows();
        let mut x = points;
        let mut log_det = vec![0.0; n];
        for made in &self.layers {
            let terms = made.context_terms(contexts);
            // Reverse permutation.
            let y = DMatrix::from_fn(n, 2, |row, col| x[(row, 1 - col)]);
            let params = made.forward(&y, &terms);
            let mut z = DMatrix::zeros(n, 2);
            for row in 0..n {
                for coordinate in 0..2 {
                    let scale = softplus(params[(row, 2 * coordinate)]) + SCALE_EPSILON;
                    let shift = params[(row, 2 * coordinate + 1)];
                    z[(row, coordinate)] = scale * y[(row, coordinate)] + shift;
                    log_det[row] += scale.ln();
                }
            }
            x = z;
        }
        let log_norm = (2.0 * std::f64::consts::PI).ln();
        (0..n)
            .map(|row| log_det[row] - 0.5 * (x[(row, 0)].powi(2) + x[(row, 1)].powi(2)) - log_norm)
            .collect()
    }

    fn standardised_points(&self, errors: &[[f64; 2]]) -> DMatrix<f64> {
        DMatrix::from_fn(errors.len(), 2, |row, col| {
            self.standardisation.forward(errors[row])[col]
        })
    }

    pub fn to_tensors(&self) -> TensorMap {
        let mut tensors = TensorMap::new();
        let mut put = |name: String, shape: Vec<usize>, values: Vec<f64>| {
            tensors.insert(name, NamedTensor { shape, values });
        };
        let transposed = |matrix: &DMatrix<f64>| -> (Vec<usize>, Vec<f64>) {
            // Stored as nflows' (out x in) row-major = our (in x out) column-major.
            (
                vec![matrix.ncols(), matrix.nrows()],
                matrix.as_slice().to_vec(),
            )
        };
        for (layer_idx, made) in self.layers.iter().enumerate() {
            put(
                format!("{}_permutation", transform_prefix(2 * layer_idx)),
                vec![2],
                vec![1.0, 0.0],
            );
            let prefix = format!("{}autoregressive_net.", transform_prefix(2 * layer_idx + 1));
            let (shape, values) = transposed(&made.initial_t);
            put(format!("{prefix}initial_layer.weight"), shape, values);
            put(
                format!("{prefix}initial_layer.bias"),
                vec![made.initial_bias.len()],
                made.initial_bias.clone(),
            );
            let (shape, values) = transposed(&made.context_t);
            put(format!("{prefix}context_layer.weight"), shape, values);
            put(
                format!("{prefix}context_layer.bias"),
                vec![made.context_bias.len()],
                made.context_bias.clone(),
            );
            for (block_idx, block) in made.blocks.iter().enumerate() {
                let block_prefix = format!("{prefix}blocks.{block_idx}.");
                let (shape, values) = transposed(&block.context_t);
                put(format!("{block_prefix}context_layer.weight"), shape, values);
                put(
                    format!("{block_prefix}context_layer.bias"),
                    vec![block.context_bias.len()],
                    block.context_bias.clone(),
                );
                let (shape, values) = transposed(&block.linear0_t);
                put(
                    format!("{block_prefix}linear_layers.0.weight"),
                    shape,
                    values,
                );
                put(
                    format!("{block_prefix}linear_layers.0.bias"),
                    vec![block.linear0_bias.len()],
                    block.linear0_bias.clone(),
                );
                let (shape, values) = transposed(&block.linear1_t);
                put(
                    format!("{block_prefix}linear_layers.1.weight"),
                    shape,
                    values,
                );
                put(
                    format!("{block_prefix}linear_layers.1.bias"),
                    vec![block.linear1_bias.len()],
                    block.linear1_bias.clone(),
                );
            }
            let (shape, values) = transposed(&made.final_t);
            put(format!("{prefix}final_layer.weight"), shape, values);
            put(
                format!("{prefix}final_layer.bias"),
                vec![made.final_bias.len()],
                made.final_bias.clone(),
            );
        }
        tensors
    }
}

/// A weight tensor (out x in, row-major as torch stores it) as our transposed (in x out) matrix.
fn weight_t(
    path: &Path,
    tensors: &TensorMap,
    name: &str,
    out_features: usize,
    in_features: usize,
) -> Result<DMatrix<f64>, DoubtError> {
    let values = take_tensor(path, tensors, name, &[out_features, in_features])?;
    // Row-major (out x in) is column-major (in x out).
    Ok(DMatrix::from_column_slice(
        in_features,
        out_features,
        &values,
    ))
}

/// Checks an optional mask tensor against ours (an nflows export carries them).
fn check_mask(
    path: &Path,
    tensors: &TensorMap,
    name: &str,
    expected_out_in: &DMatrix<f64>,
) -> Result<(), DoubtError> {
    let Some(mask) = tensors.get(name) else {
        return Ok(());
    };
    let expected: Vec<f64> = expected_out_in.transpose().as_slice().to_vec();
    if mask.shape != [expected_out_in.nrows(), expected_out_in.ncols()] || mask.values != expected {
        return Err(DoubtError::model(
            path,
            format!("`{name}` is not the MADE mask of a two-coordinate flow with sequential degrees (random masks are not supported)"),
        ));
    }
    Ok(())
}

fn read_made(
    path: &Path,
    tensors: &TensorMap,
    prefix: &str,
    hidden: usize,
    width: usize,
) -> Result<Made, DoubtError> {
    let (initial_mask, final_mask) = made_masks(hidden);
    check_mask(
        path,
        tensors,
        &format!("{prefix}initial_layer.mask"),
        &initial_mask,
    )?;
    check_mask(
        path,
        tensors,
        &format!("{prefix}final_layer.mask"),
        &final_mask,
    )?;
    let mut initial_t = weight_t(
        path,
        tensors,
        &format!("{prefix}initial_layer.weight"),
        hidden,
        2,
    )?;
    initial_t.component_mul_assign(&initial_mask.transpose());
    let mut final_t = weight_t(
        path,
        tensors,
        &format!("{prefix}final_layer.weight"),
        4,
        hidden,
    )?;
    final_t.component_mul_assign(&final_mask.transpose());
    let bias = |name: String, len: usize| take_tensor(path, tensors, &name, &[len]);
    let mut blocks = Vec::new();
    let all_ones = DMatrix::from_element(hidden, hidden, 1.0);
    while tensors.contains_key(&format!(
        "{prefix}blocks.{}.linear_layers.0.weight",
        blocks.len()
    )) {
        let block_prefix = format!("{prefix}blocks.{}.", blocks.len());
        check_mask(
            path,
            tensors,
            &format!("{block_prefix}linear_layers.0.mask"),
            &all_ones,
        )?;
        check_mask(
            path,
            tensors,
            &format!("{block_prefix}linear_layers.1.mask"),
            &all_ones,
        )?;
        blocks.push(ResidualBlock {
            context_t: weight_t(
                path,
                tensors,
                &format!("{block_prefix}context_layer.weight"),
                hidden,
                width,
            )?,
            context_bias: bias(format!("{block_prefix}context_layer.bias"), hidden)?,
            linear0_t: weight_t(
                path,
                tensors,
                &format!("{block_prefix}linear_layers.0.weight"),
                hidden,
                hidden,
            )?,
            linear0_bias: bias(format!("{block_prefix}linear_layers.0.bias"), hidden)?,
            linear1_t: weight_t(
                path,
                tensors,
                &format!("{block_prefix}linear_layers.1.weight"),
                hidden,
                hidden,
            )?,
            linear1_bias: bias(format!("{block_prefix}linear_layers.1.bias"), hidden)?,
        });
    }
    Ok(Made {
        initial_t,
        initial_bias: bias(format!("{prefix}initial_layer.bias"), hidden)?,
        context_t: weight_t(
            path,
            tensors,
            &format!("{prefix}context_layer.weight"),
            hidden,
            width,
        )?,
        context_bias: bias(format!("{prefix}context_layer.bias"), hidden)?,
        blocks,
        final_t,
        final_bias: bias(format!("{prefix}final_layer.bias"), 4)?,
    })
}

impl DoubtModel for ConditionalFlow {
    fn schema(&self) -> &DoubtSchema {
        &self.schema
    }

    fn log_prob(&self, errors: &[[f64; 2]], context: &[f64]) -> Vec<f64> {
        if !context_fits(&self.schema, context) {
            return vec![f64::NAN; errors.len()];
        }
        let contexts = DMatrix::from_row_slice(1, context.len(), context);
        let jacobian = self.standardisation.log_jacobian();
        self.standard_log_prob(self.standardised_points(errors), &contexts)
            .into_iter()
            .map(|value| value + jacobian)
            .collect()
    }

    fn log_prob_each(&self, errors: &[[f64; 2]], contexts: &[f64]) -> Vec<f64> {
        let width = self.schema.context_width();
        if contexts.len() != errors.len() * width {
            return vec![f64::NAN; errors.len()];
        }
        let contexts = DMatrix::from_row_slice(errors.len(), width, contexts);
        let jacobian = self.standardisation.log_jacobian();
        self.standard_log_prob(self.standardised_points(errors), &contexts)
            .into_iter()
            .map(|value| value + jacobian)
            .collect()
    }

    fn sample(&self, n: usize, context: &[f64], rng: &mut dyn Rng) -> Vec<[f64; 2]> {
        if !context_fits(&self.schema, context) {
            return vec![[f64::NAN; 2]; n];
        }
        let contexts = DMatrix::from_row_slice(1, context.len(), context);
        let mut z = DMatrix::from_fn(n, 2, |_, _| StandardNormal.sample(&mut *rng));
        for made in self.layers.iter().rev() {
            let terms = made.context_terms(&contexts);
            // Invert z = s(y_<i) * y + t(y_<i) coordinate by coordinate: coordinate 0's parameters do not
            // depend on y, coordinate 1's depend on y_0 only.
            let mut y = DMatrix::zeros(n, 2);
            for coordinate in 0..2 {
                let params = made.forward(&y, &terms);
                for row in 0..n {
                    let scale = softplus(params[(row, 2 * coordinate)]) + SCALE_EPSILON;
                    let shift = params[(row, 2 * coordinate + 1)];
                    y[(row, coordinate)] = (z[(row, coordinate)] - shift) / scale;
                }
            }
            // Undo the reverse permutation.
            z = DMatrix::from_fn(n, 2, |row, col| y[(row, 1 - col)]);
        }
        (0..n)
            .map(|row| self.standardisation.inverse([z[(row, 0)], z[(row, 1)]]))
            .collect()
    }
}
