//! A* over the implicit (x, y, v) graph of [`PlanGraph`], on flat arrays.
//!
//! The search keeps one cost-so-far `g`, one parent and one "closed" flag per state in flat vectors
//! indexed by the state number, and a binary heap of `(f = g + h, state)` entries with lazy deletion (a
//! state may be pushed several times; stale entries are skipped when popped). The start cell is entered
//! at every allowed speed with cost 0 and the goal is the goal cell at any speed, so the planner also
//! picks the speed to leave and arrive with. Ties in `f` are broken by the state number, so the same input
//! gives the same path on every run. With the zero heuristic the same loop is Dijkstra's algorithm.
//!
//! Why not petgraph's `astar`: it needs the graph built explicitly (270 000 nodes and about 2.4 million
//! edges for 300 x 300 x 3), which alone takes longer than this whole search; docs/notes/planner.md has
//! the measurements. petgraph's Dijkstra on the explicit graph stays as the independent reference the
//! differential tests compare against (`explicit_graph`).

use crate::error::{Endpoint, PlanError};
use crate::graph::PlanGraph;
use std::cmp::Ordering;
use std::collections::BinaryHeap;

/// A found path: the states from start to goal and its total cost.
#[derive(Clone, Debug, PartialEq)]
pub struct Plan {
    pub states: Vec<usize>,
    pub cost: f64,
    /// States taken off the heap (a measure of the search's work).
    pub expanded: usize,
}

/// Whether the search is guided towards the goal (A*) or not (Dijkstra).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Guidance {
    AStar,
    Dijkstra,
}

#[derive(Clone, Copy, Debug)]
struct HeapEntry {
    f: f64,
    state: u32,
}

impl PartialEq for HeapEntry {
    fn eq(&self, other: &Self) -> bool {
        self.cmp(other) == Ordering::Equal
    }
}

impl Eq for HeapEntry {}

impl PartialOrd for HeapEntry {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

impl Ord for HeapEntry {
    /// Reversed, so the max-heap pops the smallest f (then the smallest state).
    fn cmp(&self, other: &Self) -> Ordering {
        other
            .f
            .total_cmp(&self.f)
            .then_with(|| other.state.cmp(&self.state))
    }
}

/// The cell of an endpoint, checked to be on the grid and allowed at some speed.
pub fn endpoint_cell(
    graph: &PlanGraph,
    endpoint: Endpoint,
    point: [f64; 2],
) -> Result<usize, PlanError> {
    let cell = graph.grid.cell_of(point).ok_or(PlanError::OutsideGrid {
        endpoint,
        point,
        bbox: graph.grid.bbox(),
    })?;
    if graph.cell_forbidden_at_every_speed(cell) {
        let best_compliance = (0..graph.speeds.len())
            .flat_map(|speed_idx| {
                (0..graph.landscapes.n_headings())
                    .map(move |heading| graph.landscapes.probability(speed_idx, heading, cell))
            })
            .fold(0.0, f64::max);
        return Err(PlanError::Forbidden {
            endpoint,
            point,
            best_compliance,
            min_compliance: graph.config.min_compliance,
        });
    }
    Ok(cell)
}

/// The cheapest path from the cell of `start` to the cell of `goal` (A*).
pub fn astar(graph: &PlanGraph, start: [f64; 2], goal: [f64; 2]) -> Result<Plan, PlanError> {
    search(graph, start, goal, Guidance::AStar)
}

/// The cheapest path from `start` to `goal` with the given guidance.
pub fn search(
    graph: &PlanGraph,
    start: [f64; 2],
    goal: [f64; 2],
    guidance: Guidance,
) -> Result<Plan, PlanError> {
    let start_cell = endpoint_cell(graph, Endpoint::Start, start)?;
    let goal_cell = endpoint_cell(graph, Endpoint::Goal, goal)?;
    let n_states = graph.n_states();
    let mut cost_so_far = vec![f64::INFINITY; n_states];
    let mut parent = vec![u32::MAX; n_states];
    let mut closed = vec![false; n_states];
    let mut heap = BinaryHeap::new();
    let heuristic = |cell: usize| match guidance {
        Guidance::AStar => graph.heuristic(cell, goal_cell),
        Guidance::Dijkstra => 0.0,
    };
    for speed_idx in 0..graph.speeds.len() {
        let state = graph.state(speed_idx, start_cell);
        if graph.is_forbidden(state) {
            continue;
        }
        if let Some(slot) = cost_so_far.get_mut(state) {
            *slot = 0.0;
        }
        heap.push(HeapEntry {
            f: heuristic(start_cell),
            state: state as u32,
        });
    }
    let mut expanded = 0;
    while let Some(HeapEntry { state, .. }) = heap.pop() {
        let state = state as usize;
        if closed.get(state).copied().unwrap_or(true) {
            continue;
        }
        if let Some(flag) = closed.get_mut(state) {
            *flag = true;
        }
        expanded += 1;
        let (_, cell) = graph.split(state);
        let g = cost_so_far.get(state).copied().unwrap_or(f64::INFINITY);
        if cell == goal_cell {
            return Ok(Plan {
                states: walk_back(&parent, state),
                cost: g,
                expanded,
            });
        }
        graph.for_each_edge(state, |to, edge_cost, _| {
            if closed.get(to).copied().unwrap_or(true) {
                return;
            }
            let candidate = g + edge_cost;
            if let Some(slot) = cost_so_far.get_mut(to) {
                if candidate < *slot {
                    *slot = candidate;
                    if let Some(parent_slot) = parent.get_mut(to) {
                        *parent_slot = state as u32;
                    }
                    let (_, to_cell) = graph.split(to);
                    heap.push(HeapEntry {
                        f: candidate + heuristic(to_cell),
                        state: to as u32,
                    });
                }
            }
        });
    }
    Err(PlanError::NoPath { start, goal })
}

/// The states from the root to `state` by following parents.
fn walk_back(parent: &[u32], state: usize) -> Vec<usize> {
    let mut states = vec![state];
    let mut current = state;
    while let Some(&previous) = parent.get(current) {
        if previous == u32::MAX {
            break;
        }
        current = previous as usize;
        states.push(current);
    }
    states.reverse();
    states
}
