//! Maximum-likelihood training of both doubt models in candle (CPU, autograd, Adam).
//!
//! The rows of the logs are split into a training and a validation part: by whole flights when there are
//! at least five log files (rows of one flight are strongly correlated, so a row split would flatter the
//! validation score), by rows otherwise; the split is a seeded shuffle. The errors are standardised with the
//! training part's mean and standard deviation (stored in the model), the parameters are initialised from
//! a seeded ChaCha generator (candle's CPU generator cannot be seeded), and every epoch visits the training
//! rows in a seeded random order in minibatches, minimising the mean negative log density with Adam. After
//! each epoch the mean log-likelihood per row of both parts is reported in metres (the standardisation's
//! jacobian added back). Training stops after `patience` epochs without a better validation score, and the
//! parameters of the best epoch are kept.
//!
//! The candle graph computes exactly what `flow.rs` and `gaussian.rs` compute in f64 (a test checks it), with
//! the same tensor names, so the trained tensors are exported by name and loaded by the inference code.

use crate::error::DoubtError;
use crate::flow::{made_masks, transform_prefix, FlowShape};
use crate::frame::{to_heading_frame, ErrorFrame, HeadingSlot};
use crate::gaussian::{CHOLESKY_BIAS, CHOLESKY_WEIGHT, MEAN_BIAS, MEAN_WEIGHT};
use crate::logs::LogDataset;
use crate::model::{
    DoubtModel, ModelHeader, ModelKind, NamedTensor, Standardisation, TensorMap, TrainingSummary,
    MODEL_FORMAT,
};
use candle_core::{DType, Device, Tensor, Var};
use candle_nn::Optimizer;
use rand::seq::SliceRandom;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::path::Path;

#[derive(Clone, Debug)]
pub struct TrainConfig {
    pub kind: ModelKind,
    pub shape: FlowShape,
    pub max_epochs: usize,
    pub batch_size: usize,
    pub learning_rate: f64,
    pub validation_fraction: f64,
    pub patience: usize,
    pub seed: u64,
    /// The axes the errors are modelled in (`frame.rs`).
    pub frame: ErrorFrame,
}

impl Default for TrainConfig {
    fn default() -> TrainConfig {
        TrainConfig {
            kind: ModelKind::Flow,
            shape: FlowShape::PAPER,
            max_epochs: 200,
            batch_size: 256,
            learning_rate: 1e-3,
            validation_fraction: 0.2,
            patience: 15,
            seed: 0,
            frame: ErrorFrame::World,
        }
    }
}

/// One line of the training log.
#[derive(Clone, Copy, Debug)]
pub struct EpochReport {
    pub epoch: usize,
    pub max_epochs: usize,
    pub train_log_likelihood: f64,
    pub validation_log_likelihood: f64,
    pub improved: bool,
}

/// A trained model: its header and tensors, ready to save or to load for inference.
#[derive(Clone, Debug)]
pub struct TrainedModel {
    pub header: ModelHeader,
    pub tensors: TensorMap,
}

impl TrainedModel {
    pub fn save(&self, path: &Path) -> Result<(), DoubtError> {
        crate::model::write_model_file(path, &self.header, &self.tensors)
    }

    /// The model for inference (through the same loader as a file).
    pub fn to_model(&self) -> Result<Box<dyn DoubtModel>, DoubtError> {
        crate::model::model_from_parts(Path::new("<trained model>"), &self.header, &self.tensors)
    }
}

/// The trainable parameters with their file names.
struct Parameters {
    entries: Vec<(String, Var)>,
}

impl Parameters {
    fn uniform(
        &mut self,
        name: String,
        shape: &[usize],
        bound: f64,
        rng: &mut ChaCha8Rng,
    ) -> Result<Var, DoubtError> {
        let count: usize = shape.iter().product();
        let values: Vec<f32> = (0..count)
            .map(|_| rng.random_range(-bound..=bound) as f32)
            .collect();
        let var = Var::from_tensor(&Tensor::from_vec(values, shape, &Device::Cpu)?)?;
        self.entries.push((name, var.clone()));
        Ok(var)
    }

