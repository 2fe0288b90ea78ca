//! The planning graph over (x, y, v): every cell of a grid times every speed of a speed set, kept implicit.
//!
//! A state is a (speed layer, cell) pair with the flat index `speed_idx * n_cells + cell`. From a state
//! there are two kinds of edges: the 8 moves to the neighbouring cells within the same speed layer, and
//! the speed changes to every other layer at the same cell. A move of length `l` metres at speed `v`
//! into cell `c` with heading class `h` costs
//!
//! ```text
//! -alpha * ln P(v, h, c) + beta * l / v + energy_weight * l * v^2
//! ```
//!
//! (the compliance of the cell entered, the travel time, and an optional drag-like energy per metre); a
//! speed change costs `beta * speed_change_time`. The heading class of a move is its index in [`MOVES`]
//! (0 = east, counter-clockwise in steps of 45 degrees), so the compliance may depend on the heading:
//! [`Landscapes`] holds either one landscape per speed (every heading reads the same one) or one per
//! speed and heading class (a doubt model whose error density turns with the heading calibrates each
//! class with the density rotated to that heading). Probabilities are floored at
//! [`PROBABILITY_FLOOR`] so that a zero-probability cell costs a large finite amount, and NaN (no data)
//! counts as 0.
//!
//! A state is forbidden when its compliance is below `min_compliance` for every heading class (no way
//! of flying through the cell is compliant enough); a forbidden state has no edges in or out, so the
//! rule holds the same way for every edge entering or leaving it. All costs are non-negative and the
//! heuristic `beta * |goal - cell| / v_max` (straight-line distance at the top speed) never exceeds the
//! cost of any path to the goal, so A* with it is exact.

use crate::error::PlanError;
use coco_eval::grid::Grid;

/// The 8 moves `(dx, dy)` in cells, indexed by heading class: 0 = east, then counter-clockwise.
pub const MOVES: [(i64, i64); 8] = [
    (1, 0),
    (1, 1),
    (0, 1),
    (-1, 1),
    (-1, 0),
    (-1, -1),
    (0, -1),
    (1, -1),
];

/// The number of heading classes (one per move).
pub const N_HEADINGS: usize = MOVES.len();

/// The smallest probability a cost is computed from: `-ln(1e-12) = 27.6` per unit of alpha.
pub const PROBABILITY_FLOOR: f64 = 1e-12;

/// The heading in radians (counter-clockwise from east) of heading class `class`.
pub fn heading_of_class(class: usize) -> f64 {
    class as f64 * std::f64::consts::FRAC_PI_4
}

/// The heading class nearest to a heading in radians.
pub fn class_of_heading(heading: f64) -> usize {
    let turns = heading / std::f64::consts::FRAC_PI_4;
    (turns.round() as i64).rem_euclid(N_HEADINGS as i64) as usize
}

/// The compliance the planner reads: per speed, and optionally per heading class.
#[derive(Clone, Debug, PartialEq)]
pub struct Landscapes {
    /// `values[speed_idx * n_headings + heading]`, each one value per grid cell.
    values: Vec<Vec<f64>>,
    n_speeds: usize,
    /// 1 (the same landscape for every heading) or [`N_HEADINGS`].
    n_headings: usize,
}

impl Landscapes {
    /// One landscape per speed, read by every heading.
    pub fn per_speed(values: Vec<Vec<f64>>) -> Landscapes {
        let n_speeds = values.len();
        Landscapes {
            values,
            n_speeds,
            n_headings: 1,
        }
    }

    /// One landscape per speed and heading class: `values[speed_idx][heading_class]`.
    pub fn per_speed_and_heading(values: Vec<Vec<Vec<f64>>>) -> Result<Landscapes, PlanError> {
        let n_speeds = values.len();
        let mut flat = Vec::with_capacity(n_speeds * N_HEADINGS);
        for (speed_idx, per_heading) in values.into_iter().enumerate() {
            if per_heading.len() != N_HEADINGS {
                return Err(PlanError::Landscape(format!(
                    "speed layer {speed_idx} has {} heading landscapes, expected {N_HEADINGS}",
                    per_heading.len()
                )));
            }
            flat.extend(per_heading);
        }
        Ok(Landscapes {
            values: flat,
            n_speeds,
            n_headings: N_HEADINGS,
        })
    }

    pub fn n_speeds(&self) -> usize {
        self.n_speeds
    }

    pub fn n_headings(&self) -> usize {
        self.n_headings
    }

    /// The landscape of speed layer `speed_idx` and heading class `heading` (any class when per speed).
    pub fn layer(&self, speed_idx: usize, heading: usize) -> &[f64] {
        let heading = if self.n_headings == 1 { 0 } else { heading };
        self.values
            .get(speed_idx * self.n_headings + heading)
            .map_or(&[], Vec::as_slice)
    }

