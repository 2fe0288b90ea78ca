//! Answering queries at one point: `coco query` and the REPL.
//!
//! The file is parsed and checked (as `coco check` does), then grounded and compiled for its queries (or
//! the ones given), and the circuit is evaluated once through the batch kernel. A program whose builtins
//! read a map (`over/2`, `distance/2`) has per-cell inputs and no value at a single point without one: that
//! is a diagnostic pointing at the query, and `coco eval --map` is the way to evaluate it.

use crate::batch;
use crate::pipeline::{self, CheckConfig};
use coco_compiler::circuit::Tape;
use coco_compiler::inference::{self, CompiledProgram, InferenceConfig};
use coco_grammar::ast::{self, Head, Item};
use coco_grammar::diagnostic::has_errors;
use coco_grammar::{Code, Diagnostic, Span};

/// What to answer: extra queries and evidence as source text (`burglary`, `calls(john)`).
#[derive(Clone, Debug, Default)]
pub struct QueryRequest {
    pub queries: Vec<String>,
    pub evidence: Vec<(String, bool)>,
    /// Draws and seed of the Monte Carlo fallback (defaults: 10,000 and 0).
    pub samples: Option<usize>,
    pub seed: Option<u64>,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Answer {
    pub atom: String,
    pub probability: f64,
    /// `Some(n)` when the probability is a Monte Carlo estimate from n draws.
    pub estimate_samples: Option<usize>,
}

impl std::fmt::Display for Answer {
    /// `atom: probability` at 12 decimals, with `(Monte Carlo estimate, N draws)` for an estimate: the line
    /// `coco query` and the REPL print.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}: {:.12}", self.atom, self.probability)?;
        if let Some(n) = self.estimate_samples {
            write!(f, " (Monte Carlo estimate, {n} draws)")?;
        }
        Ok(())
    }
}

/// Parses `text` as one atom (a query or evidence given on the command line).
pub fn parse_atom(text: &str) -> Result<ast::Term, String> {
    let (file, diagnostics) = coco_grammar::parse(&format!("{text}."));
    if let Some(diagnostic) = diagnostics.first() {
        return Err(format!(
            "cannot read `{text}` as an atom: {}",
            diagnostic.message
        ));
    }
    match file.items.as_slice() {
        [Item::Clause(ast::Clause {
            head: Head::Atom { prob: None, atom },
            body: None,
            ..
        })] => Ok(atom.clone()),
        _ => Err(format!("`{text}` is not an atom")),
    }
}

/// Parses, checks and compiles a file for the request. Diagnostics are in the file's coordinates; `Err`
/// is a problem with the request itself (an unreadable query).
pub fn compile(
    text: &str,
    request: &QueryRequest,
) -> Result<(Option<CompiledProgram>, Vec<Diagnostic>), String> {
    let queries = request
        .queries
        .iter()
        .map(|q| parse_atom(q))
        .collect::<Result<Vec<_>, _>>()?;
    let evidence = request
        .evidence
        .iter()
        .map(|(atom, value)| parse_atom(atom).map(|atom| (atom, *value)))
        .collect::<Result<Vec<_>, _>>()?;
    let (file, mut diagnostics) = pipeline::parse_and_check(text, &CheckConfig::default());
    if has_errors(&diagnostics) {
        return Ok((None, diagnostics));
    }
    let config = InferenceConfig {
        queries,
        evidence,
        limits: None,
        samples: request.samples,
        seed: request.seed,
    };
    let (compiled, inference_diagnostics) = compile_with_large_stack(&file, &config);
    diagnostics.extend(inference_diagnostics);
    pipeline::sort_diagnostics(&mut diagnostics);
    Ok((compiled, diagnostics))
}

/// Stack for grounding and knowledge compilation: both recurse along derivations and branchings, which
/// a long chain of facts makes deep.
const COMPILE_STACK_BYTES: usize = 512 << 20;

/// Runs the compiler on a thread with a large stack (the compiler itself has no threads).
pub fn compile_with_large_stack(
    file: &ast::SourceFile,
    config: &InferenceConfig,
) -> (Option<CompiledProgram>, Vec<Diagnostic>) {
    let kinds = coco_compiler::stdlib::builtin_kinds();
    std::thread::scope(|scope| {
        let worker = std::thread::Builder::new()
            .name("coco-compile".to_string())
            .stack_size(COMPILE_STACK_BYTES)
            .spawn_scoped(scope, || inference::compile(file, &kinds, config));
        match worker.map(|handle| handle.join()) {
            Ok(Ok(result)) => result,
            _ => (
                None,
                vec![Diagnostic::new(
                    Code::Internal,
                    Span::default(),
                    "internal error: the compiler thread failed, please report",
                )],
            ),
        }
    })
}

/// Evaluates a compiled program at one point; a program that needs map inputs or has impossible
/// evidence gets a diagnostic instead.
pub fn answer(compiled: &CompiledProgram) -> Result<Vec<Answer>, Box<Diagnostic>> {
    if let Some(input) = compiled.inputs.first() {
        let span = compiled.queries.first().map_or(Span::default(), |q| q.span);
        let diagnostic = Diagnostic::new(
            Code::NonGroundQuery,
            span,
            format!("`{}({})` is read from a map", input.relation, input.args.join(",")),
        )
        .with_label("this query needs a map to be evaluated")
        .with_help("evaluate it over a map with `coco eval FILE --map MAP`, or define the relation in the program");
        return Err(Box::new(diagnostic));
    }
    let tape = Tape::new(&compiled.circuit);
    let internal = |error: batch::BatchError| {
        let message = format!("internal error: {error}, please report");
        Box::new(Diagnostic::new(Code::Internal, Span::default(), message))
    };
    let values = match &compiled.samples {
        None => batch::eval_one(&tape, &[]).map_err(internal)?,
        // The draws of the sampled comparisons are evaluated like cells; the estimate is their mean.
        Some(samples) => {
            let table = batch::InputTable::new(samples.n_samples, samples.columns.clone())
                .map_err(internal)?;
            let per_draw = batch::evaluate_batch(&tape, &table).map_err(internal)?;
            per_draw
                .iter()
                .map(|root| root.iter().sum::<f64>() / samples.n_samples.max(1) as f64)
                .collect()
        }
    };
    let estimate_samples = compiled.samples.as_ref().map(|samples| samples.n_samples);
    if compiled.evidence_root.is_some() && compiled.evidence_probability(&values) <= 0.0 {
        let diagnostic = Diagnostic::new(
            Code::ImpossibleEvidence,
            Span::default(),
            "the evidence has probability 0",
        )
        .with_help(
            "no possible world agrees with all evidence; check the evidence atoms and their values",
        );
        return Err(Box::new(diagnostic));
    }
    let probabilities = compiled.probabilities(&values);
    Ok(compiled
        .queries
        .iter()
        .zip(probabilities)
        .map(|(query, probability)| Answer {
            atom: query.text.clone(),
            probability,
            estimate_samples: estimate_samples.filter(|_| query.estimated),
        })
        .collect())
}
