//! A landscape that is re-asked with one input changed: [`Landscape::update`] re-evaluates only the part
//! of the circuit that depends on the change (what Resin calls reactive updating).
//!
//! A [`Landscape`] keeps its sources, the compiled program and its batch [`Plan`], the StaR Map, the input
//! columns and the values. An update names an input and gives its new values:
//!
//! - a map relation read at the cell (`over(x, red)`, `distance(x, yellow)`) with a new layer (one mean
//!   and one variance per cell): the changed input columns are known at once;
//! - a perception atom (`velocity(z)`) with a new distribution (`normal(0.5, 0.1)`) or probability: the
//!   program is recompiled with the clause set (as `--set` would), and when the new circuit has the same
//!   structure and plan layout, the nodes whose leaf weights differ are the change. Otherwise (a value
//!   that changes the grounding) the whole landscape is evaluated anew, which is always right.
//!
//! The change marks the dirty plan entries ([`Plan::dirty`]: a node whose weight or columns changed,
//! and every node above it). The first update with a given change evaluates everything once more and
//! keeps the *frontier*: the slot columns that dirty entries read but that do not depend on the change.
//! Every later update with the same change (a sweep over speeds, a layer streamed in) copies the frontier
//! in and recomputes the dirty entries only. The result is bit for bit the full evaluation's, because each
//! cell still sees the same operations on the same operands in the same order (a test checks it against a
//! fresh `evaluate` of the program with the same `--set`).

use super::{prepare, Prepared};
use crate::batch::{self, Change, Plan, Selection, Sink};
use crate::starmap::{Layer, Relation, RelationKey, StarMap};
use coco_compiler::InputStat;
use coco_grammar::diagnostic::has_errors;
use coco_grammar::SourceMap;
use std::borrow::Cow;
use std::collections::BTreeMap;
use std::time::{Duration, Instant};

/// The new values of an updated input.
#[derive(Clone, Debug, PartialEq)]
pub enum UpdateValues {
    /// The right-hand side of a distributional clause for the atom: `normal(0.5, 0.1)`.
    Distribution(String),
    /// The probability of the atom as a probabilistic fact.
    Probability(f64),
    /// A new StaR Map layer for a map relation: per cell, the mean and the variance.
    Layer { mean: Vec<f64>, variance: Vec<f64> },
}

/// What an update did.
#[derive(Clone, Debug, PartialEq)]
pub struct UpdateReport {
    /// False when the whole landscape had to be evaluated anew (a new structure or a new change).
    pub incremental: bool,
    /// Sums and products recomputed per cell, out of `total_ops`.
    pub recomputed_ops: usize,
    pub total_ops: usize,
    /// Time spent recompiling the program (perception updates only).
    pub compile_time: Duration,
    /// Time spent evaluating.
    pub evaluate_time: Duration,
}

/// The slot columns kept for re-evaluating one change.
#[derive(Clone, Debug)]
struct Frontier {
    change: Change,
    selection: Selection,
    slots: Vec<u32>,
    columns: Vec<Vec<f64>>,
}

/// A compliance landscape with its program, plan and StaR Map kept for updates.
#[derive(Clone, Debug)]
pub struct Landscape {
    sources: SourceMap,
    sets: BTreeMap<String, String>,
    prepared: Prepared,
    plan: Plan,
    star_map: StarMap,
    min_sigma: f64,
    columns: Vec<Vec<f64>>,
    values: Vec<f64>,
    frontier: Option<Frontier>,
}

impl Landscape {
    /// Prepares the sources (as `coco eval`) and evaluates them over the StaR Map.
    pub fn new(sources: SourceMap, star_map: StarMap, min_sigma: f64) -> Result<Landscape, String> {
        let prepared = prepare_or_message(&sources)?;
        let plan = Plan::new(&prepared.compiled.circuit);
        let columns = input_columns(&prepared, &star_map, min_sigma)?;
        let mut landscape = Landscape {
            sources,
            sets: BTreeMap::new(),
            prepared,
            plan,
            star_map,
            min_sigma,
            columns,
            values: Vec::new(),
            frontier: None,
        };
        landscape.evaluate_all(&Change::default())?;
        Ok(landscape)
    }

