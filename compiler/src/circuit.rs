//! The arithmetic circuit: the output of knowledge compilation and the input of batch evaluation.
//!
//! A [`Circuit`] is a DAG of [`Node`]s stored in topological order (every child id is smaller than its
//! parent's), with indicator leaves `[var = value]`, constants, products and sums, a list of roots (one per
//! query) and the random variables with their weights. Evaluating it with every indicator replaced by its
//! value's weight gives each root's probability. The knowledge compiler produces smooth d-DNNF:
//! products over variable-disjoint children, sums over mutually exclusive children that mention the same
//! variables (see `check_properties`).
//!
//! The circuit structure is the same for every grid cell; only weights read from input columns change. For
//! evaluation the circuit is flattened into a [`Tape`] (`circuit/tape.rs`). Text forms: `dump` for humans and
//! expected-output tests, `to_text`/`from_text` for the versioned file format (`circuit/text.rs`).

mod builder;
mod check;
mod scaled;
mod tape;
mod text;

use std::fmt::Write;

use crate::logic::{Distribution, RandomVar, Scalar, VarId, Weight};

pub(crate) use builder::CircuitBuilder;
pub use scaled::Scaled;
pub use tape::Tape;

/// A circuit node, an index into [`Circuit::nodes`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct NodeId(pub u32);

/// One circuit node; children always have smaller ids than the node.
#[derive(Clone, Debug, PartialEq)]
pub enum Node {
    /// 1 when the variable takes the value; evaluates to that value's weight.
    Indicator {
        var: VarId,
        value: u32,
    },
    Const(f64),
    Product(Vec<NodeId>),
    Sum(Vec<NodeId>),
}

/// A compiled arithmetic circuit with its roots and variables.
#[derive(Clone, Debug, PartialEq)]
pub struct Circuit {
    vars: Vec<RandomVar>,
    nodes: Vec<Node>,
    roots: Vec<NodeId>,
}

impl Circuit {
    /// A circuit from parts, checked for well-formedness: children precede parents, indicators name an
    /// existing value of an existing variable, roots exist. (The d-DNNF properties are `check_properties`.)
    pub fn new(
        vars: Vec<RandomVar>,
        nodes: Vec<Node>,
        roots: Vec<NodeId>,
    ) -> Result<Circuit, String> {
        for (idx, node) in nodes.iter().enumerate() {
            match node {
                Node::Indicator { var, value } => {
                    let n_values = vars.get(var.0 as usize).map(RandomVar::n_values);
                    match n_values {
                        None => return Err(format!("node {idx}: unknown variable {}", var.0)),
                        Some(n) if *value >= n => {
                            return Err(format!(
                                "node {idx}: variable {} has no value {value}",
                                var.0
                            ))
                        }
                        Some(_) => {}
                    }
                }
                Node::Const(_) => {}
                Node::Product(children) | Node::Sum(children) => {
                    if let Some(child) = children.iter().find(|child| child.0 as usize >= idx) {
                        return Err(format!(
                            "node {idx}: child {} does not precede its parent",
                            child.0
                        ));
                    }
                }
            }
        }
        if let Some(root) = roots.iter().find(|root| root.0 as usize >= nodes.len()) {
            return Err(format!("root {} is not a node", root.0));
        }
        Ok(Circuit { vars, nodes, roots })
    }

    /// The variables, indexed by `VarId.0`.
    pub fn vars(&self) -> &[RandomVar] {
        &self.vars
    }

    /// The nodes in topological order.
    pub fn nodes(&self) -> &[Node] {
        &self.nodes
    }

    /// One node per query, in the order the roots were given to the compiler.
    pub fn roots(&self) -> &[NodeId] {
        &self.roots
    }

    pub fn n_nodes(&self) -> usize {
        self.nodes.len()
    }

    /// The number of parent-child edges.
    pub fn n_edges(&self) -> usize {
        self.nodes
            .iter()
            .map(|node| match node {
                Node::Product(children) | Node::Sum(children) => children.len(),
                Node::Indicator { .. } | Node::Const(_) => 0,
            })
            .sum()
    }

    /// Each root's value for one input row, by a direct walk over the nodes. The reference evaluator for
    /// tests; batch evaluation goes through [`Tape`].
    pub fn evaluate(&self, inputs: &[f64]) -> Vec<f64> {
        let mut values: Vec<f64> = Vec::with_capacity(self.nodes.len());
        for node in &self.nodes {
            let child = |id: &NodeId| values.get(id.0 as usize).copied().unwrap_or(f64::NAN);
            let value = match node {
                Node::Indicator { var, value } => self
                    .vars
                    .get(var.0 as usize)
                    .and_then(|var| var.weights.get(*value as usize))
                    .map_or(f64::NAN, |weight| weight.value(inputs)),
                Node::Const(value) => *value,
                Node::Product(children) => children.iter().map(child).product(),
                Node::Sum(children) => children.iter().map(child).sum(),
            };
            values.push(value);
        }
        self.roots
            .iter()
            .map(|root| values.get(root.0 as usize).copied().unwrap_or(f64::NAN))
            .collect()
    }

