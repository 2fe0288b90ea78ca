//! The versioned circuit file format, `coco-circuit 1`: `Circuit::to_text` and `Circuit::from_text`.
//!
//! A line-based text format; tokens are separated by single spaces; floats are written in Rust's shortest
//! round-trip form (`0.1`, `1e-300`, `inf`, `-inf`, `NaN`) so a round trip is exact.
//!
//! ```text
//! coco-circuit 1
//! vars <n>
//! var <n_values> <name, with \ and newline escaped as \\ and \n>
//! w const <p> | w input <k> | w one-minus-input <k> | w interval <lo> <hi> <distribution>
//!     distribution: normal <s> <s> | uniform <s> <s> | beta <s> <s> | exponential <s>
//!     scalar <s>:   c:<number> | in:<k>
//! nodes <m>
//! ind <var> <value> | const <number> | prod <child>... | sum <child>...
//! roots <root>...
//! ```
//!
//! Each `var` line is followed by exactly `n_values` `w` lines. Nodes are numbered from 0 in file order and
//! must be listed children first. `from_text` reports the first problem with its line number and never
//! panics; the parsed parts go through `Circuit::new`, so a parsed circuit is always well-formed.

use std::fmt::Write;

use super::{Circuit, Node, NodeId};
use crate::logic::{Distribution, InputId, RandomVar, Scalar, VarId, Weight};

const HEADER: &str = "coco-circuit 1";

impl Circuit {
    /// The circuit in the `coco-circuit 1` format.
    pub fn to_text(&self) -> String {
        let mut out = format!("{HEADER}\nvars {}\n", self.vars.len());
        for var in &self.vars {
            let name = var.name.replace('\\', "\\\\").replace('\n', "\\n");
            let _ = writeln!(out, "var {} {name}", var.weights.len());
            for weight in &var.weights {
                let _ = writeln!(out, "w {}", weight_text(weight));
            }
        }
        let _ = writeln!(out, "nodes {}", self.nodes.len());
        for node in &self.nodes {
            let line = match node {
                Node::Indicator { var, value } => format!("ind {} {value}", var.0),
                Node::Const(value) => format!("const {value:?}"),
                Node::Product(children) => format!("prod{}", ids_text(children)),
                Node::Sum(children) => format!("sum{}", ids_text(children)),
            };
            out.push_str(&line);
            out.push('\n');
        }
        let _ = writeln!(out, "roots{}", ids_text(&self.roots));
        out
    }

    /// Parses the `coco-circuit 1` format; the error says which line is wrong and why.
    pub fn from_text(text: &str) -> Result<Circuit, String> {
        let mut lines = Lines {
            lines: text.lines().enumerate(),
        };
        let (number, header) = lines.next_line()?;
        if header.trim_end() != HEADER {
            return Err(format!("line {number}: expected `{HEADER}`"));
        }
        let n_vars = lines.counted("vars")?;
        let mut vars = Vec::new();
        for _ in 0..n_vars {
            let (number, line) = lines.next_line()?;
            let rest = line
                .strip_prefix("var ")
                .ok_or_else(|| format!("line {number}: expected `var`"))?;
            let (count, name) = rest.split_once(' ').unwrap_or((rest, ""));
            let n_values: usize = parse(count, number)?;
            let mut weights = Vec::new();
            for _ in 0..n_values {
                let (number, line) = lines.next_line()?;
                let tokens: Vec<&str> = line.split(' ').collect();
                weights.push(parse_weight(&tokens, number)?);
            }
            vars.push(RandomVar {
                weights,
                name: unescape(name),
            });
        }
        let n_nodes = lines.counted("nodes")?;
        let mut nodes = Vec::new();
        for _ in 0..n_nodes {
            let (number, line) = lines.next_line()?;
            let tokens: Vec<&str> = line.split(' ').collect();
            let node = match tokens.as_slice() {
                ["ind", var, value] => Node::Indicator {
                    var: VarId(parse(var, number)?),
                    value: parse(value, number)?,
                },
                ["const", value] => Node::Const(parse(value, number)?),
                ["prod", children @ ..] => Node::Product(parse_ids(children, number)?),
                ["sum", children @ ..] => Node::Sum(parse_ids(children, number)?),
                _ => {
                    return Err(format!(
                        "line {number}: expected a node (`ind`, `const`, `prod` or `sum`)"
                    ))
                }
            };
            nodes.push(node);
        }
        let (number, line) = lines.next_line()?;
        let tokens: Vec<&str> = line.split(' ').collect();
        let roots = match tokens.as_slice() {
            ["roots", roots @ ..] => parse_ids(roots, number)?,
            _ => return Err(format!("line {number}: expected `roots`")),
        };
        if let Some((number, line)) = lines.lines.next() {
            if !line.trim().is_empty() {
                return Err(format!(
                    "line {}: unexpected text after `roots`",
                    number + 1
                ));
            }
        }
        Circuit::new(vars, nodes, roots)
    }
}

