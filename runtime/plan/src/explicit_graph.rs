//! The planning graph built explicitly as a petgraph `DiGraph`, for two uses: the reference Dijkstra
//! the differential tests compare the implicit A* against (an independent search implementation over the
//! same edges), and the benchmark that measured petgraph's `astar` against the implicit one.
//!
//! Node `i < n_states` is state `i` of the [`PlanGraph`]; one extra node is a virtual source with
//! zero-cost edges to every allowed start state, so a single-source search starts at every speed as the
//! implicit A* does. The goal is the goal cell at any speed: the cost is the minimum over its states.

use crate::astar::endpoint_cell;
use crate::error::{Endpoint, PlanError};
use crate::graph::PlanGraph;
use petgraph::graph::{DiGraph, NodeIndex};

/// The explicit graph with its virtual source node.
pub struct ExplicitGraph {
    pub graph: DiGraph<(), f64>,
    pub source: NodeIndex,
    pub goal_states: Vec<usize>,
}

/// Builds every edge of `plan_graph` into a petgraph graph for a start and goal.
pub fn build(
    plan_graph: &PlanGraph,
    start: [f64; 2],
    goal: [f64; 2],
) -> Result<ExplicitGraph, PlanError> {
    let start_cell = endpoint_cell(plan_graph, Endpoint::Start, start)?;
    let goal_cell = endpoint_cell(plan_graph, Endpoint::Goal, goal)?;
    let n_states = plan_graph.n_states();
    let mut graph = DiGraph::with_capacity(n_states + 1, n_states * 10);
    for _ in 0..n_states {
        graph.add_node(());
    }
    let source = graph.add_node(());
    for state in 0..n_states {
        plan_graph.for_each_edge(state, |to, cost, _| {
            graph.add_edge(NodeIndex::new(state), NodeIndex::new(to), cost);
        });
    }
    for speed_idx in 0..plan_graph.speeds.len() {
        let state = plan_graph.state(speed_idx, start_cell);
        if !plan_graph.is_forbidden(state) {
            graph.add_edge(source, NodeIndex::new(state), 0.0);
        }
    }
    let goal_states = (0..plan_graph.speeds.len())
        .map(|speed_idx| plan_graph.state(speed_idx, goal_cell))
        .collect();
    Ok(ExplicitGraph {
        graph,
        source,
        goal_states,
    })
}

/// The cheapest cost from start to goal by petgraph's Dijkstra; `None` when the goal is unreachable.
pub fn dijkstra_cost(explicit: &ExplicitGraph) -> Option<f64> {
    let costs = petgraph::algo::dijkstra(&explicit.graph, explicit.source, None, |edge| {
        *edge.weight()
    });
    explicit
        .goal_states
        .iter()
        .filter_map(|state| costs.get(&NodeIndex::new(*state)).copied())
        .reduce(f64::min)
}

/// petgraph's A* with the planner's heuristic: the cost and the states (without the virtual source).
pub fn astar(plan_graph: &PlanGraph, explicit: &ExplicitGraph) -> Option<(f64, Vec<usize>)> {
    let goal_cell = explicit
        .goal_states
        .first()
        .map(|state| plan_graph.split(*state).1)?;
    let n_states = plan_graph.n_states();
    let (cost, nodes) = petgraph::algo::astar(
        &explicit.graph,
        explicit.source,
        |node| node.index() < n_states && plan_graph.split(node.index()).1 == goal_cell,
        |edge| *edge.weight(),
        |node| {
            if node.index() < n_states {
                plan_graph.heuristic(plan_graph.split(node.index()).1, goal_cell)
            } else {
                0.0
            }
        },
    )?;
    let states = nodes
        .into_iter()
        .map(NodeIndex::index)
        .filter(|index| *index < n_states)
        .collect();
    Some((cost, states))
}
