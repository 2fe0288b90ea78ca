//! The one error type of the planner, the validator and the experiment: each variant names the reason in
//! words a user can act on (which point, which file and row, which setting), and the CLI maps the kinds
//! to exit codes (`is_input_problem`).

use std::fmt;

/// Which end of a planning request a problem is about.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Endpoint {
    Start,
    Goal,
}

impl fmt::Display for Endpoint {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Endpoint::Start => "start",
            Endpoint::Goal => "goal",
        })
    }
}

#[derive(Clone, Debug, PartialEq)]
pub enum PlanError {
    /// The start or goal lies outside the grid's rectangle.
    OutsideGrid {
        endpoint: Endpoint,
        point: [f64; 2],
        bbox: [f64; 4],
    },
    /// The start or goal cell is forbidden at every speed (its compliance is below the minimum).
    Forbidden {
        endpoint: Endpoint,
        point: [f64; 2],
        best_compliance: f64,
        min_compliance: f64,
    },
    /// No sequence of allowed moves joins start and goal.
    NoPath { start: [f64; 2], goal: [f64; 2] },
    /// A weight, a speed or another setting is out of range.
    Config(String),
    /// The landscapes do not fit the grid or the speeds.
    Landscape(String),
    /// A data file (track, flight log, experiment config) is malformed: the message names file and row.
    Input(String),
    /// Reading or writing a file failed.
    Io(String),
}

impl PlanError {
    /// True for problems with the user's input or request (exit 1); false for IO problems (exit 2).
    pub fn is_input_problem(&self) -> bool {
        !matches!(self, PlanError::Io(_))
    }
}

impl fmt::Display for PlanError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            PlanError::OutsideGrid {
                endpoint,
                point,
                bbox,
            } => write!(
                f,
                "the {endpoint} ({}, {}) lies outside the grid x {}..{}, y {}..{}",
                point[0], point[1], bbox[0], bbox[2], bbox[1], bbox[3]
            ),
            PlanError::Forbidden {
                endpoint,
                point,
                best_compliance,
                min_compliance,
            } => write!(
                f,
                "the {endpoint} ({}, {}) is in a forbidden cell: its compliance {best_compliance:.4} is below the minimum {min_compliance}",
                point[0], point[1]
            ),
            PlanError::NoPath { start, goal } => write!(
                f,
                "no path from ({}, {}) to ({}, {}) avoids the forbidden cells",
                start[0], start[1], goal[0], goal[1]
            ),
            PlanError::Config(message)
            | PlanError::Landscape(message)
            | PlanError::Input(message)
            | PlanError::Io(message) => f.write_str(message),
        }
    }
}

impl std::error::Error for PlanError {}
