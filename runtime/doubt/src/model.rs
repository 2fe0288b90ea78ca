//! The doubt model interface and the model file.
//!
//! A doubt model is a conditional density δ(e | θ) of the agent's 2-D position error e given the context
//! vector of a theta (see `schema.rs`). The trait gives its schema, log densities and samples; the CoCo
//! runtime only ever talks to this trait, so a model trained elsewhere is a plugin: it only has to arrive in
//! a file this module can read.
//!
//! The file is safetensors: the tensors of the model (f32, f64 or i64) and, in the header's
//! `__metadata__` map, the key `coco_doubt` holding a JSON [`ModelHeader`]: the format tag, the model kind
//! (`flow` or `gaussian`), the schema it was trained on, the standardisation of the errors, the frame the
//! errors were modelled in (world or heading axes, `frame.rs`), and a summary
//! of the training run. [`load_model`] dispatches on the kind. The tensor names of the flow are those of an
//! nflows state dict (see `flow.rs`), so a Python-trained nflows model exported with
//! `safetensors.torch.save_file(state_dict, path, metadata={"coco_doubt": header_json})` loads unchanged.

use crate::error::{write_atomically, DoubtError};
use crate::frame::{ErrorFrame, HeadingFramed};
use crate::schema::DoubtSchema;
use rand::Rng;
use serde::{Deserialize, Serialize};
use std::collections::{BTreeMap, HashMap};
use std::path::Path;

/// The format tag of the header; bumped when the header or the tensor layout changes.
pub const MODEL_FORMAT: &str = "coco-doubt 1";
/// The `__metadata__` key holding the JSON header.
pub const METADATA_KEY: &str = "coco_doubt";

/// A conditional density of the 2-D position error.
pub trait DoubtModel: Send + Sync {
    /// The doubt features the model was trained on.
    fn schema(&self) -> &DoubtSchema;

    /// `log δ(e | context)` for each error, all with the same context (`schema().context_width()` long).
    fn log_prob(&self, errors: &[[f64; 2]], context: &[f64]) -> Vec<f64>;

    /// `log δ(e_i | context_i)` with one context per error (row-major `contexts`).
    fn log_prob_each(&self, errors: &[[f64; 2]], contexts: &[f64]) -> Vec<f64>;

    /// `n` independent draws from δ(· | context).
    fn sample(&self, n: usize, context: &[f64], rng: &mut dyn Rng) -> Vec<[f64; 2]>;
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ModelKind {
    Flow,
    Gaussian,
}

impl ModelKind {
    pub fn parse(text: &str) -> Result<ModelKind, DoubtError> {
        match text {
            "flow" => Ok(ModelKind::Flow),
            "gaussian" => Ok(ModelKind::Gaussian),
            other => Err(DoubtError::Usage(format!(
                "--model: unknown model `{other}` (expected flow or gaussian)"
            ))),
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            ModelKind::Flow => "flow",
            ModelKind::Gaussian => "gaussian",
        }
    }
}

/// Errors are modelled as `(e - mean) / std` per axis; the log density is corrected by `-Σ log std`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Standardisation {
    pub mean: [f64; 2],
    pub std: [f64; 2],
}

impl Standardisation {
    pub const IDENTITY: Standardisation = Standardisation {
        mean: [0.0, 0.0],
        std: [1.0, 1.0],
    };

    /// Mean and standard deviation per axis. (A robust median/MAD version was tried on the testbed
    /// flights: held-out log-likelihood 3.59 against 3.83 per row, so the plain moments stay.)
    pub fn of(errors: &[[f64; 2]]) -> Standardisation {
        let n = errors.len().max(1) as f64;
        let mut mean = [0.0; 2];
        for error in errors {
            mean[0] += error[0] / n;
            mean[1] += error[1] / n;
        }
        let mut variance = [0.0; 2];
        for error in errors {
            variance[0] += (error[0] - mean[0]).powi(2) / n;
            variance[1] += (error[1] - mean[1]).powi(2) / n;
        }
        let std = [variance[0].sqrt().max(1e-6), variance[1].sqrt().max(1e-6)];
        Standardisation { mean, std }
    }

