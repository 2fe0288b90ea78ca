//! coco-eval: evaluation of compiled constitutions. Maps and their loaders, StaR Maps, the batch circuit
//! evaluator, landscapes (`coco eval` as a library), point queries (`coco query`), the landscape writers,
//! the one atomic file writer, and diagnostic rendering (text and JSON), which every front end shares.
//!
//! It builds without the language server, the terminal and the doubt model; the CLI (`runtime/cli`), the
//! language server (`runtime/lsp`) and the doubt model and planner crates build on it.
//!
//! Architecture invariant: evaluation uses only the compiler's surface (the driver, `CompiledProgram`,
//! `Circuit`, `Tape`, the typed map relations); evaluation is deterministic for a given seed.

pub mod atomic;
pub mod batch;
pub mod explain;
pub mod grid;
pub mod landscape;
pub mod landscape_output;
pub mod load;
pub mod map;
pub mod point;
pub mod query;
pub mod render;
pub mod starmap;
