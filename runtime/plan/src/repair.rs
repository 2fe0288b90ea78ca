//! Plans that stay compliant where the drone really flies: re-planning around the corners its tracking
//! cuts.
//!
//! The calibrated landscapes answer "how compliant is the drone when its set point is at x and it
//! moves with heading h", with the density of the tracking error around its mean lag. What a cell and
//! its heading cannot know is the corner the lag cuts where the path turns: a drone trailing its set
//! point by 0.47 m at 1 m/s flies the chord inside every bend. So after each plan the nominal track is
//! simulated (`simulate::nominal_track`: the first-order tracking dynamics with the time constant of
//! each speed, no recorded noise) and read on the same landscapes (the commanded speed's layer of the
//! heading class the drone moves in, at the cell under it). A sample counts as a drop when its
//! compliance is below the check's threshold times the compliance of the nearest point of the
//! set-point path: what the tracking loses against the plan (the plan's own risk is the planner's
//! cost, and the start, say, may be less compliant than the threshold wherever the path goes). Every
//! run of drops is taken at its worst point q, where the drone flies `d` metres off its set-point path
//! (inside the bend) over ground of compliance `c`: the set-point cells of that speed within a lag of q
//! that lie within `d` plus one cell diagonal of ground as non-compliant as `c` get their compliance
//! multiplied by `REPAIR_PENALTY`, so the next path keeps that much further from it at the bend, turns
//! earlier, goes elsewhere or, in the dynamic mode, slower. Penalising rather than forbidding keeps a
//! narrow passage open as a last resort: a round that closes every way is taken back and its drops are
//! applied one by one, worst first, and a drop that would close every way is accepted as it is. The
//! planner then runs again, up to `max_rounds` times. Every plan is an ordinary A* on the real graph.
//! The loop ends when the nominal track keeps the threshold (Clear), when nothing is left to penalise
//! (Stuck; the plan whose track came closest stands), or after the last round (OutOfRounds).

use crate::astar::{astar, Plan};
use crate::error::PlanError;
use crate::graph::{class_of_heading, Landscapes, PlanConfig, PlanGraph, N_HEADINGS};
use crate::path::{Path, Waypoint};
use crate::simulate::{nominal_track, TrackSample};
use crate::tracking::TrackingDynamics;
use coco_eval::grid::Grid;

/// How the loop ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RepairOutcome {
    /// The nominal track stays at or above the minimum compliance.
    Clear,
    /// The track still drops below it and nothing near the drops can be penalised without closing
    /// every way.
    Stuck,
    /// The last round's track still drops below it.
    OutOfRounds,
}

#[derive(Clone, Debug, PartialEq)]
pub struct RepairReport {
    /// Plans made (1: the first plan was already clear).
    pub rounds: usize,
    /// States penalised on the way (a state penalised twice counts twice).
    pub penalised_states: usize,
    pub outcome: RepairOutcome,
}

/// The plan, its graph and the loop's report.
pub struct RepairedPlan {
    pub graph: PlanGraph,
    pub plan: Plan,
    pub report: RepairReport,
}

/// The settings of the loop.
pub struct TrackingCheck<'a> {
    /// The tracking dynamics at a commanded speed (e.g. first-order with the doubt model's mean lag).
    pub dynamics_of: &'a dyn Fn(f64) -> Option<TrackingDynamics>,
    pub time_step: f64,
    pub max_rounds: usize,
    /// The share of its set-point path's compliance the nominal track must keep, in (0, 1] (0.999:
    /// the drone may lose 0.1 % of the plan's compliance where it cuts a corner).
    pub threshold: f64,
}

/// The compliance at `position` for speed layer `speed_idx` and the heading class of the drone's
/// motion (None off the grid).
fn compliance_at(
    grid: &Grid,
    layers: &[Vec<Vec<f64>>],
    speed_idx: usize,
    position: [f64; 2],
    heading: f64,
) -> Option<f64> {
    let cell = grid.cell_of(position)?;
    let layer = layers.get(speed_idx)?.get(class_of_heading(heading))?;
    layer.get(cell).copied()
}