struct Lines<'a> {
    lines: std::iter::Enumerate<std::str::Lines<'a>>,
}

impl<'a> Lines<'a> {
    /// The next line with its 1-based number.
    fn next_line(&mut self) -> Result<(usize, &'a str), String> {
        self.lines
            .next()
            .map(|(idx, line)| (idx + 1, line))
            .ok_or_else(|| "unexpected end of file".to_string())
    }

    /// A `<keyword> <count>` line.
    fn counted(&mut self, keyword: &str) -> Result<usize, String> {
        let (number, line) = self.next_line()?;
        match line.split(' ').collect::<Vec<_>>().as_slice() {
            [word, count] if *word == keyword => parse(count, number),
            _ => Err(format!("line {number}: expected `{keyword} <count>`")),
        }
    }
}

fn parse<T: std::str::FromStr>(token: &str, number: usize) -> Result<T, String> {
    token
        .parse()
        .map_err(|_| format!("line {number}: cannot read `{token}`"))
}

fn parse_ids(tokens: &[&str], number: usize) -> Result<Vec<NodeId>, String> {
    tokens
        .iter()
        .map(|token| parse(token, number).map(NodeId))
        .collect()
}

fn parse_scalar(token: &str, number: usize) -> Result<Scalar, String> {
    if let Some(value) = token.strip_prefix("c:") {
        Ok(Scalar::Const(parse(value, number)?))
    } else if let Some(id) = token.strip_prefix("in:") {
        Ok(Scalar::Input(InputId(parse(id, number)?)))
    } else {
        Err(format!(
            "line {number}: expected a scalar `c:<number>` or `in:<k>`, found `{token}`"
        ))
    }
}

fn parse_weight(tokens: &[&str], number: usize) -> Result<Weight, String> {
    let scalar = |token: &str| parse_scalar(token, number);
    Ok(match tokens {
        ["w", "const", value] => Weight::Const(parse(value, number)?),
        ["w", "input", id] => Weight::Input(InputId(parse(id, number)?)),
        ["w", "one-minus-input", id] => Weight::OneMinusInput(InputId(parse(id, number)?)),
        ["w", "interval", lo, hi, dist @ ..] => {
            let dist = match dist {
                ["normal", mu, sigma] => Distribution::Normal {
                    mu: scalar(mu)?,
                    sigma: scalar(sigma)?,
                },
                ["uniform", a, b] => Distribution::Uniform {
                    lo: scalar(a)?,
                    hi: scalar(b)?,
                },
                ["beta", a, b] => Distribution::Beta {
                    a: scalar(a)?,
                    b: scalar(b)?,
                },
                ["exponential", rate] => Distribution::Exponential {
                    rate: scalar(rate)?,
                },
                _ => return Err(format!("line {number}: expected a distribution")),
            };
            Weight::Interval {
                dist,
                lo: parse(lo, number)?,
                hi: parse(hi, number)?,
            }
        }
        _ => return Err(format!("line {number}: expected a weight line `w ...`")),
    })
}

fn unescape(name: &str) -> String {
    let mut out = String::with_capacity(name.len());
    let mut chars = name.chars();
    while let Some(c) = chars.next() {
        match (c, c == '\\') {
            (_, true) => match chars.next() {
                Some('n') => out.push('\n'),
                Some(other) => out.push(other),
                None => out.push('\\'),
            },
            (c, false) => out.push(c),
        }
    }
    out
}

fn ids_text(ids: &[NodeId]) -> String {
    ids.iter().map(|id| format!(" {}", id.0)).collect()
}

fn scalar_text(scalar: &Scalar) -> String {
    match scalar {
        Scalar::Const(value) => format!("c:{value:?}"),
        Scalar::Input(id) => format!("in:{}", id.0),
    }
}

