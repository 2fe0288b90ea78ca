//! coco-runtime: batch evaluation of compiled circuits, StaR Maps, doubt models and the planner, and the
//! pieces the `coco` binary (src/bin/coco) is built from: the front-end pipeline and diagnostic rendering.
//!
//! Architecture invariant: the runtime uses only the compiler's public types (`Program`, `CompiledProgram`,
//! `Circuit`, `Tape`); evaluation is deterministic for a given seed.

pub mod atomic;
pub mod batch;
pub mod grid;
pub mod landscape;
pub mod landscape_output;
pub mod lsp;
pub mod map;
pub mod query;
pub mod render;
pub mod repl;
pub mod starmap;