    /// The parameters by name, plus the reverse-permutation buffers of a flow's even transforms (nflows
    /// stores them in its state dict, and the loader expects them).
    fn export(&self, flow_layers: usize) -> Result<TensorMap, DoubtError> {
        let mut tensors = TensorMap::new();
        for layer_idx in 0..flow_layers {
            tensors.insert(
                format!("{}_permutation", transform_prefix(2 * layer_idx)),
                NamedTensor {
                    shape: vec![2],
                    values: vec![1.0, 0.0],
                },
            );
        }
        for (name, var) in &self.entries {
            let shape = var.as_tensor().dims().to_vec();
            let values: Vec<f64> = var
                .as_tensor()
                .flatten_all()?
                .to_dtype(DType::F64)?
                .to_vec1()?;
            tensors.insert(name.clone(), NamedTensor { shape, values });
        }
        Ok(tensors)
    }
}

fn linear(inputs: &Tensor, weight: &Tensor, bias: &Tensor) -> candle_core::Result<Tensor> {
    inputs.matmul(&weight.t()?)?.broadcast_add(bias)
}

/// `log(1 + exp(u))` without overflow.
fn softplus(values: &Tensor) -> candle_core::Result<Tensor> {
    let tail = ((values.abs()?.neg()?.exp()? + 1.0)?).log()?;
    values.relu()? + tail
}

struct CandleBlock {
    context_weight: Var,
    context_bias: Var,
    linear0_weight: Var,
    linear0_bias: Var,
    linear1_weight: Var,
    linear1_bias: Var,
}

struct CandleMade {
    initial_weight: Var,
    initial_bias: Var,
    context_weight: Var,
    context_bias: Var,
    blocks: Vec<CandleBlock>,
    final_weight: Var,
    final_bias: Var,
}

enum CandleDensity {
    Flow {
        layers: Vec<CandleMade>,
        initial_mask: Tensor,
        final_mask: Tensor,
    },
    Gaussian {
        mean_weight: Var,
        mean_bias: Var,
        cholesky_weight: Var,
        cholesky_bias: Var,
    },
}

const LOG_TWO_PI: f64 = 1.837_877_066_409_345_5;