    pub fn forward(&self, error: [f64; 2]) -> [f64; 2] {
        [
            (error[0] - self.mean[0]) / self.std[0],
            (error[1] - self.mean[1]) / self.std[1],
        ]
    }

    pub fn inverse(&self, standard: [f64; 2]) -> [f64; 2] {
        [
            standard[0] * self.std[0] + self.mean[0],
            standard[1] * self.std[1] + self.mean[1],
        ]
    }

    /// `log |d standard / d error|`, added to the standardised log density.
    pub fn log_jacobian(&self) -> f64 {
        -(self.std[0].ln() + self.std[1].ln())
    }
}

/// What a training run did, for the file header and `coco doubt show`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct TrainingSummary {
    pub seed: u64,
    pub epochs_run: usize,
    pub best_epoch: usize,
    pub batch_size: usize,
    pub learning_rate: f64,
    pub n_train: usize,
    pub n_validation: usize,
    /// Mean log-likelihood per row (nats, in metres) after each epoch.
    pub train_log_likelihood: Vec<f64>,
    pub validation_log_likelihood: Vec<f64>,
    pub log_files: Vec<String>,
}

/// The JSON header stored under `__metadata__["coco_doubt"]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ModelHeader {
    pub format: String,
    pub kind: ModelKind,
    pub schema: DoubtSchema,
    pub standardisation: Standardisation,
    /// The axes the errors were modelled in (files without it: world axes).
    #[serde(default)]
    pub frame: ErrorFrame,
    #[serde(default)]
    pub training: Option<TrainingSummary>,
}

/// A tensor read from or written to a model file, always as f64 in memory.
#[derive(Clone, Debug, PartialEq)]
pub struct NamedTensor {
    pub shape: Vec<usize>,
    pub values: Vec<f64>,
}

/// Tensors by name, sorted (the file order is deterministic).
pub type TensorMap = BTreeMap<String, NamedTensor>;

struct F32View {
    shape: Vec<usize>,
    bytes: Vec<u8>,
}

impl safetensors::View for F32View {
    fn dtype(&self) -> safetensors::Dtype {
        safetensors::Dtype::F32
    }
    fn shape(&self) -> &[usize] {
        &self.shape
    }
    fn data(&self) -> std::borrow::Cow<'_, [u8]> {
        std::borrow::Cow::Borrowed(&self.bytes)
    }
    fn data_len(&self) -> usize {
        self.bytes.len()
    }
}

/// Writes tensors (as f32) and the header to `path`, atomically.
pub fn write_model_file(
    path: &Path,
    header: &ModelHeader,
    tensors: &TensorMap,
) -> Result<(), DoubtError> {
    let header_json = serde_json::to_string(header)
        .map_err(|error| DoubtError::model(path, format!("cannot encode the header: {error}")))?;
    let metadata = HashMap::from([(METADATA_KEY.to_string(), header_json)]);
    let views: Vec<(String, F32View)> = tensors
        .iter()
        .map(|(name, tensor)| {
            let bytes = tensor
                .values
                .iter()
                .flat_map(|value| (*value as f32).to_le_bytes())
                .collect();
            (
                name.clone(),
                F32View {
                    shape: tensor.shape.clone(),
                    bytes,
                },
            )
        })
        .collect();
    let bytes = safetensors::serialize(views, Some(metadata))
        .map_err(|error| DoubtError::model(path, format!("cannot encode the tensors: {error}")))?;
    write_atomically(path, &bytes)
}