    /// `P(query | evidence)` in every cell, in grid order.
    pub fn values(&self) -> &[f64] {
        &self.values
    }

    pub fn star_map(&self) -> &StarMap {
        &self.star_map
    }

    pub fn prepared(&self) -> &Prepared {
        &self.prepared
    }

    /// Gives `input` new values and re-evaluates what depends on it (see the module documentation).
    pub fn update(&mut self, input: &str, values: UpdateValues) -> Result<UpdateReport, String> {
        let mut compile_time = Duration::ZERO;
        let change = match values {
            UpdateValues::Layer { mean, variance } => self.replace_layer(input, mean, variance)?,
            UpdateValues::Distribution(text) => {
                let clause = format!("{} ~ {}.", input.trim(), text.trim());
                let started = Instant::now();
                let change = self.set_clause(input, clause)?;
                compile_time = started.elapsed();
                match change {
                    Some(change) => change,
                    None => return self.report_full(compile_time),
                }
            }
            UpdateValues::Probability(p) => {
                if !(0.0..=1.0).contains(&p) {
                    return Err(format!(
                        "the probability of `{input}` must be in [0, 1], not {p}"
                    ));
                }
                let clause = format!("{p:?}::{}.", input.trim());
                let started = Instant::now();
                let change = self.set_clause(input, clause)?;
                compile_time = started.elapsed();
                match change {
                    Some(change) => change,
                    None => return self.report_full(compile_time),
                }
            }
        };
        let started = Instant::now();
        let incremental = self.evaluate_change(&change)?;
        let recomputed_ops = self.frontier.as_ref().map_or(self.plan.n_ops(), |f| {
            f.selection.ops.iter().filter(|d| **d).count()
        });
        Ok(UpdateReport {
            incremental,
            recomputed_ops: if incremental {
                recomputed_ops
            } else {
                self.plan.n_ops()
            },
            total_ops: self.plan.n_ops(),
            compile_time,
            evaluate_time: started.elapsed(),
        })
    }

    fn report_full(&mut self, compile_time: Duration) -> Result<UpdateReport, String> {
        let started = Instant::now();
        self.frontier = None;
        self.evaluate_all(&Change::default())?;
        Ok(UpdateReport {
            incremental: false,
            recomputed_ops: self.plan.n_ops(),
            total_ops: self.plan.n_ops(),
            compile_time,
            evaluate_time: started.elapsed(),
        })
    }

    /// Replaces the StaR Map layer of `input` (`over(x, red)`); the change is the columns reading it.
    fn replace_layer(
        &mut self,
        input: &str,
        mean: Vec<f64>,
        variance: Vec<f64>,
    ) -> Result<Change, String> {
        let key = relation_key(input).ok_or_else(|| {
            format!("`{input}` is not a map relation read at the cell, such as `over(x, red)`")
        })?;
        let n_cells = self.star_map.grid.n_cells();
        if mean.len() != n_cells || variance.len() != n_cells {
            return Err(format!(
                "the layer for `{key}` has {} means and {} variances for {n_cells} cells",
                mean.len(),
                variance.len()
            ));
        }
        if let Some((cell, value)) = mean
            .iter()
            .chain(&variance)
            .enumerate()
            .find(|(_, v)| !v.is_finite())
        {
            return Err(format!(
                "the layer for `{key}` has the value {value} at position {cell}"
            ));
        }
        if key.relation == Relation::Over && mean.iter().any(|p| !(0.0..=1.0).contains(p)) {
            return Err(format!(
                "the over-probabilities of `{key}` must be in [0, 1]"
            ));
        }
        if variance.iter().any(|v| *v < 0.0) {
            return Err(format!("the variances of `{key}` must not be negative"));
        }
        let Some(layer) = self
            .star_map
            .layers
            .iter_mut()
            .find(|layer| layer.key == key)
        else {
            return Err(format!("the landscape does not read `{key}`"));
        };
        *layer = Layer {
            key: key.clone(),
            mean,
            variance,
        };
        let mut change = Change::default();
        for (column, spec) in self.prepared.compiled.inputs.iter().enumerate() {
            let reads = spec.relation == key.relation && spec.args.get(1) == Some(&key.tag);
            if reads {
                change
                    .columns
                    .push(u32::try_from(column).unwrap_or(u32::MAX));
                if let Some(values) = self.columns.get_mut(column) {
                    *values = match spec.stat {
                        InputStat::Probability | InputStat::Mean => layer.mean.clone(),
                        InputStat::Sigma => layer.sigma(self.min_sigma),
                    };
                }
            }
        }
        Ok(change)
    }

