//! coco-plan: constitutional control. A* over (x, y, v) through compliance landscapes (`graph`,
//! `astar`, with `explicit_graph` as the petgraph reference), paths and their files (`path`, `picture`),
//! online validation of tracks (`validate`), the landscapes a constitution gives per speed
//! (`landscapes`), and the paper's flight experiment (`flight_log`, `calibrate`, `simulate`,
//! `experiment`).
//!
//! Architecture invariant: planning, validation and the experiment are deterministic for a given input
//! and seed; no HashMap order reaches output.

pub mod astar;
pub mod calibrate;
pub mod error;
pub mod experiment;
pub mod explicit_graph;
pub mod flight_log;
pub mod graph;
pub mod landscapes;
pub mod learned;
pub mod output;
pub mod path;
pub mod picture;
pub mod repair;
pub mod simulate;
pub mod tracking;
pub mod validate;

pub use error::PlanError;