/// Reads a model file: its header and every tensor as f64.
pub fn read_model_file(path: &Path) -> Result<(ModelHeader, TensorMap), DoubtError> {
    let bytes = std::fs::read(path).map_err(|source| DoubtError::io(path, source))?;
    let (_, metadata) = safetensors::SafeTensors::read_metadata(&bytes)
        .map_err(|error| DoubtError::model(path, format!("not a safetensors file: {error}")))?;
    let Some(header_json) = metadata
        .metadata()
        .as_ref()
        .and_then(|map| map.get(METADATA_KEY))
    else {
        return Err(DoubtError::model(
            path,
            format!("the safetensors header has no `{METADATA_KEY}` entry in __metadata__, so it is not a doubt model (see docs/notes/doubt.md for the header)"),
        ));
    };
    let header: ModelHeader = serde_json::from_str(header_json).map_err(|error| {
        DoubtError::model(path, format!("bad `{METADATA_KEY}` header: {error}"))
    })?;
    if header.format != MODEL_FORMAT {
        return Err(DoubtError::model(
            path,
            format!("model format `{}` is not `{MODEL_FORMAT}`", header.format),
        ));
    }
    let safe = safetensors::SafeTensors::deserialize(&bytes)
        .map_err(|error| DoubtError::model(path, format!("not a safetensors file: {error}")))?;
    let mut tensors = TensorMap::new();
    for (name, view) in safe.tensors() {
        let data = view.data();
        let values: Vec<f64> = match view.dtype() {
            safetensors::Dtype::F32 => data
                .chunks_exact(4)
                .map(|chunk| f32::from_le_bytes([chunk[0], chunk[1], chunk[2], chunk[3]]) as f64)
                .collect(),
            safetensors::Dtype::F64 => data
                .chunks_exact(8)
                .map(|chunk| {
                    let mut eight = [0u8; 8];
                    eight.copy_from_slice(chunk);
                    f64::from_le_bytes(eight)
                })
                .collect(),
            safetensors::Dtype::I64 => data
                .chunks_exact(8)
                .map(|chunk| {
                    let mut eight = [0u8; 8];
                    eight.copy_from_slice(chunk);
                    i64::from_le_bytes(eight) as f64
                })
                .collect(),
            safetensors::Dtype::U8 | safetensors::Dtype::BOOL => {
                data.iter().map(|byte| *byte as f64).collect()
            }
            other => {
                return Err(DoubtError::model(
                    path,
                    format!("tensor `{name}` has dtype {other:?}; expected f32, f64 or i64"),
                ))
            }
        };
        tensors.insert(
            name,
            NamedTensor {
                shape: view.shape().to_vec(),
                values,
            },
        );
    }
    Ok((header, tensors))
}

/// Takes a tensor of a given shape from a map; the error names the file and the tensor.
pub fn take_tensor(
    path: &Path,
    tensors: &TensorMap,
    name: &str,
    shape: &[usize],
) -> Result<Vec<f64>, DoubtError> {
    let Some(tensor) = tensors.get(name) else {
        return Err(DoubtError::model(path, format!("missing tensor `{name}`")));
    };
    if tensor.shape != shape {
        return Err(DoubtError::model(
            path,
            format!(
                "tensor `{name}` has shape {:?}, expected {shape:?}",
                tensor.shape
            ),
        ));
    }
    if tensor.values.iter().any(|value| !value.is_finite()) {
        return Err(DoubtError::model(
            path,
            format!("tensor `{name}` holds a non-finite value"),
        ));
    }
    Ok(tensor.values.clone())
}

/// Loads a model file of either kind.
pub fn load_model(path: &Path) -> Result<Box<dyn DoubtModel>, DoubtError> {
    let (header, tensors) = read_model_file(path)?;
    model_from_parts(path, &header, &tensors)
}

/// The model of a header and its tensors (`path` names it in errors): the kind's density, answering in
/// world axes whatever frame it was trained in.
pub fn model_from_parts(
    path: &Path,
    header: &ModelHeader,
    tensors: &TensorMap,
) -> Result<Box<dyn DoubtModel>, DoubtError> {
    let model: Box<dyn DoubtModel> = match header.kind {
        ModelKind::Flow => Box::new(crate::flow::ConditionalFlow::from_tensors(
            path, header, tensors,
        )?),
        ModelKind::Gaussian => Box::new(crate::gaussian::ConditionalGaussian::from_tensors(
            path, header, tensors,
        )?),
    };
    Ok(match header.frame {
        ErrorFrame::World => model,
        ErrorFrame::Heading => Box::new(
            HeadingFramed::new(model)
                .map_err(|error| DoubtError::model(path, error.to_string()))?,
        ),
    })
}

/// Checks a context's length against the schema (a caller's bug otherwise; the models answer NaN).
pub fn context_fits(schema: &DoubtSchema, context: &[f64]) -> bool {
    context.len() == schema.context_width()
}
