//! Placeholder until the batch benchmark lands.
fn main() {}