impl CandleDensity {
    fn new(
        kind: ModelKind,
        shape: FlowShape,
        width: usize,
        rng: &mut ChaCha8Rng,
        parameters: &mut Parameters,
    ) -> Result<CandleDensity, DoubtError> {
        match kind {
            ModelKind::Gaussian => Ok(CandleDensity::Gaussian {
                // Zero start: N(0, I) in standardised space, the moment match of the training data.
                mean_weight: parameters.uniform(MEAN_WEIGHT.to_string(), &[2, width], 0.0, rng)?,
                mean_bias: parameters.uniform(MEAN_BIAS.to_string(), &[2], 0.0, rng)?,
                cholesky_weight: parameters.uniform(
                    CHOLESKY_WEIGHT.to_string(),
                    &[3, width],
                    0.0,
                    rng,
                )?,
                cholesky_bias: parameters.uniform(CHOLESKY_BIAS.to_string(), &[3], 0.0, rng)?,
            }),
            ModelKind::Flow => {
                let hidden = shape.hidden;
                let mut layers = Vec::new();
                // PyTorch's default Linear init, U(-1/sqrt(in), 1/sqrt(in)); the last layer of a residual
                // block starts near zero (nflows' zero_initialization), so each block starts as identity.
                let bound = |fan_in: usize| 1.0 / (fan_in.max(1) as f64).sqrt();
                for layer_idx in 0..shape.n_layers {
                    let prefix =
                        format!("{}autoregressive_net.", transform_prefix(2 * layer_idx + 1));
                    let mut blocks = Vec::new();
                    for block_idx in 0..shape.n_blocks {
                        let block_prefix = format!("{prefix}blocks.{block_idx}.");
                        blocks.push(CandleBlock {
                            context_weight: parameters.uniform(
                                format!("{block_prefix}context_layer.weight"),
                                &[hidden, width],
                                bound(width),
                                rng,
                            )?,
                            context_bias: parameters.uniform(
                                format!("{block_prefix}context_layer.bias"),
                                &[hidden],
                                bound(width),
                                rng,
                            )?,
                            linear0_weight: parameters.uniform(
                                format!("{block_prefix}linear_layers.0.weight"),
                                &[hidden, hidden],
                                bound(hidden),
                                rng,
                            )?,
                            linear0_bias: parameters.uniform(
                                format!("{block_prefix}linear_layers.0.bias"),
                                &[hidden],
                                bound(hidden),
                                rng,
                            )?,
                            linear1_weight: parameters.uniform(
                                format!("{block_prefix}linear_layers.1.weight"),
                                &[hidden, hidden],
                                1e-3,
                                rng,
                            )?,
                            linear1_bias: parameters.uniform(
                                format!("{block_prefix}linear_layers.1.bias"),
                                &[hidden],
                                1e-3,
                                rng,
                            )?,
                        });
                    }
                    layers.push(CandleMade {
                        initial_weight: parameters.uniform(
                            format!("{prefix}initial_layer.weight"),
                            &[hidden, 2],
                            bound(2),
                            rng,
                        )?,
                        initial_bias: parameters.uniform(
                            format!("{prefix}initial_layer.bias"),
                            &[hidden],
                            bound(2),
                            rng,
                        )?,
                        context_weight: parameters.uniform(
                            format!("{prefix}context_layer.weight"),
                            &[hidden, width],
                            bound(width),
                            rng,
                        )?,
                        context_bias: parameters.uniform(
                            format!("{prefix}context_layer.bias"),
                            &[hidden],
                            bound(width),
                            rng,
                        )?,
                        blocks,
                        final_weight: parameters.uniform(
                            format!("{prefix}final_layer.weight"),
                            &[4, hidden],
                            bound(hidden),
                            rng,
                        )?,
                        final_bias: parameters.uniform(
                            format!("{prefix}final_layer.bias"),
                            &[4],
                            bound(hidden),
                            rng,
                        )?,
                    });
                }
                let (initial_mask, final_mask) = made_masks(hidden);
                // nalgebra is column-major; candle wants row-major (out x in).
                let to_tensor = |mask: &nalgebra::DMatrix<f64>| -> candle_core::Result<Tensor> {
                    let values: Vec<f32> = mask
                        .transpose()
                        .as_slice()
                        .iter()
                        .map(|value| *value as f32)
                        .collect();
                    Tensor::from_vec(values, (mask.nrows(), mask.ncols()), &Device::Cpu)
                };
                Ok(CandleDensity::Flow {
                    layers,
                    initial_mask: to_tensor(&initial_mask)?,
                    final_mask: to_tensor(&final_mask)?,
                })
            }
        }
    }

