//! Graph algorithms of the checker, on dense node ids: strongly connected components (Tarjan's algorithm)
//! and a shortest path inside a component (breadth-first search), used to find cycles through negation.
//!
//! Tarjan's algorithm numbers nodes in depth-first order and keeps, per node, the smallest number reachable
//! through the nodes on the current search stack (`lowlink`); a node whose lowlink is its own number roots a
//! component, which is popped off the stack. The depth-first search runs on an explicit stack instead of
//! recursion, so a long chain of predicates cannot overflow the thread's stack.

use std::collections::VecDeque;

/// The component id of every node; two nodes share an id exactly when each reaches the other.
/// Every id in `successors` must be below `successors.len()`.
/// The successor list of every node from `(from, to)` edges, each successor once, in the order of its first
/// edge. A set of the pairs seen, not a scan of the list: one atom with 10^5 rules has 10^5 successors.
pub(crate) fn successor_lists(
    n_nodes: usize,
    edges: impl IntoIterator<Item = (usize, usize)>,
) -> Vec<Vec<usize>> {
    let mut successors = vec![Vec::new(); n_nodes];
    let mut seen: std::collections::HashSet<(usize, usize)> = std::collections::HashSet::new();
    for (from, to) in edges {
        if let Some(list) = successors.get_mut(from) {
            if seen.insert((from, to)) {
                list.push(to);
            }
        }
    }
    successors
}

pub(crate) fn strongly_connected_components(successors: &[Vec<usize>]) -> Vec<usize> {
    const UNVISITED: usize = usize::MAX;
    let n_nodes = successors.len();
    let mut index = vec![UNVISITED; n_nodes];
    let mut lowlink = vec![0; n_nodes];
    let mut on_stack = vec![false; n_nodes];
    let mut component = vec![UNVISITED; n_nodes];
    let mut stack = Vec::new();
    let mut next_index = 0;
    let mut n_components = 0;
    for root in 0..n_nodes {
        if index[root] != UNVISITED {
            continue;
        }
        let mut call_stack = vec![(root, 0)];
        index[root] = next_index;
        lowlink[root] = next_index;
        next_index += 1;
        stack.push(root);
        on_stack[root] = true;
        while let Some((node, edge_idx)) = call_stack.last_mut() {
            let node = *node;
            if let Some(&successor) = successors[node].get(*edge_idx) {
                *edge_idx += 1;
                if index[successor] == UNVISITED {
                    index[successor] = next_index;
                    lowlink[successor] = next_index;
                    next_index += 1;
                    stack.push(successor);
                    on_stack[successor] = true;
                    call_stack.push((successor, 0));
                } else if on_stack[successor] {
                    lowlink[node] = lowlink[node].min(index[successor]);
                }
                continue;
            }
            call_stack.pop();
            if let Some((parent, _)) = call_stack.last() {
                lowlink[*parent] = lowlink[*parent].min(lowlink[node]);
            }
            if lowlink[node] == index[node] {
                while let Some(member) = stack.pop() {
                    on_stack[member] = false;
                    component[member] = n_components;
                    if member == node {
                        break;
                    }
                }
                n_components += 1;
            }
        }
    }
    component
}

/// The nodes of a shortest path `from` .. `to` (both included) that stays on nodes with `allowed`.
pub(crate) fn shortest_path(
    successors: &[Vec<usize>],
    from: usize,
    to: usize,
    allowed: impl Fn(usize) -> bool,
) -> Option<Vec<usize>> {
    let mut previous: Vec<Option<usize>> = vec![None; successors.len()];
    let mut visited = vec![false; successors.len()];
    let mut queue = VecDeque::from([from]);
    *visited.get_mut(from)? = true;
    while let Some(node) = queue.pop_front() {
        if node == to {
            let mut path = vec![to];
            let mut current = to;
            while let Some(prev) = previous[current] {
                path.push(prev);
                current = prev;
            }
            path.reverse();
            return Some(path);
        }
        for &successor in &successors[node] {
            if !visited[successor] && allowed(successor) {
                visited[successor] = true;
                previous[successor] = Some(node);
                queue.push_back(successor);
            }
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_components() {
        // 0 -> 1 -> 2 -> 0, 2 -> 3, 3 -> 3, 4 alone.
        let successors = vec![vec![1], vec![2], vec![0, 3], vec![3], vec![]];
        let component = strongly_connected_components(&successors);
        assert_eq!(component[0], component[1]);
        assert_eq!(component[1], component[2]);
        assert_ne!(component[2], component[3]);
        assert_ne!(component[3], component[4]);
    }

    #[test]
    fn long_chain_does_not_overflow() {
        let n_nodes = 200_000;
        let successors: Vec<Vec<usize>> = (0..n_nodes)
            .map(|node| vec![(node + 1) % n_nodes])
            .collect();
        let component = strongly_connected_components(&successors);
        assert!(component.iter().all(|&id| id == component[0]));
    }

    #[test]
    fn shortest_path_within_allowed_nodes() {
        let successors = vec![vec![1, 2], vec![3], vec![3], vec![0]];
        assert_eq!(
            shortest_path(&successors, 0, 3, |_| true),
            Some(vec![0, 1, 3])
        );
        assert_eq!(
            shortest_path(&successors, 0, 3, |node| node != 1),
            Some(vec![0, 2, 3])
        );
        assert_eq!(shortest_path(&successors, 3, 3, |_| true), Some(vec![3]));
        assert_eq!(shortest_path(&successors, 1, 2, |node| node != 0), None);
    }
}
