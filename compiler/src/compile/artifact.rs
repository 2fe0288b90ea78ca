//! The compiled-program file written by `coco compile` (format `coco-program 2`): the queries, the evidence
//! root, the per-cell inputs, the draws of the Monte Carlo fallback and the circuit (in its own
//! `coco-circuit 1` format) in one text file.
//!
//! ```text
//! coco-program 2
//! query <root> exact|estimate <atom text>
//! evidence <root>            (absent without evidence)
//! input <relation> <stat> <arg>...
//! draws <n> <seed>           (absent without sampled comparisons; then `draw-var` and
//! draw-var ...                `draw-compare` lines, see `draws_text.rs`)
//! draw-compare ...
//! circuit
//! coco-circuit 1
//! ...
//! ```
//!
//! A query is `estimate` when its probability depends on a draw. The draws are kept as their
//! specification (seed, count, the sampled variables and comparisons), and the reader draws the same
//! columns again. Version 1 files (`query <root> <atom text>`, no draws) are still read. `from_text`
//! reports the first problem with its line number and never panics.

use super::{CompiledProgram, CompiledQuery};
use crate::circuit::Circuit;
use crate::ground::{InputSpec, InputStat};
use coco_grammar::Span;
use std::fmt::Write;

use super::draws_text::{spec_text, SpecReader};

const HEADER: &str = "coco-program 2";
/// The first version: no draws, no exactness per query.
const HEADER_V1: &str = "coco-program 1";

impl CompiledProgram {
    pub fn to_text(&self) -> String {
        let mut out = format!("{HEADER}\n");
        for query in &self.queries {
            let _ = writeln!(
                out,
                "query {} {} {}",
                query.root,
                if query.estimated { "estimate" } else { "exact" },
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
        if let Some(samples) = &self.samples {
            out.push_str(&spec_text(&samples.spec));
        }
        out.push_str("circuit\n");
        out.push_str(&self.circuit.to_text());
        out
    }

    pub fn from_text(text: &str) -> Result<CompiledProgram, String> {
        let mut lines = text.lines().enumerate();
        let version = match lines.next() {
            Some((_, HEADER)) => 2,
            Some((_, HEADER_V1)) => 1,
            Some((_, other)) => {
                return Err(format!("line 1: expected `{HEADER}`, found `{other}`"))
            }
            None => return Err(format!("empty file: expected `{HEADER}`")),
        };
        let mut draws = SpecReader::default();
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
                    let estimated = match (version, words.next()) {
                        (1, first) => {
                            // Version 1 had no mark: the first word belongs to the atom.
                            let mut text: Vec<&str> = first.into_iter().collect();
                            text.extend(words.by_ref());
                            queries.push(CompiledQuery {
                                estimated: false,
                                text: text.join(" "),
                                root,
                                span: Span::default(),
                            });
                            continue;
                        }
                        (_, Some("exact")) => false,
                        (_, Some("estimate")) => true,
                        _ => {
                            return Err(format!(
                                "line {number}: expected `exact` or `estimate` after the root"
                            ))
                        }
                    };
                    let text: Vec<&str> = words.collect();
                    queries.push(CompiledQuery {
                        estimated,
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
                _ if version >= 2 && draws.line(line, number)? => {}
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
        let samples = match draws.finish() {
            Some(spec) => Some(spec.draw().map_err(|error| format!("the draws: {error}"))?),
            None => None,
        };
        // Every input column the circuit reads must exist: the map inputs, then one per sampled comparison.
        let n_columns = inputs.len() + samples.as_ref().map_or(0, |table| table.columns.len());
        let reads = circuit
            .vars()
            .iter()
            .flat_map(|var| var.weights.iter())
            .filter_map(crate::logic::Weight::max_input)
            .map(|input| input.0 as usize + 1)
            .max()
            .unwrap_or(0);
        if reads > n_columns {
            return Err(format!(
                "the circuit reads input column {} but the file has {n_columns} (its inputs and draws)",
                reads - 1
            ));
        }
        if queries.iter().any(|query| query.estimated) && samples.is_none() {
            return Err("a query is marked `estimate` but the file has no `draws`".to_string());
        }
        Ok(CompiledProgram {
            circuit,
            queries,
            evidence_root,
            inputs,
            ground_text: String::new(),
            samples,
        })
    }
}

fn parse_root(word: Option<&str>, line: usize) -> Result<usize, String> {
    word.and_then(|w| w.parse().ok())
        .ok_or(format!("line {line}: expected a root number"))
}