    /// Log densities (B) of standardised points (B x 2) with contexts (B x C).
    fn log_prob(&self, points: &Tensor, contexts: &Tensor) -> candle_core::Result<Tensor> {
        match self {
            CandleDensity::Gaussian {
                mean_weight,
                mean_bias,
                cholesky_weight,
                cholesky_bias,
            } => {
                let mean = linear(contexts, mean_weight, mean_bias)?;
                let cholesky = linear(contexts, cholesky_weight, cholesky_bias)?;
                let log_l00 = cholesky.narrow(1, 0, 1)?;
                let l10 = cholesky.narrow(1, 1, 1)?;
                let log_l11 = cholesky.narrow(1, 2, 1)?;
                let difference = (points - mean)?;
                let w0 = (difference.narrow(1, 0, 1)? * log_l00.neg()?.exp()?)?;
                let w1 =
                    ((difference.narrow(1, 1, 1)? - (&l10 * &w0)?)? * log_l11.neg()?.exp()?)?;
                let quadratic = ((w0.sqr()? + w1.sqr()?)? * 0.5)?;
                let log_prob = ((log_l00 + log_l11)? + quadratic)?.neg()?;
                (log_prob - LOG_TWO_PI)?.squeeze(1)
            }
            CandleDensity::Flow {
                layers,
                initial_mask,
                final_mask,
            } => {
                let mut x = points.clone();
                let mut log_det: Option<Tensor> = None;
                for made in layers {
                    let y = Tensor::cat(&[x.narrow(1, 1, 1)?, x.narrow(1, 0, 1)?], 1)?;
                    let initial_weight = (made.initial_weight.as_tensor() * initial_mask)?;
                    let mut hidden = linear(&y, &initial_weight, &made.initial_bias)?;
                    hidden = (hidden
                        + linear(contexts, &made.context_weight, &made.context_bias)?.relu()?)?;
                    for block in &made.blocks {
                        let temps =
                            linear(&hidden.relu()?, &block.linear0_weight, &block.linear0_bias)?;
                        let temps = (temps
                            + linear(contexts, &block.context_weight, &block.context_bias)?)?;
                        let temps =
                            linear(&temps.relu()?, &block.linear1_weight, &block.linear1_bias)?;
                        hidden = (hidden + temps)?;
                    }
                    let final_weight = (made.final_weight.as_tensor() * final_mask)?;
                    let params = linear(&hidden, &final_weight, &made.final_bias)?;
                    let unconstrained =
                        Tensor::cat(&[params.narrow(1, 0, 1)?, params.narrow(1, 2, 1)?], 1)?;
                    let shift =
                        Tensor::cat(&[params.narrow(1, 1, 1)?, params.narrow(1, 3, 1)?], 1)?;
                    let scale = (softplus(&unconstrained)? + crate::flow::SCALE_EPSILON)?;
                    let layer_log_det = scale.log()?.sum(1)?;
                    log_det = Some(match log_det {
                        None => layer_log_det,
                        Some(total) => (total + layer_log_det)?,
                    });
                    x = ((scale * y)? + shift)?;
                }
                let base = ((x.sqr()?.sum(1)? * -0.5)? - LOG_TWO_PI)?;
                match log_det {
                    Some(log_det) => base + log_det,
                    None => Ok(base),
                }
            }
        }
    }
}

/// Rows of the training and validation parts.
fn split_rows(
    dataset: &LogDataset,
    fraction: f64,
    rng: &mut ChaCha8Rng,
) -> (Vec<usize>, Vec<usize>) {
    let fraction = fraction.clamp(0.0, 0.9);
    let used_files: Vec<usize> = {
        let mut files: Vec<usize> = dataset.file_of_row.clone();
        files.dedup();
        files.sort_unstable();
        files.dedup();
        files
    };
    if fraction == 0.0 {
        return ((0..dataset.len()).collect(), Vec::new());
    }
    if used_files.len() >= 5 {
        let mut files = used_files;
        files.shuffle(rng);
        let n_validation = ((files.len() as f64 * fraction).round() as usize).max(1);
        let validation_files: Vec<usize> = files[..n_validation].to_vec();
        let (validation, train): (Vec<usize>, Vec<usize>) = (0..dataset.len())
            .partition(|row| validation_files.contains(&dataset.file_of_row[*row]));
        (train, validation)
    } else {
        let mut rows: Vec<usize> = (0..dataset.len()).collect();
        rows.shuffle(rng);
        let n_validation = (rows.len() as f64 * fraction).round() as usize;
        let validation = rows[..n_validation].to_vec();
        let mut train = rows[n_validation..].to_vec();
        train.sort_unstable();
        (train, validation)
    }
}

fn tensors_of(
    dataset: &LogDataset,
    rows: &[usize],
    standardisation: &Standardisation,
) -> Result<(Tensor, Tensor), DoubtError> {
    let width = dataset.schema.context_width();
    let mut points = Vec::with_capacity(rows.len() * 2);
    let mut contexts = Vec::with_capacity(rows.len() * width);
    for row in rows {
        let standard = standardisation.forward(dataset.errors[*row]);
        points.extend(standard.iter().map(|value| *value as f32));
        contexts.extend(dataset.context_of(*row).iter().map(|value| *value as f32));
    }
    Ok((
        Tensor::from_vec(points, (rows.len(), 2), &Device::Cpu)?,
        Tensor::from_vec(contexts, (rows.len(), width), &Device::Cpu)?,
    ))
}