/// A place where the nominal track drops below the threshold: the worst sample of one run of
/// consecutive samples below it.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Drop {
    sample: TrackSample,
    speed_idx: usize,
    heading_class: usize,
    compliance: f64,
    /// The distance from the drone to the nearest waypoint of its path.
    off_path: f64,
}

/// The nearest waypoint of `path` to `position`, its distance and its compliance on `layers` at its
/// own speed and heading.
fn nearest_waypoint(
    grid: &Grid,
    speeds: &[f64],
    layers: &[Vec<Vec<f64>>],
    path: &[Waypoint],
    position: [f64; 2],
) -> Option<(f64, f64)> {
    let waypoint = path.iter().min_by(|a, b| {
        let distance = |w: &Waypoint| (w.x - position[0]).hypot(w.y - position[1]);
        distance(a).total_cmp(&distance(b))
    })?;
    let speed_idx = speeds
        .iter()
        .position(|speed| (speed - waypoint.speed).abs() < 1e-9)?;
    let compliance = compliance_at(
        grid,
        layers,
        speed_idx,
        [waypoint.x, waypoint.y],
        waypoint.heading,
    )?;
    let distance = (waypoint.x - position[0]).hypot(waypoint.y - position[1]);
    Some((distance, compliance))
}

/// Every run of consecutive track samples whose compliance, read at the heading of the drone's motion,
/// is below `threshold` times the compliance of the nearest point of the set-point path (what the
/// tracking loses against the plan; the plan's own risk is the planner's cost), each as its worst
/// sample, and the lowest ratio of the two along the track.
fn drops(
    grid: &Grid,
    speeds: &[f64],
    layers: &[Vec<Vec<f64>>],
    path: &[Waypoint],
    track: &[TrackSample],
    threshold: f64,
    protected: &[Option<usize>],
) -> (Vec<Drop>, f64) {
    let mut found: Vec<Drop> = Vec::new();
    let mut lowest = f64::INFINITY;
    let mut in_run = false;
    for pair in track.windows(2) {
        let (from, sample) = (pair[0], pair[1]);
        let motion = [
            sample.position[0] - from.position[0],
            sample.position[1] - from.position[1],
        ];
        let below = (motion[0].hypot(motion[1]) >= 1e-9)
            .then(|| {
                let speed_idx = speeds
                    .iter()
                    .position(|speed| (speed - sample.speed).abs() < 1e-9)?;
                let heading = motion[1].atan2(motion[0]);
                // The start and goal cells are where the flight must be, whatever their compliance.
                if protected.contains(&grid.cell_of(sample.position)) {
                    return None;
                }
                let compliance = compliance_at(grid, layers, speed_idx, sample.position, heading)?;
                let (off_path, on_path) =
                    nearest_waypoint(grid, speeds, layers, path, sample.position)?;
                if on_path > 0.0 {
                    lowest = lowest.min(compliance / on_path);
                }
                (compliance < threshold * on_path).then_some(Drop {
                    sample,
                    speed_idx,
                    heading_class: class_of_heading(heading),
                    compliance,
                    off_path,
                })
            })
            .flatten();
        match (below, in_run) {
            (Some(drop), true) => {
                if let Some(worst) = found.last_mut() {
                    if drop.compliance < worst.compliance {
                        *worst = drop;
                    }
                }
            }
            (Some(drop), false) => {
                found.push(drop);
                in_run = true;
            }
            (None, _) => in_run = false,
        }
    }
    (found, lowest)
}

/// Calls `visit(cell, distance)` for every cell whose centre lies within `radius` of `point`.
fn for_cells_within(grid: &Grid, point: [f64; 2], radius: f64, mut visit: impl FnMut(usize, f64)) {
    let [x_min, y_min, _, _] = grid.bbox();
    let (width, height) = (grid.cell_width(), grid.cell_height());
    let column_range = |centre: f64, min: f64, size: f64, n: usize| {
        let low = ((centre - radius - min) / size).floor().max(0.0) as usize;
        let high = (((centre + radius - min) / size).ceil().max(0.0) as usize).min(n);
        low..high
    };
    for iy in column_range(point[1], y_min, height, grid.n_y) {
        for ix in column_range(point[0], x_min, width, grid.n_x) {
            let cell = iy * grid.n_x + ix;
            let centre = grid.centre(cell);
            let distance = (centre[0] - point[0]).hypot(centre[1] - point[1]);
            if distance <= radius {
                visit(cell, distance);
            }
        }
    }
}

