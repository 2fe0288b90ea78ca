//! Placeholder until the noisy-or benchmark lands.
fn main() {}