fn weight_text(weight: &Weight) -> String {
    match weight {
        Weight::Const(value) => format!("const {value:?}"),
        Weight::Input(id) => format!("input {}", id.0),
        Weight::OneMinusInput(id) => format!("one-minus-input {}", id.0),
        Weight::Interval { dist, lo, hi } => {
            let dist = match dist {
                Distribution::Normal { mu, sigma } => {
                    format!("normal {} {}", scalar_text(mu), scalar_text(sigma))
                }
                Distribution::Uniform { lo, hi } => {
                    format!("uniform {} {}", scalar_text(lo), scalar_text(hi))
                }
                Distribution::Beta { a, b } => {
                    format!("beta {} {}", scalar_text(a), scalar_text(b))
                }
                Distribution::Exponential { rate } => format!("exponential {}", scalar_text(rate)),
            };
            format!("interval {lo:?} {hi:?} {dist}")
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::tests::small_circuit;
    use super::*;

    fn every_weight_circuit() -> Result<Circuit, String> {
        let normal = Distribution::Normal {
            mu: Scalar::Input(InputId(1)),
            sigma: Scalar::Const(0.1),
        };
        let beta = Distribution::Beta {
            a: Scalar::Const(2.0),
            b: Scalar::Input(InputId(2)),
        };
        let uniform = Distribution::Uniform {
            lo: Scalar::Const(-1.0),
            hi: Scalar::Const(1e-300),
        };
        let exponential = Distribution::Exponential {
            rate: Scalar::Const(0.3),
        };
        let var = RandomVar {
            weights: vec![
                Weight::Interval {
                    dist: normal,
                    lo: f64::NEG_INFINITY,
                    hi: 0.1,
                },
                Weight::Interval {
                    dist: beta,
                    lo: 0.1,
                    hi: 0.5,
                },
                Weight::Interval {
                    dist: uniform,
                    lo: 0.5,
                    hi: f64::INFINITY,
                },
                Weight::Interval {
                    dist: exponential,
                    lo: 0.0,
                    hi: 1.0,
                },
            ],
            name: "odd \\ name\nwith newline".into(),
        };
        let facts = RandomVar::boolean_input("f", InputId(0));
        let nodes = vec![
            Node::Indicator {
                var: VarId(0),
                value: 3,
            },
            Node::Indicator {
                var: VarId(1),
                value: 0,
            },
            Node::Const(0.1),
            Node::Product(vec![NodeId(0), NodeId(1), NodeId(2)]),
            Node::Sum(vec![NodeId(3), NodeId(2)]),
        ];
        Circuit::new(vec![var, facts], nodes, vec![NodeId(4), NodeId(0)])
    }

    #[test]
    fn round_trips() {
        for circuit in [every_weight_circuit(), Ok(small_circuit())] {
            let circuit = circuit.unwrap_or_else(|_| small_circuit());
            let text = circuit.to_text();
            assert!(text.starts_with("coco-circuit 1\n"));
            assert_eq!(Circuit::from_text(&text), Ok(circuit));
        }
    }

    #[test]
    fn reports_bad_files() {
        let good = small_circuit().to_text();
        let cases = [
            ("", "unexpected end of file"),
            ("coco-circuit 2\n", "line 1: expected `coco-circuit 1`"),
            ("coco-circuit 1\nvars x\n", "line 2: cannot read `x`"),
            (
                "coco-circuit 1\nvars 1\nvar 2 a\nw const 0.5\n",
                "unexpected end of file",
            ),
            (
                "coco-circuit 1\nvars 0\nnodes 1\nsum 0\nroots 0\n",
                "node 0: child 0 does not precede its parent",
            ),
            (
                "coco-circuit 1\nvars 0\nnodes 1\nind 0 0\nroots 0\n",
                "node 0: unknown variable 0",
            ),
            (
                "coco-circuit 1\nvars 0\nnodes 0\nroots 3\n",
                "root 3 is not a node",
            ),
            (
                "coco-circuit 1\nvars 0\nnodes 99999999999\n",
                "unexpected end of file",
            ),
            (
                "coco-circuit 1\nvars 1\nvar 1 a\nw interval 0 1 normal c:0 x:1\n",
                "line 4: expected a scalar",
            ),
        ];
        for (text, expected) in cases {
            let error = Circuit::from_text(text).err().unwrap_or_default();
            assert!(error.contains(expected), "{text:?}: {error}");
        }
        let truncated = good.replace("roots 4", "roots 4 extra");
        assert!(Circuit::from_text(&truncated).is_err());
        let trailing = format!("{good}more\n");
        assert!(Circuit::from_text(&trailing)
            .err()
            .unwrap_or_default()
            .contains("unexpected text"));
    }
}
