//! Compliance landscapes: a constitution evaluated over every cell of a StaR Map (`coco eval`).
//!
//! [`prepare`] parses the file, replaces the clauses named by `--set` (on the AST: the file's clauses with
//! the same head predicate are dropped and the given clause added), checks it with `constitution/2`
//! required, and compiles it once for one query whose first argument is the location. A variable there
//! (`constitution(X, z)`, the default) is replaced by the atom [`CELL_ATOM`], which then stands for "the
//! grid cell being evaluated"; an atom there is used as that cell atom. Every per-cell input of the circuit
//! must read a StaR Map relation (`over/2`, `distance/2`, `depth/2`) at the cell atom; the relations the
//! program reads are the only ones the StaR Map needs to compute ([`Prepared::keys`]).
//!
//! [`evaluate`] fills one input column per circuit input from the StaR Map (an over-probability, a
//! distance mean, a floored distance sigma), evaluates the circuit in batch over all cells, and divides by
//! the evidence per cell. Set clauses are parsed at their offset in the text the diagnostics are rendered
//! against (the file followed by the set clauses, one per line), so a diagnostic in a set clause points at
//! that clause.

use crate::batch::{self, InputTable};
use crate::query::parse_atom;
use crate::starmap::{Relation, RelationKey, StarMap};
use coco_compiler::circuit::Tape;
use coco_compiler::ground::InputStat;
use coco_compiler::inference::{CompiledProgram, InferenceConfig};
use coco_grammar::ast::{self, Head, Item, TermKind};
use coco_grammar::diagnostic::has_errors;
use coco_grammar::Diagnostic;
use std::collections::BTreeSet;

/// The atom that stands for the evaluated cell when the query's location is a variable.
pub const CELL_ATOM: &str = "x";

/// The query used when neither `--query` nor a `query/1` directive of the file names one.
pub const DEFAULT_QUERY: &str = "constitution(X, z)";

/// What to evaluate: the query (else the file's single query, else [`DEFAULT_QUERY`]), clauses that
/// replace the file's clauses with the same head, and evidence.
#[derive(Clone, Debug, Default)]
pub struct EvalRequest {
    pub query: Option<String>,
    pub set_clauses: Vec<String>,
    pub evidence: Vec<(String, bool)>,
}

/// A program compiled for a landscape.
#[derive(Clone, Debug)]
pub struct Prepared {
    pub compiled: CompiledProgram,
    /// The ground query as printed: `constitution(x,z)`.
    pub query: String,
    /// The StaR Map relations the circuit reads, sorted.
    pub keys: Vec<RelationKey>,
}

/// The result of [`prepare`]: the program (none when an error prevents it), every diagnostic, and the
/// text the diagnostics' spans refer to (the file, then the set clauses).
pub struct Preparation {
    pub prepared: Option<Prepared>,
    pub diagnostics: Vec<Diagnostic>,
    pub text: String,
}

/// Parses, applies `--set`, checks (constitution required) and compiles. `Err` is a problem with the
/// request itself: an unreadable query or set clause, or inputs the map cannot provide.
pub fn prepare(text: &str, request: &EvalRequest) -> Result<Preparation, String> {
    let (mut file, mut diagnostics) = coco_grammar::parse(text);
    let combined = apply_set_clauses(&mut file, text, &request.set_clauses, &mut diagnostics)?;
    if !has_errors(&diagnostics) {
        let config = coco_compiler::check::CheckConfig {
            require_constitution: true,
        };
        diagnostics.extend(coco_compiler::check::check(&file, &config).diagnostics);
    }
    crate::pipeline::sort_diagnostics(&mut diagnostics);
    let done = |diagnostics| Preparation {
        prepared: None,
        diagnostics,
        text: combined.clone(),
    };
    if has_errors(&diagnostics) {
        return Ok(done(diagnostics));
    }
    let (query, cell_atom) = choose_query(&file, request)?;
    let evidence = request
        .evidence
        .iter()
        .map(|(atom, value)| parse_atom(atom).map(|atom| (atom, *value)))
        .collect::<Result<Vec<_>, _>>()?;
    let config = InferenceConfig {
        queries: vec![query],
        evidence,
        ..InferenceConfig::default()
    };
    let (compiled, inference_diagnostics) = crate::query::compile_with_large_stack(&file, &config);
    diagnostics.extend(inference_diagnostics);
    crate::pipeline::sort_diagnostics(&mut diagnostics);
    let Some(compiled) = compiled.filter(|_| !has_errors(&diagnostics)) else {
        return Ok(done(diagnostics));
    };
    let query = match compiled.queries.as_slice() {
        [query] => query.text.clone(),
        [] => return Err("the query has no instance to evaluate".to_string()),
        many => {
            let texts: Vec<&str> = many.iter().map(|q| q.text.as_str()).collect();
            return Err(format!(
                "the query has {} instances ({}); a landscape needs one: make it ground with --query",
                many.len(),
                texts.join(", ")
            ));
        }
    };
    let keys = relation_keys(&compiled, &cell_atom)?;
    Ok(Preparation {
        prepared: Some(Prepared {
            compiled,
            query,
            keys,
        }),
        diagnostics,
        text: combined,
    })
}

