//! Compliance landscapes: a constitution evaluated over every cell of a StaR Map (`coco eval`).
//!
//! [`prepare`] runs the compiler's driver on the sources (the file and its `--set`, `--query` and
//! `--evidence` values, each a source of its own) with `constitution/2` required, and compiles the checked
//! program once for one query whose first argument is the location. A variable there
//! (`constitution(X, z)`, the default) is replaced by the atom [`CELL_ATOM`], which then stands for "the
//! grid cell being evaluated"; an atom there is used as that cell atom. Every per-cell input of the circuit
//! must read a StaR Map relation (`over/2`, `distance/2`, `depth/2`) at the cell atom; the relations the
//! program reads are the only ones the StaR Map needs to compute ([`Prepared::keys`]).
//!
//! [`evaluate`] fills one input column per circuit input from the StaR Map (an over-probability, a
//! distance mean, a floored distance sigma), evaluates the circuit in batch over all cells, and divides by
//! the evidence per cell.

use crate::batch;
use crate::starmap::{RelationKey, StarMap};
use coco_compiler::sort_diagnostics;
use coco_compiler::{Checked, FrontConfig};
use coco_compiler::{CompileConfig, CompiledProgram};
use coco_grammar::ast::{self, TermKind};
use coco_grammar::diagnostic::has_errors;
use coco_grammar::{Code, Diagnostic, FileId, SourceMap, Span};
use std::collections::BTreeSet;

/// The atom that stands for the evaluated cell when the query's location is a variable.
pub const CELL_ATOM: &str = "x";

/// The query used when neither `--query` nor a `query/1` directive of the file names one.
pub const DEFAULT_QUERY: &str = "constitution(X, z)";

/// A program compiled for a landscape.
#[derive(Clone, Debug)]
pub struct Prepared {
    pub compiled: CompiledProgram,
    /// The ground query as printed: `constitution(x,z)`.
    pub query: String,
    /// The StaR Map relations the circuit reads, sorted.
    pub keys: Vec<RelationKey>,
    /// The point the query names as its location (`constitution((1.2, 0.4), z)`), if it names one:
    /// evaluate there with [`crate::point::probability_at`]; a landscape ignores it.
    pub point: Option<[f64; 2]>,
}

/// Analyses the sources through the driver (constitution required), chooses the query, and compiles it
/// once. The program is `None` when a diagnostic is an error; a query or map read that a landscape
/// cannot evaluate is a diagnostic too (E0409, E0410).
pub fn prepare(sources: &SourceMap) -> (Option<Prepared>, Vec<Diagnostic>) {
    let config = FrontConfig {
        require_constitution: true,
        location_atom: Some(CELL_ATOM),
    };
    prepare_with(sources, &config)
}

/// [`prepare`] within the budgets of `request` (its node budget and grounding limits; draws and seed
/// are not used: a landscape's program has no sampled comparison).
pub fn prepare_within(
    sources: &SourceMap,
    request: &crate::query::QueryRequest,
) -> (Option<Prepared>, Vec<Diagnostic>) {
    let config = FrontConfig {
        require_constitution: true,
        location_atom: Some(CELL_ATOM),
    };
    prepare_budgeted(sources, &config, request)
}

/// [`prepare`] with the front end's config given (the REPL does not require `constitution/2`: a program
/// grown line by line may query any predicate over the map). The config's `location_atom` should be
/// [`CELL_ATOM`], so that the checker sees the location bound, as it is in every cell.
pub fn prepare_with(
    sources: &SourceMap,
    config: &FrontConfig,
) -> (Option<Prepared>, Vec<Diagnostic>) {
    prepare_budgeted(sources, config, &crate::query::QueryRequest::default())
}