/// Mean log density (standardised space) over a whole part, in chunks.
fn mean_log_prob(
    density: &CandleDensity,
    points: &Tensor,
    contexts: &Tensor,
) -> Result<f64, DoubtError> {
    let n = points.dim(0)?;
    if n == 0 {
        return Ok(f64::NAN);
    }
    let mut total = 0.0;
    let chunk = 4096;
    let mut start = 0;
    while start < n {
        let len = chunk.min(n - start);
        let log_prob = density.log_prob(
            &points.narrow(0, start, len)?,
            &contexts.narrow(0, start, len)?,
        )?;
        total += log_prob
            .detach()
            .sum_all()?
            .to_dtype(DType::F64)?
            .to_scalar::<f64>()?;
        start += len;
    }
    Ok(total / n as f64)
}

/// Trains a model of `config.kind` on the dataset.
pub fn train(
    dataset: &LogDataset,
    config: &TrainConfig,
    on_epoch: &mut dyn FnMut(&EpochReport),
) -> Result<TrainedModel, DoubtError> {
    if config.batch_size == 0 || config.max_epochs == 0 {
        return Err(DoubtError::Usage(
            "--batch-size and --epochs must be at least 1".to_string(),
        ));
    }
    if config.kind == ModelKind::Flow && (config.shape.n_layers == 0 || config.shape.hidden == 0) {
        return Err(DoubtError::Usage(
            "--layers and --hidden must be at least 1".to_string(),
        ));
    }
    let in_frame;
    let dataset = match config.frame {
        ErrorFrame::World => dataset,
        ErrorFrame::Heading => {
            let slot = HeadingSlot::of(&dataset.schema)?;
            let mut rotated = dataset.clone();
            for (row, error) in rotated.errors.iter_mut().enumerate() {
                *error = to_heading_frame(*error, slot.heading(dataset.context_of(row)));
            }
            in_frame = rotated;
            &in_frame
        }
    };
    let mut rng = ChaCha8Rng::seed_from_u64(config.seed);
    let (train_rows, validation_rows) = split_rows(dataset, config.validation_fraction, &mut rng);
    if train_rows.len() < 2 {
        return Err(DoubtError::Usage(format!(
            "only {} training rows: a doubt model needs more flight data",
            train_rows.len()
        )));
    }
    let train_errors: Vec<[f64; 2]> = train_rows.iter().map(|row| dataset.errors[*row]).collect();
    let standardisation = Standardisation::of(&train_errors);
    let jacobian = standardisation.log_jacobian();
    let (train_points, train_contexts) = tensors_of(dataset, &train_rows, &standardisation)?;
    let (validation_points, validation_contexts) =
        tensors_of(dataset, &validation_rows, &standardisation)?;

    let width = dataset.schema.context_width();
    let mut parameters = Parameters {
        entries: Vec::new(),
    };
    let density = CandleDensity::new(config.kind, config.shape, width, &mut rng, &mut parameters)?;
    let vars: Vec<Var> = parameters
        .entries
        .iter()
        .map(|(_, var)| var.clone())
        .collect();
    let mut optimiser = candle_nn::AdamW::new(
        vars.clone(),
        candle_nn::ParamsAdamW {
            lr: config.learning_rate,
            weight_decay: 0.0,
            ..Default::default()
        },
    )?;

    let mut summary = TrainingSummary {
        seed: config.seed,
        batch_size: config.batch_size,
        learning_rate: config.learning_rate,
        n_train: train_rows.len(),
        n_validation: validation_rows.len(),
        log_files: dataset
            .files
            .iter()
            .map(|file| file.display().to_string())
            .collect(),
        ..Default::default()
    };
    let mut best_score = f64::NEG_INFINITY;
    let mut best_values: Vec<Tensor> = vars
        .iter()
        .map(|var| var.as_tensor().copy())
        .collect::<candle_core::Result<_>>()?;
    let mut epochs_without_improvement = 0;
    let mut order: Vec<u32> = (0..train_rows.len() as u32).collect();
    for epoch in 1..=config.max_epochs {
        order.shuffle(&mut rng);
        let mut loss_sum = 0.0;
        let mut rows_seen = 0usize;
        for batch in order.chunks(config.batch_size) {
            let indices = Tensor::from_vec(batch.to_vec(), batch.len(), &Device::Cpu)?;
            let points = train_points.index_select(&indices, 0)?;
            let contexts = train_contexts.index_select(&indices, 0)?;
            let loss = density.log_prob(&points, &contexts)?.mean_all()?.neg()?;
            let loss_value = loss.to_dtype(DType::F64)?.to_scalar::<f64>()?;
            if !loss_value.is_finite() {
                return Err(DoubtError::Training(format!(
                    "the loss became {loss_value} in epoch {epoch}; try a smaller learning rate"
                )));
            }
            optimiser.backward_step(&loss)?;
            loss_sum += loss_value * batch.len() as f64;
            rows_seen += batch.len();
        }
        let train_log_likelihood = -loss_sum / rows_seen.max(1) as f64 + jacobian;
        let validation_log_likelihood = if validation_rows.is_empty() {
            mean_log_prob(&density, &train_points, &train_contexts)? + jacobian
        } else {
            mean_log_prob(&density, &validation_points, &validation_contexts)? + jacobian
        };
        let improved = validation_log_likelihood > best_score + 1e-4;
        if improved {
            best_score = validation_log_likelihood;
            best_values = vars
                .iter()
                .map(|var| var.as_tensor().copy())
                .collect::<candle_core::Result<_>>()?;
            summary.best_epoch = epoch;
            epochs_without_improvement = 0;
        } else {
            epochs_without_improvement += 1;
        }
        summary.epochs_run = epoch;
        summary.train_log_likelihood.push(train_log_likelihood);
        summary
            .validation_log_likelihood
            .push(validation_log_likelihood);
        on_epoch(&EpochReport {
            epoch,
            max_epochs: config.max_epochs,
            train_log_likelihood,
            validation_log_likelihood,
            improved,
        });
        if epochs_without_improvement >= config.patience.max(1) {
            break;
        }
    }
    for (var, best) in vars.iter().zip(&best_values) {
        var.set(best)?;
    }
    Ok(TrainedModel {
        header: ModelHeader {
            format: MODEL_FORMAT.to_string(),
            kind: config.kind,
            schema: dataset.schema.clone(),
            standardisation,
            frame: config.frame,
            training: Some(summary),
        },
        tensors: parameters.export(match config.kind {
            ModelKind::Flow => config.shape.n_layers,
            ModelKind::Gaussian => 0,
        })?,
    })
}