/// The query term with its location replaced by the cell atom, and that atom.
fn choose_query(
    file: &ast::SourceFile,
    request: &EvalRequest,
) -> Result<(ast::Term, String), String> {
    let file_queries: Vec<&ast::Term> = file
        .items
        .iter()
        .filter_map(|item| match item {
            Item::Query(query) => Some(&query.atom),
            _ => None,
        })
        .collect();
    let mut query = match (&request.query, file_queries.as_slice()) {
        (Some(text), _) => parse_atom(text)?,
        (None, []) => parse_atom(DEFAULT_QUERY)?,
        (None, [query]) => (*query).clone(),
        (None, many) => {
            return Err(format!(
                "the file has {} queries; choose the one to evaluate with --query",
                many.len()
            ))
        }
    };
    let printed = print_term(&query);
    let cell_atom = match query.args().first().map(|arg| &arg.kind) {
        Some(TermKind::Var(name)) => {
            let name = name.clone();
            substitute_var(&mut query, &name, CELL_ATOM);
            CELL_ATOM.to_string()
        }
        Some(TermKind::Atom(atom)) => atom.clone(),
        _ => {
            return Err(format!(
                "the query `{printed}` needs the location as its first argument (a variable such as X, or an atom)"
            ))
        }
    };
    Ok((query, cell_atom))
}

fn substitute_var(term: &mut ast::Term, name: &str, atom: &str) {
    match &mut term.kind {
        TermKind::Var(var) if var == name => term.kind = TermKind::Atom(atom.to_string()),
        TermKind::Compound(_, args) | TermKind::Set(args) | TermKind::List(args, None) => args
            .iter_mut()
            .for_each(|arg| substitute_var(arg, name, atom)),
        TermKind::List(items, Some(tail)) => {
            items
                .iter_mut()
                .for_each(|item| substitute_var(item, name, atom));
            substitute_var(tail, name, atom);
        }
        TermKind::BinOp(_, lhs, rhs) => {
            substitute_var(lhs, name, atom);
            substitute_var(rhs, name, atom);
        }
        TermKind::Neg(inner) => substitute_var(inner, name, atom),
        _ => {}
    }
}

/// A short text of a term for messages (atoms, variables, compounds; other terms as `_`).
fn print_term(term: &ast::Term) -> String {
    match &term.kind {
        TermKind::Var(name) | TermKind::Atom(name) => name.clone(),
        TermKind::Int(value) => value.to_string(),
        TermKind::Float(value) => value.to_string(),
        TermKind::Compound(name, args) => {
            let args: Vec<String> = args.iter().map(print_term).collect();
            format!("{name}({})", args.join(", "))
        }
        _ => "_".to_string(),
    }
}