/// [`prepare_with`] within the budgets of `request` (the REPL session: its own front-end config, the
/// command line's budgets).
pub fn prepare_budgeted(
    sources: &SourceMap,
    config: &FrontConfig,
    request: &crate::query::QueryRequest,
) -> (Option<Prepared>, Vec<Diagnostic>) {
    let (checked, mut diagnostics) = coco_compiler::analyse(sources, config).into_checked();
    let Some(checked) = checked else {
        return (None, diagnostics);
    };
    let (query, cell_atom, point) = match choose_query(&checked) {
        Ok(chosen) => chosen,
        Err(diagnostic) => {
            diagnostics.push(*diagnostic);
            return (None, diagnostics);
        }
    };
    let query_span = query.span;
    let config = CompileConfig {
        queries: vec![query],
        node_budget: request.node_budget,
        limits: request.limits,
        cancel: request.cancel.clone(),
        ..CompileConfig::default()
    };
    let (compiled, compile_diagnostics) = crate::query::compile_with_large_stack(&checked, &config);
    diagnostics.extend(compile_diagnostics);
    sort_diagnostics(&mut diagnostics);
    let Some(compiled) = compiled.filter(|_| !has_errors(&diagnostics)) else {
        return (None, diagnostics);
    };
    let query = match compiled.queries.as_slice() {
        [query] => query.text.clone(),
        many => {
            let texts: Vec<&str> = many.iter().map(|q| q.text.as_str()).collect();
            let message = match many {
                [] => "the query has no instance to evaluate".to_string(),
                _ => format!(
                    "the query has {} instances ({}); a landscape needs one",
                    many.len(),
                    texts.join(", ")
                ),
            };
            diagnostics.push(
                Diagnostic::new(Code::LandscapeQuery, query_span, message)
                    .with_label("this query")
                    .with_help("make it ground with --query, e.g. --query 'constitution(X, z)'"),
            );
            return (None, diagnostics);
        }
    };
    match relation_keys(&compiled, &cell_atom, query_span) {
        Ok(keys) => (
            Some(Prepared {
                compiled,
                query,
                keys,
                point,
            }),
            diagnostics,
        ),
        Err(diagnostic) => {
            diagnostics.push(*diagnostic);
            (None, diagnostics)
        }
    }
}

/// The query term with its location replaced by the cell atom, that atom, and the point when the location
/// is one (`(X, Y)` with numbers): the program's single query (after `--query`), else [`DEFAULT_QUERY`].
type ChosenQuery = (ast::Term, String, Option<[f64; 2]>);

fn choose_query(checked: &Checked) -> Result<ChosenQuery, Box<Diagnostic>> {
    let queries: Vec<&ast::Query> = checked.queries().collect();
    let mut query = match queries.as_slice() {
        [] => {
            let (atom, _) = coco_grammar::parse_atom(FileId::default(), DEFAULT_QUERY);
            let mut atom = atom.ok_or_else(|| internal("the default query does not parse"))?;
            // The default query is written nowhere: it has no place in the file.
            set_spans(&mut atom, Span::default());
            atom
        }
        [query] => query.atom.clone(),
        [_, second, ..] => {
            return Err(Box::new(
                Diagnostic::new(
                    Code::LandscapeQuery,
                    second.span,
                    format!(
                        "the program has {} queries; a landscape evaluates one",
                        queries.len()
                    ),
                )
                .with_label("a second query")
                .with_help("choose the one to evaluate with --query"),
            ))
        }
    };
    if let Some(point) = query.args().first().and_then(point_of) {
        if let TermKind::Compound(_, args) = &mut query.kind {
            if let Some(first) = args.first_mut() {
                first.kind = TermKind::Atom(CELL_ATOM.to_string());
            }
        }
        return Ok((query, CELL_ATOM.to_string(), Some(point)));
    }
    let cell_atom = match query.args().first().map(|arg| &arg.kind) {
        Some(TermKind::Var(name)) => {
            let name = name.clone();
            query.substitute_var(&name, CELL_ATOM);
            CELL_ATOM.to_string()
        }
        Some(TermKind::Atom(atom)) => atom.clone(),
        _ => {
            return Err(Box::new(
                Diagnostic::new(
                    Code::LandscapeQuery,
                    query.span,
                    format!(
                        "the query `{}` has no location as its first argument",
                        coco_grammar::print::term(&query)
                    ),
                )
                .with_label("a landscape query")
                .with_help("the first argument is the location: a variable such as X, or an atom"),
            ))
        }
    };
    Ok((query, cell_atom, None))
}

/// `(X, Y)` with two numbers (a point written as a location), as coordinates.
pub fn point_of(term: &ast::Term) -> Option<[f64; 2]> {
    let TermKind::Compound(functor, args) = &term.kind else {
        return None;
    };
    let number = |term: &ast::Term| match &term.kind {
        TermKind::Int(value) => Some(*value as f64),
        TermKind::Float(value) => Some(*value),
        TermKind::Neg(inner) => match inner.kind {
            TermKind::Int(value) => Some(-(value as f64)),
            TermKind::Float(value) => Some(-value),
            _ => None,
        },
        _ => None,
    };
    match (functor.as_str(), args.as_slice()) {
        (",", [x, y]) => Some([number(x)?, number(y)?]).filter(|p| p.iter().all(|c| c.is_finite())),
        _ => None,
    }
}

fn internal(what: &str) -> Box<Diagnostic> {
    Box::new(Diagnostic::new(
        Code::Internal,
        Span::default(),
        format!("internal error: {what}, please report"),
    ))
}

