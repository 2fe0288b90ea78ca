//! coco-doubt: how much the agent should doubt itself, learned from its own flight logs.
//!
//! The pipeline of the paper's "Learning Doubt" and "Doubt Calibrated Compliance" steps: the program's
//! `doubt_feature` declarations give a schema (`schema.rs`); flight logs become (error, context) rows
//! (`logs.rs`); a conditional density δ(e | θ) of the position error is fitted by maximum likelihood
//! (`train.rs`): the paper's masked autoregressive flow (`flow.rs`) or a conditional Gaussian baseline
//! (`gaussian.rs`), both behind one trait and one file format (`model.rs`); a compliance landscape is then
//! smeared by that density, deterministically by FFT convolution or by Monte Carlo (`calibrate.rs`).
//! `simulate.rs` writes synthetic logs for tests and examples; `commands.rs` holds the `coco doubt`
//! subcommands as library functions so the CLI only parses flags.

pub mod calibrate;
pub mod commands;
pub mod error;
pub mod flow;
pub mod frame;
pub mod gaussian;
pub mod logs;
pub mod model;
pub mod plot;
pub mod schema;
pub mod simulate;
pub mod train;

pub use error::DoubtError;
pub use model::{load_model, DoubtModel, ModelKind};
pub use schema::{DoubtSchema, OutOfDomain, Theta};