    /// `P(v, h, c)` with NaN and missing values read as 0.
    pub fn probability(&self, speed_idx: usize, heading: usize, cell: usize) -> f64 {
        let value = self
            .layer(speed_idx, heading)
            .get(cell)
            .copied()
            .unwrap_or(0.0);
        if value.is_nan() {
            0.0
        } else {
            value.clamp(0.0, 1.0)
        }
    }
}

/// The planner's weights and rules.
#[derive(Clone, Debug, PartialEq)]
pub struct PlanConfig {
    /// Weight of `-ln P` (paper: 2; 0 plans for time only).
    pub alpha: f64,
    /// Weight of the travel time in seconds (paper: 1).
    pub beta: f64,
    /// Weight of the energy term `length * v^2` (0: off).
    pub energy_weight: f64,
    /// Seconds charged (times beta) for changing speed at a cell.
    pub speed_change_time: f64,
    /// States whose compliance is below this for every heading are forbidden.
    pub min_compliance: f64,
}

impl Default for PlanConfig {
    fn default() -> PlanConfig {
        PlanConfig {
            alpha: 2.0,
            beta: 1.0,
            energy_weight: 0.0,
            speed_change_time: 0.1,
            min_compliance: 0.0,
        }
    }
}

impl PlanConfig {
    /// Refuses weights that would break A* (negative or non-finite costs).
    pub fn validate(&self) -> Result<(), PlanError> {
        let checks = [
            ("alpha", self.alpha),
            ("beta", self.beta),
            ("energy weight", self.energy_weight),
            ("speed change time", self.speed_change_time),
        ];
        for (name, value) in checks {
            if !(value.is_finite() && value >= 0.0) {
                return Err(PlanError::Config(format!(
                    "the {name} must be a finite number >= 0, got {value}"
                )));
            }
        }
        if !(0.0..=1.0).contains(&self.min_compliance) {
            return Err(PlanError::Config(format!(
                "the minimum compliance must be within 0..=1, got {}",
                self.min_compliance
            )));
        }
        Ok(())
    }
}

/// The implicit graph: the grid, the speeds, precomputed per-state costs and the forbidden mask.
#[derive(Clone, Debug)]
pub struct PlanGraph {
    pub grid: Grid,
    pub speeds: Vec<f64>,
    pub config: PlanConfig,
    pub landscapes: Landscapes,
    /// `-alpha * ln P` per (speed, heading, cell), laid out as the landscapes.
    log_costs: Vec<Vec<f64>>,
    /// Per state: forbidden (no edges in or out).
    forbidden: Vec<bool>,
    /// Metres of each move.
    move_lengths: [f64; N_HEADINGS],
    top_speed: f64,
}

impl PlanGraph {
    /// Builds the graph: checks the inputs and precomputes the compliance costs and the forbidden mask.
    pub fn new(
        grid: Grid,
        speeds: Vec<f64>,
        landscapes: Landscapes,
        config: PlanConfig,
    ) -> Result<PlanGraph, PlanError> {
        config.validate()?;
        if speeds.is_empty() {
            return Err(PlanError::Config("the speed set is empty".to_string()));
        }
        if let Some(bad) = speeds
            .iter()
            .find(|speed| !(speed.is_finite() && **speed > 0.0))
        {
            return Err(PlanError::Config(format!(
                "every speed must be a positive number of m/s, got {bad}"
            )));
        }
        if landscapes.n_speeds() != speeds.len() {
            return Err(PlanError::Landscape(format!(
                "{} speeds but {} speed landscapes",
                speeds.len(),
                landscapes.n_speeds()
            )));
        }
        let n_cells = grid.n_cells();
        if let Some(bad) = landscapes
            .values
            .iter()
            .find(|layer| layer.len() != n_cells)
        {
            return Err(PlanError::Landscape(format!(
                "a landscape has {} values for a grid of {n_cells} cells",
                bad.len()
            )));
        }
        if u32::try_from(n_cells.saturating_mul(speeds.len())).is_err() {
            return Err(PlanError::Config(format!(
                "{n_cells} cells x {} speeds is too many states to plan over",
                speeds.len()
            )));
        }
        let alpha = config.alpha;
        let log_costs: Vec<Vec<f64>> = landscapes
            .values
            .iter()
            .map(|layer| {
                layer
                    .iter()
                    .map(|&p| {
                        let p = if p.is_nan() { 0.0 } else { p.clamp(0.0, 1.0) };
                        // alpha = 0 must give exactly 0, not 0 * ln(floor) rounding noise.
                        if alpha == 0.0 {
                            0.0
                        } else {
                            -alpha * p.max(PROBABILITY_FLOOR).ln()
                        }
                    })
                    .collect()
            })
            .collect();
        let mut forbidden = vec![false; n_cells * speeds.len()];
        if config.min_compliance > 0.0 {
            for (speed_idx, layer) in forbidden.chunks_mut(n_cells).enumerate() {
                for (cell, slot) in layer.iter_mut().enumerate() {
                    let best = (0..landscapes.n_headings())
                        .map(|heading| landscapes.probability(speed_idx, heading, cell))
                        .fold(0.0, f64::max);
                    *slot = best < config.min_compliance;
                }
            }
        }
        let (width, height) = (grid.cell_width(), grid.cell_height());
        let move_lengths = MOVES.map(|(dx, dy)| (dx as f64 * width).hypot(dy as f64 * height));
        let top_speed = speeds.iter().copied().fold(0.0, f64::max);
        Ok(PlanGraph {
            grid,
            speeds,
            config,
            landscapes,
            log_costs,
            forbidden,
            move_lengths,
            top_speed,
        })
    }