fn set_spans(term: &mut ast::Term, span: Span) {
    term.span = span;
    match &mut term.kind {
        TermKind::Compound(_, args) | TermKind::Set(args) | TermKind::List(args, None) => {
            args.iter_mut().for_each(|arg| set_spans(arg, span))
        }
        TermKind::List(items, Some(tail)) => {
            items.iter_mut().for_each(|item| set_spans(item, span));
            set_spans(tail, span);
        }
        TermKind::BinOp(_, lhs, rhs) => {
            set_spans(lhs, span);
            set_spans(rhs, span);
        }
        TermKind::Neg(inner) => set_spans(inner, span),
        _ => {}
    }
}

/// The relations the circuit reads; an input at another location than the cell, or of a relation that
/// no StaR Map computes, is E0409 (at the query: the ground program keeps no span per input).
fn relation_keys(
    compiled: &CompiledProgram,
    cell_atom: &str,
    query_span: Span,
) -> Result<Vec<RelationKey>, Box<Diagnostic>> {
    let misplaced = |message: String| {
        Box::new(
            Diagnostic::new(Code::MapInputMisplaced, query_span, message)
                .with_label("evaluating this query")
                .with_help("read the map at the location the rule is about, e.g. `over(X, red)`"),
        )
    };
    let mut keys = BTreeSet::new();
    for input in &compiled.inputs {
        let call = format!("{}({})", input.relation.name(), input.args.join(", "));
        let [location, tag] = input.args.as_slice() else {
            return Err(misplaced(format!("`{call}` needs a location and a tag")));
        };
        if location != cell_atom {
            return Err(misplaced(format!(
                "`{call}` reads the map at `{location}`, but a landscape is evaluated at the cell `{cell_atom}`"
            )));
        }
        keys.insert(RelationKey {
            relation: input.relation,
            tag: tag.clone(),
        });
    }
    Ok(keys.into_iter().collect())
}

/// The keys of `prepared` that the map has no feature for (their relation is then 0 / far everywhere).
pub fn missing_tags(prepared: &Prepared, map_tags: &BTreeSet<String>) -> Vec<RelationKey> {
    prepared
        .keys
        .iter()
        .filter(|key| !map_tags.contains(&key.tag))
        .cloned()
        .collect()
}

/// `P(query | evidence)` in every cell of the StaR Map; NaN where the evidence has probability 0.
pub fn evaluate(
    prepared: &Prepared,
    star_map: &StarMap,
    min_sigma: f64,
) -> Result<Vec<f64>, String> {
    // The means and probabilities are read from the layers in place; only the sigmas are new columns.
    let columns = incremental::borrowed_input_columns(prepared, star_map, min_sigma)?;
    let columns: Vec<&[f64]> = columns.iter().map(AsRef::as_ref).collect();
    let plan = batch::Plan::new(&prepared.compiled.circuit);
    evaluate_slices(prepared, &plan, &columns, star_map.grid.n_cells())
}

/// The bytes [`evaluate`] allocates beside the StaR Map for `n_cells` cells (estimated before the StaR
/// Map is built, so `coco eval` can refuse a grid whose landscape does not fit): one computed column
/// per sigma input (the floored sigma of a normal relation; the other inputs are read from the layers in
/// place) and the values. The batch kernel's chunks are a few kilobytes per thread.
pub fn estimated_bytes(prepared: &Prepared, n_cells: usize) -> usize {
    let sigma_columns = prepared
        .compiled
        .inputs
        .iter()
        .filter(|input| input.stat == coco_compiler::InputStat::Sigma)
        .count();
    n_cells
        .saturating_mul(std::mem::size_of::<f64>())
        .saturating_mul(sigma_columns + 1)
}

/// [`evaluate`] from the input columns and a plan made once: the batch kernel with the query's
/// probability (evidence divided out) written straight into the result.
pub fn evaluate_columns(
    prepared: &Prepared,
    plan: &batch::Plan,
    columns: &[Vec<f64>],
    n_cells: usize,
) -> Result<Vec<f64>, String> {
    let columns: Vec<&[f64]> = columns.iter().map(Vec::as_slice).collect();
    evaluate_slices(prepared, plan, &columns, n_cells)
}

fn evaluate_slices(
    prepared: &Prepared,
    plan: &batch::Plan,
    columns: &[&[f64]],
    n_cells: usize,
) -> Result<Vec<f64>, String> {
    let mut values = vec![0.0; n_cells];
    batch::evaluate_selection(
        plan,
        &plan.full(),
        columns,
        n_cells,
        &[],
        &[incremental::probability_sink(prepared)],
        &mut [values.as_mut_slice()],
    )
    .map_err(|error| error.to_string())?;
    Ok(values)
}

mod incremental;
pub use incremental::{
    borrowed_input_columns, input_columns, Landscape, UpdateReport, UpdateValues,
};

#[cfg(test)]
mod tests;
