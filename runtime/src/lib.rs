//! Placeholder.

pub mod batch;
