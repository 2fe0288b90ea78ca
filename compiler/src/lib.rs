//! coco-compiler: resolve, typecheck, ground, and compile constitutions into arithmetic circuits.
//!
//! Architecture invariant: no IO and no threads. Every function here is a pure transformation of the
//! previous phase's output (AST -> checked program -> ground program -> formulas -> circuit); problems are
//! returned as `Diagnostic`s with spans into the source.

pub mod check;
pub mod circuit;
pub mod driver;
pub mod ground;
pub mod inference;
pub mod knowledge;
pub mod logic;
pub mod stdlib;

pub use driver::{analyse, compile, flag_sources, Analysis, Checked, Flags, FrontConfig};
