//! Plans that stay compliant where the drone really flies: re-planning around the corners its tracking
//! cuts.
//!
//! The calibrated landscapes answer "how compliant is the drone when its set point is at x and it
//! moves with heading h", with the density of the tracking error around its mean lag. What a cell and
//! its heading cannot know is the corner the lag cuts where the path turns: a drone trailing its set
//! point by 0.47 m at 1 m/s flies the chord inside every bend. So after each plan the nominal track is
//! simulated (`simulate::nominal_track`: the first-order tracking dynamics with the time constant of
//! each speed, no recorded noise) and read on the same landscapes (the commanded speed's layer of the
//! heading class the drone moves in, at the cell under it). Where it first drops below the planner's
//! `min_compliance`, the path's own cells of that speed within one lag of the drone's position are
//! forbidden for that speed (never the start or goal cell), which pushes the bend outwards or the route
//! elsewhere, and the planner runs again, up to `max_rounds` times. Every plan is an ordinary A* on the
//! real graph; the loop only removes states. It ends when the nominal track is compliant, when no cell
//! can be forbidden any more or forbidding closed every way (then the last plan that existed stands),
//! or after the last round (the report says which).

use crate::astar::{astar, Plan};
use crate::error::PlanError;
use crate::graph::{class_of_heading, Landscapes, PlanConfig, PlanGraph, N_HEADINGS};
use crate::path::Path;
use crate::simulate::{nominal_track, TrackSample};
use coco_eval::grid::Grid;

/// How the loop ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RepairOutcome {
    /// The nominal track stays at or above the minimum compliance.
    Clear,
    /// The track still drops below it and no path cell near the drop can be forbidden.
    Stuck,
    /// The last round's track still drops below it.
    OutOfRounds,
}

#[derive(Clone, Debug, PartialEq)]
pub struct RepairReport {
    /// Plans made (1: the first plan was already clear).
    pub rounds: usize,
    /// States forbidden on the way.
    pub forbidden_states: usize,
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
    /// The tracking time constant at a commanded speed (seconds), from the doubt model's mean lag.
    pub time_constant_of: &'a dyn Fn(f64) -> Option<f64>,
    pub time_step: f64,
    pub max_rounds: usize,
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

/// The first sample of the track whose compliance, read at the heading of the drone's motion, is below
/// `threshold`, with its speed layer.
fn first_drop(
    grid: &Grid,
    speeds: &[f64],
    layers: &[Vec<Vec<f64>>],
    track: &[TrackSample],
    threshold: f64,
) -> Option<(TrackSample, usize)> {
    track.windows(2).find_map(|pair| {
        let (from, sample) = (pair[0], pair[1]);
        let motion = [
            sample.position[0] - from.position[0],
            sample.position[1] - from.position[1],
        ];
        if motion[0].hypot(motion[1]) < 1e-9 {
            return None;
        }
        let speed_idx = speeds
            .iter()
            .position(|speed| (speed - sample.speed).abs() < 1e-9)?;
        let heading = motion[1].atan2(motion[0]);
        let compliance = compliance_at(grid, layers, speed_idx, sample.position, heading)?;
        (compliance < threshold).then_some((sample, speed_idx))
    })
}

/// Plans from `start` to `goal` over per-speed, per-heading `layers` and re-plans until the nominal
/// track is compliant (see the module comment).
pub fn plan_clear_of_cut_corners(
    grid: &Grid,
    speeds: &[f64],
    mut layers: Vec<Vec<Vec<f64>>>,
    config: &PlanConfig,
    start: [f64; 2],
    goal: [f64; 2],
    check: &TrackingCheck,
) -> Result<RepairedPlan, PlanError> {
    let protected = [grid.cell_of(start), grid.cell_of(goal)];
    let mut forbidden_states = 0;
    let mut rounds = 0;
    let mut previous: Option<(PlanGraph, Plan)> = None;
    loop {
        rounds += 1;
        let graph = PlanGraph::new(
            grid.clone(),
            speeds.to_vec(),
            Landscapes::per_speed_and_heading(layers.clone())?,
            config.clone(),
        )?;
        let plan = match (astar(&graph, start, goal), previous.take()) {
            (Ok(plan), _) => plan,
            // Forbidding closed every way: the last plan that existed is the answer.
            (Err(PlanError::NoPath { .. }), Some((graph, plan))) => {
                return Ok(RepairedPlan {
                    graph,
                    plan,
                    report: RepairReport {
                        rounds: rounds - 1,
                        forbidden_states,
                        outcome: RepairOutcome::Stuck,
                    },
                })
            }
            (Err(error), _) => return Err(error),
        };
        let path = Path::from_plan(&graph, &plan);
        let track = nominal_track(&path, check.time_constant_of, check.time_step);
        let finish = |outcome| RepairReport {
            rounds,
            forbidden_states,
            outcome,
        };
        let Some((drop, speed_idx)) =
            first_drop(grid, speeds, &layers, &track, config.min_compliance)
        else {
            let report = finish(RepairOutcome::Clear);
            return Ok(RepairedPlan {
                graph,
                plan,
                report,
            });
        };
        if rounds >= check.max_rounds.max(1) {
            let report = finish(RepairOutcome::OutOfRounds);
            return Ok(RepairedPlan {
                graph,
                plan,
                report,
            });
        }
        let lag = drop.speed * (check.time_constant_of)(drop.speed).unwrap_or(0.0);
        let reach = lag + grid.cell_width().hypot(grid.cell_height());
        let mut newly_forbidden = 0;
        for waypoint in &path.waypoints {
            if (waypoint.speed - drop.speed).abs() > 1e-9
                || (waypoint.x - drop.position[0]).hypot(waypoint.y - drop.position[1]) > reach
            {
                continue;
            }
            let Some(cell) = grid.cell_of([waypoint.x, waypoint.y]) else {
                continue;
            };
            if protected.contains(&Some(cell)) {
                continue;
            }
            let per_heading = &mut layers[speed_idx];
            if per_heading.iter().any(|layer| layer[cell] > 0.0) {
                for layer in per_heading.iter_mut().take(N_HEADINGS) {
                    layer[cell] = 0.0;
                }
                newly_forbidden += 1;
            }
        }
        if newly_forbidden == 0 {
            let report = finish(RepairOutcome::Stuck);
            return Ok(RepairedPlan {
                graph,
                plan,
                report,
            });
        }
        forbidden_states += newly_forbidden;
        previous = Some((graph, plan));
    }
}