/// The relations the circuit reads; an input at another location than the cell, or of a relation that
/// no StaR Map computes, is an error.
fn relation_keys(compiled: &CompiledProgram, cell_atom: &str) -> Result<Vec<RelationKey>, String> {
    let mut keys = BTreeSet::new();
    for input in &compiled.inputs {
        let call = format!("{}({})", input.relation, input.args.join(", "));
        let relation = Relation::from_name(&input.relation)
            .ok_or_else(|| format!("`{call}` is not a relation a StaR Map computes"))?;
        let [location, tag] = input.args.as_slice() else {
            return Err(format!("`{call}` needs a location and a tag"));
        };
        if location != cell_atom {
            return Err(format!(
                "`{call}` reads the map at `{location}`, but a landscape is evaluated at the cell `{cell_atom}` (the query's first argument)"
            ));
        }
        keys.insert(RelationKey {
            relation,
            tag: tag.clone(),
        });
    }
    Ok(keys.into_iter().collect())
}

/// Replaces the file's clauses whose head predicate a set clause defines by the set clauses; returns the
/// text that all spans now refer to.
fn apply_set_clauses(
    file: &mut ast::SourceFile,
    text: &str,
    set_clauses: &[String],
    diagnostics: &mut Vec<Diagnostic>,
) -> Result<String, String> {
    let mut combined = text.to_string();
    let mut new_items = Vec::new();
    for set in set_clauses {
        combined.push('\n');
        let offset = combined.len();
        combined.push_str(set);
        let padded = format!("{}{set}", " ".repeat(offset));
        let (parsed, set_diagnostics) = coco_grammar::parse(&padded);
        if has_errors(&set_diagnostics) {
            diagnostics.extend(set_diagnostics);
            continue;
        }
        match parsed.items.as_slice() {
            [Item::Clause(_)] => new_items.extend(parsed.items),
            _ => return Err(format!("--set `{set}` must be exactly one clause")),
        }
    }
    let replaced: BTreeSet<(String, usize)> = new_items.iter().flat_map(head_keys).collect();
    file.items
        .retain(|item| head_keys(item).iter().all(|key| !replaced.contains(key)));
    file.items.extend(new_items);
    Ok(combined)
}

/// The predicates a clause item defines (several for an annotated disjunction).
fn head_keys(item: &Item) -> Vec<(String, usize)> {
    let Item::Clause(clause) = item else {
        return Vec::new();
    };
    let atoms: Vec<&ast::Term> = match &clause.head {
        Head::Atom { atom, .. } | Head::Distribution { atom, .. } => vec![atom],
        Head::Disjunction(choices) => choices.iter().map(|choice| &choice.atom).collect(),
    };
    atoms
        .into_iter()
        .filter_map(|atom| atom.functor())
        .map(|(name, arity)| (name.to_string(), arity))
        .collect()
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
    let n_cells = star_map.grid.n_cells();
    let mut columns = Vec::with_capacity(prepared.compiled.inputs.len());
    for input in &prepared.compiled.inputs {
        let key = RelationKey {
            relation: Relation::from_name(&input.relation).unwrap_or(Relation::Over),
            tag: input.args.get(1).cloned().unwrap_or_default(),
        };
        let layer = star_map.layer(&key).ok_or_else(|| {
            format!("the StaR Map has no layer for `{key}`; build it for this program")
        })?;
        columns.push(match input.stat {
            InputStat::Probability | InputStat::Mean => layer.mean.clone(),
            InputStat::Sigma => layer.sigma(min_sigma),
        });
    }
    let table = InputTable::new(n_cells, columns).map_err(|error| error.to_string())?;
    let tape = Tape::new(&prepared.compiled.circuit);
    let roots = batch::evaluate_batch(&tape, &table).map_err(|error| error.to_string())?;
    let mut root_values = vec![0.0; roots.len()];
    let mut values = Vec::with_capacity(n_cells);
    for cell in 0..n_cells {
        for (value, root) in root_values.iter_mut().zip(&roots) {
            *value = root.get(cell).copied().unwrap_or(f64::NAN);
        }
        let probability = prepared.compiled.probabilities(&root_values);
        values.push(probability.first().copied().unwrap_or(f64::NAN));
    }
    Ok(values)
}

#[cfg(test)]
mod tests;