    /// Recompiles with `clause` set for `input`; the changed nodes when the structure is unchanged,
    /// `None` when the program was replaced (and must be evaluated anew).
    fn set_clause(&mut self, input: &str, clause: String) -> Result<Option<Change>, String> {
        let mut sets = self.sets.clone();
        sets.insert(input.trim().to_string(), clause);
        let mut sources = self.sources.clone();
        coco_compiler::add_flag_sources(
            &mut sources,
            &coco_compiler::Flags {
                set: sets.values().cloned().collect(),
                ..coco_compiler::Flags::default()
            },
        );
        let prepared = prepare_or_message(&sources)?;
        let plan = Plan::new(&prepared.compiled.circuit);
        let same_program = prepared.compiled.inputs == self.prepared.compiled.inputs
            && prepared.compiled.evidence_root == self.prepared.compiled.evidence_root
            && prepared.compiled.queries.len() == self.prepared.compiled.queries.len()
            && prepared
                .compiled
                .queries
                .iter()
                .zip(&self.prepared.compiled.queries)
                .all(|(a, b)| a.root == b.root)
            && plan.same_layout(&self.plan);
        let changed = if same_program {
            Plan::changed_nodes(&self.prepared.compiled.circuit, &prepared.compiled.circuit)
        } else {
            None
        };
        let columns = match changed {
            Some(_) => None,
            None => Some(input_columns(&prepared, &self.star_map, self.min_sigma)?),
        };
        self.sets = sets;
        self.prepared = prepared;
        self.plan = plan;
        if let Some(columns) = columns {
            self.columns = columns;
        }
        Ok(changed.map(|nodes| Change {
            columns: Vec::new(),
            nodes,
        }))
    }

    /// Re-evaluates after `change`: only the dirty part when the frontier of this change is kept, else
    /// everything (keeping the frontier for the next time). True when it was incremental.
    fn evaluate_change(&mut self, change: &Change) -> Result<bool, String> {
        let n_cells = self.star_map.grid.n_cells();
        let Some(frontier) = self.frontier.as_ref().filter(|f| f.change == *change) else {
            self.evaluate_all(change)?;
            return Ok(false);
        };
        let columns: Vec<&[f64]> = self.columns.iter().map(Vec::as_slice).collect();
        let restore: Vec<(u32, &[f64])> = frontier
            .slots
            .iter()
            .zip(&frontier.columns)
            .map(|(slot, values)| (*slot, values.as_slice()))
            .collect();
        let sinks = [self.probability_sink()];
        let mut outputs: Vec<&mut [f64]> = vec![self.values.as_mut_slice()];
        batch::evaluate_selection(
            &self.plan,
            &frontier.selection,
            &columns,
            n_cells,
            &restore,
            &sinks,
            &mut outputs,
        )
        .map_err(|error| error.to_string())?;
        Ok(true)
    }