/// The share of the plan's compliance the nominal track keeps by default: 0.999, so a cut corner may
/// cost the drone 0.1 % of the compliance of its set-point path. On the real testbed at 1 m/s, 0.99
/// still let 5 of 15 simulated flights crash, 0.999 none (docs/notes/planner.md).
pub const DEFAULT_TRACK_COMPLIANCE: f64 = 0.999;

/// The factor a repair round multiplies the compliance of a set-point cell by (its cost rises by
/// `-alpha ln` of it per move into the cell).
const REPAIR_PENALTY: f64 = 0.7;

/// The plan over `layers`, with its graph.
fn plan_over(
    grid: &Grid,
    speeds: &[f64],
    layers: &[Vec<Vec<f64>>],
    config: &PlanConfig,
    start: [f64; 2],
    goal: [f64; 2],
) -> Result<(PlanGraph, Plan), PlanError> {
    let graph = PlanGraph::new(
        grid.clone(),
        speeds.to_vec(),
        Landscapes::per_speed_and_heading(layers.to_vec())?,
        config.clone(),
    )?;
    let plan = astar(&graph, start, goal)?;
    Ok((graph, plan))
}

/// What the loop needs to penalise states around a drop.
struct Surroundings<'a> {
    grid: &'a Grid,
    /// The landscapes as calibrated.
    original: &'a [Vec<Vec<f64>>],
    protected: [Option<usize>; 2],
    check: &'a TrackingCheck<'a>,
}

impl Surroundings<'_> {
    /// Penalises, for the drop's speed, the set-point cells within a lag of the drop that lie within
    /// `off_path` plus a cell diagonal of ground as non-compliant as where the drone went (see the
    /// module comment); returns how many states it penalised.
    fn penalise_around(&self, drop: &Drop, layers: &mut [Vec<Vec<f64>>]) -> usize {
        let grid = self.grid;
        let position = drop.sample.position;
        let speed = drop.sample.speed;
        let diagonal = grid.cell_width().hypot(grid.cell_height());
        let lag =
            (self.check.dynamics_of)(speed).map_or(0.0, |dynamics| dynamics.steady_lag(speed));
        let limit = lag.max(diagonal);
        let calibrated = &self.original[drop.speed_idx][drop.heading_class];
        let margin = drop.off_path.min(limit) + diagonal;
        let reach = lag + margin;
        let mut as_bad = Vec::new();
        for_cells_within(grid, position, reach + margin, |cell, _| {
            if calibrated[cell] <= drop.compliance {
                as_bad.push(grid.centre(cell));
            }
        });
        let per_heading = &mut layers[drop.speed_idx];
        let mut closed = 0;
        for_cells_within(grid, position, reach, |cell, _| {
            if self.protected.contains(&Some(cell)) || per_heading.iter().all(|l| l[cell] <= 0.0) {
                return;
            }
            let [x, y] = grid.centre(cell);
            if as_bad
                .iter()
                .any(|bad| (bad[0] - x).hypot(bad[1] - y) <= margin)
            {
                for layer in per_heading.iter_mut().take(N_HEADINGS) {
                    layer[cell] *= REPAIR_PENALTY;
                }
                closed += 1;
            }
        });
        closed
    }
}

/// The loop's answer: a plan (with its graph and lowest track ratio) and how the loop ended.
fn settle(
    (graph, plan, _): (PlanGraph, Plan, f64),
    rounds: usize,
    penalised_states: usize,
    outcome: RepairOutcome,
) -> RepairedPlan {
    RepairedPlan {
        graph,
        plan,
        report: RepairReport {
            rounds,
            penalised_states,
            outcome,
        },
    }
}