    pub fn n_cells(&self) -> usize {
        self.grid.n_cells()
    }

    pub fn n_states(&self) -> usize {
        self.n_cells() * self.speeds.len()
    }

    pub fn state(&self, speed_idx: usize, cell: usize) -> usize {
        speed_idx * self.n_cells() + cell
    }

    /// `(speed_idx, cell)` of a state.
    pub fn split(&self, state: usize) -> (usize, usize) {
        let n_cells = self.n_cells().max(1);
        (state / n_cells, state % n_cells)
    }

    pub fn is_forbidden(&self, state: usize) -> bool {
        self.forbidden.get(state).copied().unwrap_or(true)
    }

    /// True when the cell is forbidden at every speed.
    pub fn cell_forbidden_at_every_speed(&self, cell: usize) -> bool {
        (0..self.speeds.len()).all(|speed_idx| self.is_forbidden(self.state(speed_idx, cell)))
    }

    pub fn top_speed(&self) -> f64 {
        self.top_speed
    }

    /// The metres of a move of heading class `heading`.
    pub fn move_length(&self, heading: usize) -> f64 {
        self.move_lengths.get(heading).copied().unwrap_or(0.0)
    }

    /// The cost of entering `cell` at speed layer `speed_idx` with a move of heading class `heading`.
    pub fn move_cost(&self, speed_idx: usize, heading: usize, cell: usize) -> f64 {
        let n_headings = self.landscapes.n_headings();
        let layer = speed_idx * n_headings + if n_headings == 1 { 0 } else { heading };
        let log_cost = self
            .log_costs
            .get(layer)
            .and_then(|costs| costs.get(cell))
            .copied()
            .unwrap_or(f64::INFINITY);
        let speed = self.speeds.get(speed_idx).copied().unwrap_or(1.0);
        let length = self.move_length(heading);
        log_cost
            + self.config.beta * length / speed
            + self.config.energy_weight * length * speed * speed
    }

    /// The cost of a speed change at a cell.
    pub fn speed_change_cost(&self) -> f64 {
        self.config.beta * self.config.speed_change_time
    }

    /// The admissible lower bound on the cost from `cell` to `goal_cell`.
    pub fn heuristic(&self, cell: usize, goal_cell: usize) -> f64 {
        let [x, y] = self.grid.centre(cell);
        let [gx, gy] = self.grid.centre(goal_cell);
        self.config.beta * (gx - x).hypot(gy - y) / self.top_speed
    }

    /// Calls `visit(to_state, cost, heading_class)` for every edge out of `state` (heading `None` for a
    /// speed change); nothing for a forbidden state, and no edge into a forbidden state.
    #[inline]
    pub fn for_each_edge(&self, state: usize, mut visit: impl FnMut(usize, f64, Option<usize>)) {
        if self.is_forbidden(state) {
            return;
        }
        let (speed_idx, cell) = self.split(state);
        let (ix, iy) = self.grid.column_row(cell);
        let (n_x, n_y) = (self.grid.n_x as i64, self.grid.n_y as i64);
        let base = speed_idx * self.n_cells();
        for (heading, (dx, dy)) in MOVES.iter().enumerate() {
            let (jx, jy) = (ix as i64 + dx, iy as i64 + dy);
            if jx < 0 || jy < 0 || jx >= n_x || jy >= n_y {
                continue;
            }
            let to_cell = (jy * n_x + jx) as usize;
            let to_state = base + to_cell;
            if self.is_forbidden(to_state) {
                continue;
            }
            visit(
                to_state,
                self.move_cost(speed_idx, heading, to_cell),
                Some(heading),
            );
        }
        for other in 0..self.speeds.len() {
            if other == speed_idx {
                continue;
            }
            let to_state = self.state(other, cell);
            if !self.is_forbidden(to_state) {
                visit(to_state, self.speed_change_cost(), None);
            }
        }
    }
}