    /// Evaluates everything, keeping the frontier of `change` (none for the empty change).
    fn evaluate_all(&mut self, change: &Change) -> Result<(), String> {
        let n_cells = self.star_map.grid.n_cells();
        let (selection, slots) = if *change == Change::default() {
            (self.plan.dirty(change), Vec::new())
        } else {
            let selection = self.plan.dirty(change);
            let slots = self.plan.frontier(&selection);
            (selection, slots)
        };
        let mut sinks = vec![self.probability_sink()];
        sinks.extend(slots.iter().map(|slot| Sink::Slot(*slot)));
        let mut values = vec![0.0; n_cells];
        let mut kept: Vec<Vec<f64>> = slots.iter().map(|_| vec![0.0; n_cells]).collect();
        {
            let columns: Vec<&[f64]> = self.columns.iter().map(Vec::as_slice).collect();
            let mut outputs: Vec<&mut [f64]> = vec![values.as_mut_slice()];
            outputs.extend(kept.iter_mut().map(Vec::as_mut_slice));
            batch::evaluate_selection(
                &self.plan,
                &self.plan.full(),
                &columns,
                n_cells,
                &[],
                &sinks,
                &mut outputs,
            )
            .map_err(|error| error.to_string())?;
        }
        self.values = values;
        self.frontier = (*change != Change::default()).then(|| Frontier {
            change: change.clone(),
            selection,
            slots,
            columns: kept,
        });
        Ok(())
    }

    fn probability_sink(&self) -> Sink {
        probability_sink(&self.prepared)
    }
}

/// The sink of the landscape's one query: its root with the evidence divided out.
pub fn probability_sink(prepared: &Prepared) -> Sink {
    Sink::Probability {
        query_root: prepared
            .compiled
            .queries
            .first()
            .map_or(usize::MAX, |q| q.root),
        evidence_root: prepared.compiled.evidence_root,
    }
}

/// One input column per circuit input, from the StaR Map's layers.
pub fn input_columns(
    prepared: &Prepared,
    star_map: &StarMap,
    min_sigma: f64,
) -> Result<Vec<Vec<f64>>, String> {
    Ok(borrowed_input_columns(prepared, star_map, min_sigma)?
        .into_iter()
        .map(Cow::into_owned)
        .collect())
}

/// [`input_columns`] with the probabilities and means borrowed from the StaR Map's layers (only the
/// sigmas are computed), for a one-off evaluation that need not own them.
pub fn borrowed_input_columns<'a>(
    prepared: &Prepared,
    star_map: &'a StarMap,
    min_sigma: f64,
) -> Result<Vec<Cow<'a, [f64]>>, String> {
    prepared
        .compiled
        .inputs
        .iter()
        .map(|input| {
            let key = RelationKey {
                relation: input.relation,
                tag: input.args.get(1).cloned().unwrap_or_default(),
            };
            let layer = star_map.layer(&key).ok_or_else(|| {
                format!("the StaR Map has no layer for `{key}`; build it for this program")
            })?;
            Ok(match input.stat {
                InputStat::Probability | InputStat::Mean => Cow::Borrowed(layer.mean.as_slice()),
                InputStat::Sigma => Cow::Owned(layer.sigma(min_sigma)),
            })
        })
        .collect()
}

fn prepare_or_message(sources: &SourceMap) -> Result<Prepared, String> {
    let (prepared, diagnostics) = prepare(sources);
    match prepared {
        Some(prepared) if !has_errors(&diagnostics) => Ok(prepared),
        _ => Err(crate::render::render_text(&diagnostics, sources, false)),
    }
}

/// `over(x, red)` (or with a variable as the location) as a relation key.
fn relation_key(input: &str) -> Option<RelationKey> {
    let (name, rest) = input.trim().split_once('(')?;
    let args = rest.trim().strip_suffix(')')?;
    let (_location, tag) = args.split_once(',')?;
    let relation = [Relation::Over, Relation::Distance, Relation::Depth]
        .into_iter()
        .find(|relation| relation.name() == name.trim())?;
    let tag = tag.trim();
    (!tag.is_empty() && !tag.contains(',')).then(|| RelationKey {
        relation,
        tag: tag.to_string(),
    })
}

#[cfg(test)]
mod tests;
