//! Placeholder.

pub mod logic;