/// Log densities of a trained candle graph at given points, for the differential test against `flow.rs`.
#[doc(hidden)]
pub fn candle_log_prob_for_test(
    dataset: &LogDataset,
    config: &TrainConfig,
    trained: &TrainedModel,
) -> Result<Vec<f64>, DoubtError> {
    let mut rng = ChaCha8Rng::seed_from_u64(config.seed);
    let mut parameters = Parameters {
        entries: Vec::new(),
    };
    let density = CandleDensity::new(
        config.kind,
        config.shape,
        dataset.schema.context_width(),
        &mut rng,
        &mut parameters,
    )?;
    for (name, var) in &parameters.entries {
        let Some(tensor) = trained.tensors.get(name) else {
            return Err(DoubtError::Training(format!("missing tensor {name}")));
        };
        let values: Vec<f32> = tensor.values.iter().map(|value| *value as f32).collect();
        var.set(&Tensor::from_vec(
            values,
            tensor.shape.as_slice(),
            &Device::Cpu,
        )?)?;
    }
    let rows: Vec<usize> = (0..dataset.len()).collect();
    let standardisation = trained.header.standardisation;
    let (points, contexts) = tensors_of(dataset, &rows, &standardisation)?;
    let log_prob: Vec<f32> = density.log_prob(&points, &contexts)?.to_vec1()?;
    Ok(log_prob
        .into_iter()
        .map(|value| value as f64 + standardisation.log_jacobian())
        .collect())
}
