//! The compiled-program file written by `coco compile` (format `coco-program 1`): the queries, the evidence
//! root, the per-cell inputs and the circuit (in its own `coco-circuit 1` format) in one text file.
//!
//! ```text
//! coco-program 1
//! query <root> <atom text>
//! evidence <root>            (absent without evidence)
//! input <relation> <stat> <arg>...
//! circuit
//! coco-circuit 1
//! ...
//! ```
//!
//! `from_text` reports the first problem with its line number and never panics.

use super::{CompiledProgram, CompiledQuery};
use crate::circuit::Circuit;
use crate::ground::{InputSpec, InputStat};
use coco_grammar::Span;
use std::fmt::Write;

const HEADER: &str = "coco-program 1";

impl CompiledProgram {
    pub fn to_text(&self) -> String {
        let mut out = format!("{HEADER}\n");
        for query in &self.queries {
            let _ = writeln!(
                out,
                "query {} {}",
                query.root,
                query.text.replace('\n', " ")
            );
        }
        if let Some(root) = self.evidence_root {
            let _ = writeln!(out, "evidence {root}");
        }
        for input in &self.inputs {
            let stat = match input.stat {
                InputStat::Probability => "probability",
                InputStat::Mean => "mean",
                InputStat::Sigma => "sigma",
            };
            let _ = writeln!(
                out,
                "input {} {stat} {}",
                input.relation.name(),
                input.args.join(" ")
            );
        }
        out.push_str("circuit\n");
        out.push_str(&self.circuit.to_text());
        out
    }

    pub fn from_text(text: &str) -> Result<CompiledProgram, String> {
        let mut lines = text.lines().enumerate();
        match lines.next() {
            Some((_, HEADER)) => {}
            Some((_, other)) => {
                return Err(format!("line 1: expected `{HEADER}`, found `{other}`"))
            }
            None => return Err("empty file: expected `coco-program 1`".to_string()),
        }
        let mut queries = Vec::new();
        let mut evidence_root = None;
        let mut inputs = Vec::new();
        let mut circuit_start = None;
        for (idx, line) in lines.by_ref() {
            let number = idx + 1;
            let mut words = line.split(' ');
            match words.next() {
                Some("query") => {
                    let root = parse_root(words.next(), number)?;
                    let text: Vec<&str> = words.collect();
                    queries.push(CompiledQuery {
                        estimated: false,
                        text: text.join(" "),
                        root,
                        span: Span::default(),
                    });
                }
                Some("evidence") => evidence_root = Some(parse_root(words.next(), number)?),
                Some("input") => {
                    let name = words
                        .next()
                        .ok_or(format!("line {number}: input without a relation"))?;
                    let relation = crate::stdlib::MapRelation::from_name(name)
                        .ok_or(format!("line {number}: `{name}` is not a map relation"))?;
                    let stat = match words.next() {
                        Some("probability") => InputStat::Probability,
                        Some("mean") => InputStat::Mean,
                        Some("sigma") => InputStat::Sigma,
                        other => {
                            return Err(format!("line {number}: unknown input statistic {other:?}"))
                        }
                    };
                    inputs.push(InputSpec {
                        relation,
                        args: words.map(str::to_string).collect(),
                        stat,
                    });
                }
                Some("circuit") => {
                    circuit_start = Some(number);
                    break;
                }
                _ => return Err(format!("line {number}: unexpected `{line}`")),
            }
        }
        let Some(start) = circuit_start else {
            return Err("no `circuit` section".to_string());
        };
        let rest: Vec<&str> = lines.map(|(_, line)| line).collect();
        let circuit = Circuit::from_text(&rest.join("\n"))
            .map_err(|error| format!("in the circuit after line {start}: {error}"))?;
        let n_roots = circuit.roots().len();
        if queries.iter().any(|q| q.root >= n_roots)
            || evidence_root.is_some_and(|root| root >= n_roots)
        {
            return Err(
                "a query or the evidence names a root the circuit does not have".to_string(),
            );
        }
        Ok(CompiledProgram {
            circuit,
            queries,
            evidence_root,
            inputs,
            ground_text: String::new(),
            samples: None,
        })
    }
}

fn parse_root(word: Option<&str>, line: usize) -> Result<usize, String> {
    word.and_then(|w| w.parse().ok())
        .ok_or(format!("line {line}: expected a root number"))
}
