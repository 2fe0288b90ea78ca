//! The structural checker for smooth d-DNNF: `Circuit::check_properties`.
//!
//! Variable sets are computed bottom-up (nodes are in topological order). Then, for every node:
//! - decomposability: the children of a product mention pairwise disjoint variables;
//! - smoothness: the children of a sum all mention the same variables;
//! - determinism, by a sufficient syntactic condition: a sum must be a *decision* on one variable `v`, i.e.
//!   every child is `[v = k]` or a product with a direct child `[v = k]`, with a different `k` per child.
//!   Two such children cannot both be non-zero in one world, so the sum's children are mutually exclusive.
//!   The check proves determinism for circuits of that shape (all the knowledge compiler makes); a sum that
//!   is deterministic for a semantic reason the check cannot see is rejected, never wrongly accepted.
//!
//! Together the three properties make the root's value (indicators replaced by weights) equal to the
//! weighted model count of the function it represents.

use super::{Circuit, Node, NodeId};
use crate::logic::VarId;

impl Circuit {
    /// Verifies decomposability, smoothness and (decision-node) determinism; the error names the first
    /// offending node.
    pub fn check_properties(&self) -> Result<(), String> {
        let mut var_sets: Vec<Vec<u32>> = Vec::with_capacity(self.nodes.len());
        for (idx, node) in self.nodes.iter().enumerate() {
            let child_sets = |children: &[NodeId]| -> Result<Vec<&Vec<u32>>, String> {
                children
                    .iter()
                    .map(|child| {
                        var_sets.get(child.0 as usize).ok_or_else(|| {
                            format!("node {idx}: child {} does not precede it", child.0)
                        })
                    })
                    .collect()
            };
            let own = match node {
                Node::Indicator { var, .. } => vec![var.0],
                Node::Const(_) => Vec::new(),
                Node::Product(children) => {
                    let sets = child_sets(children)?;
                    let mut all: Vec<u32> =
                        sets.iter().flat_map(|set| set.iter().copied()).collect();
                    let total = all.len();
                    all.sort_unstable();
                    all.dedup();
                    if all.len() != total {
                        return Err(format!(
                            "node {idx}: product children share a variable (not decomposable)"
                        ));
                    }
                    all
                }
                Node::Sum(children) => {
                    let sets = child_sets(children)?;
                    if let Some(first) = sets.first() {
                        if sets.iter().any(|set| set != first) {
                            return Err(format!(
                                "node {idx}: sum children mention different variables (not smooth)"
                            ));
                        }
                    }
                    self.check_decision(idx, children)?;
                    sets.first().map(|set| (*set).clone()).unwrap_or_default()
                }
            };
            var_sets.push(own);
        }
        Ok(())
    }

    /// A sum is a decision when some variable has a distinct indicator directly under every child.
    fn check_decision(&self, idx: usize, children: &[NodeId]) -> Result<(), String> {
        if children.len() < 2 {
            return Ok(());
        }
        let indicators = |child: &NodeId| -> Vec<(VarId, u32)> {
            let direct = |id: &NodeId| match self.nodes.get(id.0 as usize) {
                Some(Node::Indicator { var, value }) => Some((*var, *value)),
                _ => None,
            };
            match self.nodes.get(child.0 as usize) {
                Some(Node::Product(grand)) => grand.iter().filter_map(direct).collect(),
                _ => direct(child).into_iter().collect(),
            }
        };
        let per_child: Vec<Vec<(VarId, u32)>> = children.iter().map(indicators).collect();
        let candidates = per_child.first().cloned().unwrap_or_default();
        for (var, _) in candidates {
            let mut values: Vec<u32> = Vec::with_capacity(per_child.len());
            for child in &per_child {
                if let Some((_, value)) = child.iter().find(|(other, _)| *other == var) {
                    values.push(*value);
                }
            }
            let n_children = values.len();
            values.sort_unstable();
            values.dedup();
            if n_children == per_child.len() && values.len() == n_children {
                return Ok(());
            }
        }
        Err(format!(
            "node {idx}: sum is not a decision on one variable (determinism not shown)"
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::super::tests::small_circuit;
    use super::*;
    use crate::logic::RandomVar;

    fn circuit(nodes: Vec<Node>) -> Circuit {
        let vars = vec![RandomVar::boolean("a", 0.5), RandomVar::boolean("b", 0.5)];
        let root = NodeId(u32::try_from(nodes.len()).unwrap_or(1) - 1);
        Circuit::new(vars, nodes, vec![root]).unwrap_or_else(|_| small_circuit())
    }

    fn ind(var: u32, value: u32) -> Node {
        Node::Indicator {
            var: VarId(var),
            value,
        }
    }

    #[test]
    fn accepts_smooth_d_dnnf() {
        assert_eq!(
            small_circuit().check_properties(),
            Err("node 4: sum children mention different variables (not smooth)".into())
        );
        // a + !a * b, smoothed: a * (b + !b) + !a * b.
        let good = circuit(vec![
            ind(0, 1),
            ind(0, 0),
            ind(1, 1),
            ind(1, 0),
            Node::Sum(vec![NodeId(2), NodeId(3)]),
            Node::Product(vec![NodeId(0), NodeId(4)]),
            Node::Product(vec![NodeId(1), NodeId(2)]),
            Node::Sum(vec![NodeId(5), NodeId(6)]),
        ]);
        assert_eq!(good.check_properties(), Ok(()));
    }

    #[test]
    fn rejects_bad_circuits() {
        // a * a: not decomposable.
        let shared = circuit(vec![ind(0, 1), Node::Product(vec![NodeId(0), NodeId(0)])]);
        assert!(shared
            .check_properties()
            .err()
            .unwrap_or_default()
            .contains("not decomposable"));
        // (a * b) + (a * !b) + (a * b): every child has a = 1, and b = 1 appears twice.
        let overlapping = circuit(vec![
            ind(0, 1),
            ind(1, 1),
            ind(1, 0),
            Node::Product(vec![NodeId(0), NodeId(1)]),
            Node::Product(vec![NodeId(0), NodeId(2)]),
            Node::Sum(vec![NodeId(3), NodeId(4), NodeId(3)]),
        ]);
        assert!(overlapping
            .check_properties()
            .err()
            .unwrap_or_default()
            .contains("determinism"));
        // a + b smoothed but not exclusive: a * (b + !b) + (a + !a) * b.
        let not_exclusive = circuit(vec![
            ind(0, 1),
            ind(0, 0),
            ind(1, 1),
            ind(1, 0),
            Node::Sum(vec![NodeId(2), NodeId(3)]),
            Node::Sum(vec![NodeId(0), NodeId(1)]),
            Node::Product(vec![NodeId(0), NodeId(4)]),
            Node::Product(vec![NodeId(5), NodeId(2)]),
            Node::Sum(vec![NodeId(6), NodeId(7)]),
        ]);
        assert!(not_exclusive
            .check_properties()
            .err()
            .unwrap_or_default()
            .contains("determinism"));
    }
}
