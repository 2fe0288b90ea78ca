//! Placeholder.

pub mod circuit;
pub mod knowledge;
pub mod logic;
