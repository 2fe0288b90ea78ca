//! Answering queries at one point: `coco query` and the REPL.
//!
//! The sources (the file, `--query` and `--evidence` values, REPL lines) go through the compiler's driver
//! (as for `coco check`), then the checked program is compiled for its queries, and the circuit is
//! evaluated once through the batch kernel. A program whose builtins
//! read a map (`over/2`, `distance/2`) has per-cell inputs and no value at a single point without one: that
//! is a diagnostic pointing at the query, and `coco eval --map` is the way to evaluate it.

use crate::batch;
use coco_compiler::sort_diagnostics;
use coco_compiler::{Checked, FrontConfig};
use coco_compiler::{CompileConfig, CompiledProgram};
use coco_compiler::{Scaled, Tape};
use coco_grammar::diagnostic::has_errors;
use coco_grammar::{Code, Diagnostic, SourceMap, Span};

/// How to answer: the Monte Carlo fallback's draws and seed (defaults: 10,000 and 0). The queries and
/// evidence are sources of their own ([`coco_compiler::Flags`]).
#[derive(Clone, Debug, Default)]
pub struct QueryRequest {
    pub samples: Option<usize>,
    pub seed: Option<u64>,
    /// The circuit's node budget (default: the compiler's, 25 million).
    pub node_budget: Option<usize>,
    /// Grounding limits, the memory budget among them (default: the compiler's fixed defaults).
    pub limits: Option<coco_compiler::Limits>,
    /// Stops the compilation early with E0413 once set (the REPL's Ctrl-C); never set by default.
    pub cancel: coco_compiler::Cancel,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Answer {
    pub atom: String,
    pub probability: f64,
    /// `Some(n)` when the probability is a Monte Carlo estimate from n draws.
    pub estimate_samples: Option<usize>,
}

/// A probability as `coco query` and the REPL print it: 12 decimals from 1e-6 up (`0.500000000000`), and
/// below that 12 significant digits in exponent form without trailing zeros (`1.18e-24`), so that a tiny
/// probability is never shown as 0.
pub fn format_probability(probability: f64) -> String {
    if probability == 0.0 || probability.abs() >= 1e-6 || !probability.is_finite() {
        return format!("{probability:.12}");
    }
    let text = format!("{probability:.11e}");
    match text.split_once('e') {
        Some((mantissa, exponent)) => {
            let mantissa = mantissa.trim_end_matches('0').trim_end_matches('.');
            format!("{mantissa}e{exponent}")
        }
        None => text,
    }
}

impl std::fmt::Display for Answer {
    /// `atom: probability` ([`format_probability`]), with `(Monte Carlo estimate, N draws)` for an
    /// estimate: the line `coco query` and the REPL print.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}: {}", self.atom, format_probability(self.probability))?;
        if let Some(n) = self.estimate_samples {
            write!(f, " (Monte Carlo estimate, {n} draws)")?;
        }
        Ok(())
    }
}

/// Analyses the sources through the driver and compiles the checked program for its queries. The program
/// is `None` when a diagnostic is an error.
pub fn compile(
    sources: &SourceMap,
    request: &QueryRequest,
) -> (Option<CompiledProgram>, Vec<Diagnostic>) {
    let analysis = coco_compiler::analyse(sources, &FrontConfig::default());
    let (checked, mut diagnostics) = analysis.into_checked();
    let Some(checked) = checked else {
        return (None, diagnostics);
    };
    let config = CompileConfig {
        samples: request.samples,
        seed: request.seed,
        node_budget: request.node_budget,
        limits: request.limits,
        cancel: request.cancel.clone(),
        ..CompileConfig::default()
    };
    let (compiled, compile_diagnostics) = compile_with_large_stack(&checked, &config);
    diagnostics.extend(compile_diagnostics);
    sort_diagnostics(&mut diagnostics);
    let compiled = compiled.filter(|_| !has_errors(&diagnostics));
    (compiled, diagnostics)
}

/// Stack for grounding and knowledge compilation: both recurse along derivations and branchings, which
/// a long chain of facts makes deep.
const COMPILE_STACK_BYTES: usize = 512 << 20;

/// Runs the driver's compilation on a thread with a large stack (the compiler itself has no threads).
pub fn compile_with_large_stack(
    checked: &Checked,
    config: &CompileConfig,
) -> (Option<CompiledProgram>, Vec<Diagnostic>) {
    std::thread::scope(|scope| {
        let worker = std::thread::Builder::new()
            .name("coco-compile".to_string())
            .stack_size(COMPILE_STACK_BYTES)
            .spawn_scoped(scope, || coco_compiler::compile(checked, config));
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
            format!("`{}({})` is read from a map", input.relation.name(), input.args.join(",")),
        )
        .with_label("this query needs a map to be evaluated")
        .with_help("evaluate it over a map with `coco eval FILE --map MAP`, or define the relation in the program");
        return Err(Box::new(diagnostic));
    }
    let tape = batch::Plan::new(&compiled.circuit);
    let internal = |error: batch::BatchError| {
        let message = format!("internal error: {error}, please report");
        Box::new(Diagnostic::new(Code::Internal, Span::default(), message))
    };
    let impossible = || {
        Box::new(
            Diagnostic::new(
                Code::ImpossibleEvidence,
                Span::default(),
                "the evidence has probability 0",
            )
            .with_help(
                "no possible world agrees with all evidence; check the evidence atoms and their values",
            ),
        )
    };
    let Some(samples) = &compiled.samples else {
        // Exact answers: scaled arithmetic on the scalar tape, so that evidence of probability 1e-330
        // still conditions exactly (the batch plan is plain f64).
        let roots = Tape::new(&compiled.circuit).evaluate_point_scaled(&[]);
        let evidence = compiled.evidence_root.map_or(Scaled::ONE, |root| {
            roots.get(root).copied().unwrap_or(Scaled::ZERO)
        });
        if evidence.is_zero() || evidence.to_f64() < 0.0 {
            return Err(impossible());
        }
        return Ok(compiled
            .queries
            .iter()
            .map(|query| {
                let joint = roots.get(query.root).copied().unwrap_or(Scaled::ZERO);
                Answer {
                    atom: query.text.clone(),
                    probability: joint.ratio(evidence).clamp(0.0, 1.0),
                    estimate_samples: None,
                }
            })
            .collect());
    };
    // The draws of the sampled comparisons are evaluated like cells; the estimate is their mean.
    let table =
        batch::InputTable::new(samples.n_samples, samples.columns.clone()).map_err(internal)?;
    let per_draw = batch::evaluate_batch(&tape, &table).map_err(internal)?;
    let values: Vec<f64> = per_draw
        .iter()
        .map(|root| root.iter().sum::<f64>() / samples.n_samples.max(1) as f64)
        .collect();
    let estimate_samples = Some(samples.n_samples);
    if compiled.evidence_root.is_some() && compiled.evidence_probability(&values) <= 0.0 {
        return Err(impossible());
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
