//! coco-compiler: resolve, typecheck, ground and compile constitutions into arithmetic circuits.
//!
//! Architecture invariant: no IO and no threads. Every phase takes the previous phase's result and returns
//! its own result beside the diagnostics it found.

pub mod check;
pub mod logic;
pub mod stdlib;