/// Plans from `start` to `goal` over per-speed, per-heading `layers` and re-plans until the nominal
/// track is compliant (see the module comment). When penalising around every drop of a round closes
/// every way, the drops are taken one by one, worst first, and a drop whose states would close every
/// way is accepted as it is (the track is not cleared there, and the loop ends Stuck or OutOfRounds).
pub fn plan_clear_of_cut_corners(
    grid: &Grid,
    speeds: &[f64],
    mut layers: Vec<Vec<Vec<f64>>>,
    config: &PlanConfig,
    start: [f64; 2],
    goal: [f64; 2],
    check: &TrackingCheck,
) -> Result<RepairedPlan, PlanError> {
    // The drops are read, and the margins measured, on the landscapes as calibrated: the states the
    // loop penalises are costly for the set point, not for the drone.
    let original = layers.clone();
    let surroundings = Surroundings {
        grid,
        original: &original,
        protected: [grid.cell_of(start), grid.cell_of(goal)],
        check,
    };
    let diagonal = grid.cell_width().hypot(grid.cell_height());
    let mut accepted: Vec<[f64; 2]> = Vec::new();
    let mut penalised_states = 0;
    let mut current = plan_over(grid, speeds, &layers, config, start, goal)?;
    // The plan whose nominal track came closest to the threshold: the answer when none reaches it.
    let mut best: Option<(PlanGraph, Plan, f64)> = None;
    let mut round = 0;
    loop {
        round += 1;
        let (graph, plan) = current;
        let path = Path::from_plan(&graph, &plan);
        let track = nominal_track(&path, check.dynamics_of, check.time_step);
        let (mut found, lowest) = drops(
            grid,
            speeds,
            &original,
            &path.waypoints,
            &track,
            check.threshold,
            &surroundings.protected,
        );
        let unresolved = found.len();
        found.retain(|drop| {
            let at = drop.sample.position;
            !accepted
                .iter()
                .any(|done| (done[0] - at[0]).hypot(done[1] - at[1]) <= 2.0 * diagonal)
        });
        if unresolved == 0 {
            let clear = (graph, plan, lowest);
            return Ok(settle(clear, round, penalised_states, RepairOutcome::Clear));
        }
        let kept = match best.take() {
            Some(kept) if kept.2 >= lowest => kept,
            _ => (graph, plan, lowest),
        };
        if round >= check.max_rounds.max(1) {
            return Ok(settle(
                kept,
                round,
                penalised_states,
                RepairOutcome::OutOfRounds,
            ));
        }
        let before = layers.clone();
        let closed: usize = found
            .iter()
            .map(|drop| surroundings.penalise_around(drop, &mut layers))
            .sum();
        if closed == 0 {
            // Nothing near the drops is left to penalise: the next plan would be this one.
            return Ok(settle(kept, round, penalised_states, RepairOutcome::Stuck));
        }
        current = match plan_over(grid, speeds, &layers, config, start, goal) {
            Ok(next) => {
                penalised_states += closed;
                next
            }
            Err(PlanError::NoPath { .. }) => {
                // All at once closed every way: one by one, worst first.
                layers = before;
                found.sort_by(|a, b| a.compliance.total_cmp(&b.compliance));
                let mut next = None;
                for drop in &found {
                    let mut trial = layers.clone();
                    let closed = surroundings.penalise_around(drop, &mut trial);
                    match plan_over(grid, speeds, &trial, config, start, goal) {
                        Ok(planned) if closed > 0 => {
                            layers = trial;
                            penalised_states += closed;
                            next = Some(planned);
                        }
                        Ok(_) | Err(PlanError::NoPath { .. }) => {
                            accepted.push(drop.sample.position)
                        }
                        Err(error) => return Err(error),
                    }
                }
                match next {
                    Some(next) => next,
                    None => return Ok(settle(kept, round, penalised_states, RepairOutcome::Stuck)),
                }
            }
            Err(error) => return Err(error),
        };
        best = Some(kept);
    }
}