    /// A stable human-readable listing: a summary line, the variables with their weights, one line per
    /// node, one line per root.
    pub fn dump(&self) -> String {
        let mut out = String::new();
        let _ = writeln!(
            out,
            "circuit: {} nodes, {} edges, {} vars, {} roots",
            self.n_nodes(),
            self.n_edges(),
            self.vars.len(),
            self.roots.len()
        );
        for (idx, var) in self.vars.iter().enumerate() {
            let weights: Vec<String> = var.weights.iter().map(display_weight).collect();
            let _ = writeln!(out, "x{idx} {:?}: [{}]", var.name, weights.join(", "));
        }
        for (idx, node) in self.nodes.iter().enumerate() {
            let list = |children: &[NodeId], sep: &str| {
                children
                    .iter()
                    .map(|child| format!("n{}", child.0))
                    .collect::<Vec<_>>()
                    .join(sep)
            };
            let body = match node {
                Node::Indicator { var, value } => format!("[x{} = {value}]", var.0),
                Node::Const(value) => format!("{value}"),
                Node::Product(children) => list(children, " * "),
                Node::Sum(children) => list(children, " + "),
            };
            let _ = writeln!(out, "n{idx} = {body}");
        }
        for (idx, root) in self.roots.iter().enumerate() {
            let _ = writeln!(out, "root {idx} = n{}", root.0);
        }
        out
    }
}

fn display_scalar(scalar: &Scalar) -> String {
    match scalar {
        Scalar::Const(value) => format!("{value}"),
        Scalar::Input(id) => format!("in{}", id.0),
    }
}

fn display_weight(weight: &Weight) -> String {
    match weight {
        Weight::Const(value) => format!("{value}"),
        Weight::Input(id) => format!("in{}", id.0),
        Weight::OneMinusInput(id) => format!("1 - in{}", id.0),
        Weight::Interval { dist, lo, hi } => {
            let dist = match dist {
                Distribution::Normal { mu, sigma } => {
                    format!("normal({}, {})", display_scalar(mu), display_scalar(sigma))
                }
                Distribution::Uniform { lo, hi } => {
                    format!("uniform({}, {})", display_scalar(lo), display_scalar(hi))
                }
                Distribution::Beta { a, b } => {
                    format!("beta({}, {})", display_scalar(a), display_scalar(b))
                }
                Distribution::Exponential { rate } => {
                    format!("exponential({})", display_scalar(rate))
                }
            };
            format!("P({lo} < {dist} <= {hi})")
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::logic::InputId;

    pub(crate) fn small_circuit() -> Circuit {
        let vars = vec![
            RandomVar::boolean("a", 0.25),
            RandomVar::boolean_input("b", InputId(0)),
        ];
        let nodes = vec![
            Node::Indicator {
                var: VarId(0),
                value: 1,
            },
            Node::Indicator {
                var: VarId(0),
                value: 0,
            },
            Node::Indicator {
                var: VarId(1),
                value: 1,
            },
            Node::Product(vec![NodeId(1), NodeId(2)]),
            Node::Sum(vec![NodeId(0), NodeId(3)]),
        ];
        Circuit::new(vars, nodes, vec![NodeId(4)]).unwrap_or_else(|_| Circuit::empty())
    }

    impl Circuit {
        fn empty() -> Circuit {
            Circuit {
                vars: Vec::new(),
                nodes: Vec::new(),
                roots: Vec::new(),
            }
        }
    }

    #[test]
    fn counts_evaluates_and_dumps() {
        let circuit = small_circuit();
        assert_eq!(circuit.n_nodes(), 5);
        assert_eq!(circuit.n_edges(), 4);
        let value = circuit.evaluate(&[0.5]);
        assert_eq!(value, vec![0.25 + 0.75 * 0.5]);
        let expected = "circuit: 5 nodes, 4 edges, 2 vars, 1 roots\n\
            x0 \"a\": [0.75, 0.25]\n\
            x1 \"b\": [1 - in0, in0]\n\
            n0 = [x0 = 1]\n\
            n1 = [x0 = 0]\n\
            n2 = [x1 = 1]\n\
            n3 = n1 * n2\n\
            n4 = n0 + n3\n\
            root 0 = n4\n";
        assert_eq!(circuit.dump(), expected);
    }

    #[test]
    fn rejects_malformed_parts() {
        let vars = vec![RandomVar::boolean("a", 0.5)];
        let bad_value = vec![Node::Indicator {
            var: VarId(0),
            value: 2,
        }];
        assert!(Circuit::new(vars.clone(), bad_value, vec![]).is_err());
        let cycle = vec![Node::Sum(vec![NodeId(0)])];
        assert!(Circuit::new(vars.clone(), cycle, vec![]).is_err());
        let bad_root = vec![Node::Const(1.0)];
        assert!(Circuit::new(vars, bad_root, vec![NodeId(1)]).is_err());
    }
}
