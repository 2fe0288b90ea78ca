//! Exact inference, front to back: lower the checked AST, ground it for the queries and evidence, build the
//! propositional formulas, compile them into one smooth d-DNNF circuit.
//!
//! The result, [`CompiledProgram`], holds the circuit with one root per query instance (the query conjoined
//! with the evidence) and one for the evidence alone, so `P(q | e) = root_q / root_e`. Leaves whose weights
//! come from spatial builtins read per-cell inputs ([`InputSpec`]); the same compiled program serves one
//! point (`coco query`) and a whole grid (`coco eval`).

mod artifact;
pub(crate) mod bdd;
mod continuous;
mod draws_text;
mod fixpoint;
mod formula;
mod montecarlo;
mod scc;

pub use montecarlo::{
    DrawTerm, SampleSpec, SampleTable, SampledComparison, SampledDist, SampledVar,
};

use crate::circuit::Circuit;
use crate::ground::lower::{LoweredClause, Lowerer};
use crate::ground::term::Interner;
use crate::ground::{self, BuiltinKind, GroundInput, GroundProgram, InputSpec, Limits};
use crate::logic::FormulaArena;
use coco_grammar::ast::{self, Item};
use coco_grammar::{Code, Diagnostic, Span};
use std::collections::BTreeMap;

/// One query instance of the compiled program.
#[derive(Clone, Debug, PartialEq)]
pub struct CompiledQuery {
    /// The ground atom as ProbLog prints it: `constitution(x,z)`.
    pub text: String,
    /// The circuit root of `query AND evidence`.
    pub root: usize,
    /// Span of the `query` directive (or of the command-line query: empty).
    pub span: Span,
    /// True when the probability depends on a sampled comparison (a Monte Carlo estimate); false when it
    /// is exact even though other queries of the program are estimated.
    pub estimated: bool,
}

#[derive(Clone, Debug)]
pub struct CompiledProgram {
    pub circuit: Circuit,
    pub queries: Vec<CompiledQuery>,
    /// The circuit root of the evidence alone; `None` without evidence.
    pub evidence_root: Option<usize>,
    /// The per-cell inputs, in input-column order.
    pub inputs: Vec<InputSpec>,
    /// Text dump of the relevant ground program (`coco emit --stage ground`).
    pub ground_text: String,
    /// The draws of the Monte Carlo fallback, when some comparison has no exact form: their 0/1 columns
    /// follow the map inputs, and the answer is the mean over draws (an estimate).
    pub samples: Option<SampleTable>,
}

/// Extra queries and evidence (from the command line), and limits.
#[derive(Clone, Debug, Default)]
pub struct CompileConfig {
    /// When non-empty, these replace the file's `query/1` directives.
    pub queries: Vec<ast::Term>,
    /// Added to (and overriding, per atom) the file's evidence.
    pub evidence: Vec<(ast::Term, bool)>,
    pub limits: Option<Limits>,
    /// Draws of the Monte Carlo fallback (default 10,000) and its seed (default 0).
    pub samples: Option<usize>,
    pub seed: Option<u64>,
    /// Nodes the compilation may build (each cyclic component's decision diagrams, and the circuit, whose
    /// nodes count [`CIRCUIT_NODE_WEIGHT`] each); default [`DEFAULT_NODE_BUDGET`]. Past it, compilation stops with an error naming the largest
    /// predicates instead of running out of memory.
    pub node_budget: Option<usize>,
    /// Set from outside to stop grounding and compilation early, with E0413 (`cancel.rs`).
    pub cancel: crate::Cancel,
}

impl CompileConfig {
    /// The node budget of this run: the configured one (at least 16) or the default.
    fn effective_node_budget(&self) -> usize {
        self.node_budget.unwrap_or(DEFAULT_NODE_BUDGET).max(16)
    }
}

impl CompiledProgram {
    /// The probability of the evidence (1 without evidence).
    pub fn evidence_probability(&self, root_values: &[f64]) -> f64 {
        self.evidence_root
            .and_then(|root| root_values.get(root).copied())
            .unwrap_or(1.0)
    }

    /// Probabilities of every query from the circuit's root values (evidence divided out).
    pub fn probabilities(&self, root_values: &[f64]) -> Vec<f64> {
        let evidence = self
            .evidence_root
            .and_then(|root| root_values.get(root).copied())
            .unwrap_or(1.0);
        self.queries
            .iter()
            .map(|query| {
                let joint = root_values.get(query.root).copied().unwrap_or(0.0);
                if evidence > 0.0 {
                    (joint / evidence).clamp(0.0, 1.0)
                } else {
                    f64::NAN
                }
            })
            .collect()
    }
}

/// Grounds and compiles a program (its stdlib declarations passed in `builtins`). Diagnostics are returned
/// either way; the program is `None` when an error prevents a correct result.
pub fn compile(
    file: &ast::SourceFile,
    builtins: &BTreeMap<(String, usize), BuiltinKind>,
    config: &CompileConfig,
) -> (Option<CompiledProgram>, Vec<Diagnostic>) {
    let (program, mut diagnostics) = ground_file(file, builtins, config);
    let Some(program) = program else {
        return (None, diagnostics);
    };
    let sampling = continuous::SamplingConfig {
        n_samples: config.samples.unwrap_or(DEFAULT_SAMPLES).max(1),
        seed: config.seed.unwrap_or(0),
        first_input: program.inputs.len() as u32,
    };
    let node_budget = config.effective_node_budget();
    let compiled = compile_ground(
        &program,
        sampling,
        node_budget,
        &config.cancel,
        &mut diagnostics,
    )
    .map(|compiled| CompiledProgram {
        ground_text: program.dump(),
        ..compiled
    });
    (compiled, diagnostics)
}

/// The relevant ground program of a checked file, for its queries (or `config.queries`) and evidence
/// (with `config.evidence`): lowering, the instances of queries given by rules, grounding. Shared by
/// exact inference and the world modes (`worlds.rs`). `None` when an error prevents a correct result.
pub(crate) fn ground_file(
    file: &ast::SourceFile,
    builtins: &BTreeMap<(String, usize), BuiltinKind>,
    config: &CompileConfig,
) -> (Option<GroundProgram>, Vec<Diagnostic>) {
    let mut interner = Interner::default();
    let mut lowerer = Lowerer {
        interner: &mut interner,
    };
    let mut clauses: Vec<LoweredClause> = Vec::new();
    let mut queries = Vec::new();
    // Queries given by rules: (position among the queries, the `'$query'(Q)` term, negated).
    let mut rule_queries = Vec::new();
    let mut evidence: Vec<(ground::term::T, bool, Span)> = Vec::new();
    // Evidence given by rules: the `'$evidence'(E)` term, where, and the value.
    let mut rule_evidence = Vec::new();
    for item in &file.items {
        match item {
            Item::Clause(clause) => clauses.push(lowerer.clause(clause)),
            Item::Query(query) if config.queries.is_empty() && query.rule => {
                let rule_head = ast::Term::new(
                    ast::TermKind::Compound(
                        ast::QUERY_RULE_HEAD.to_string(),
                        vec![query.written()],
                    ),
                    query.span,
                );
                let (term, _) = lowerer.standalone(&rule_head);
                rule_queries.push((queries.len(), term, query.span, query.negated));
            }
            Item::Query(query) if config.queries.is_empty() => {
                let (term, _) = lowerer.standalone(&query.atom);
                queries.push(ground::QueryInput {
                    term,
                    span: query.span,
                    negated: query.negated,
                });
            }
            Item::Evidence(item) if item.rule => {
                let (term, _) = lowerer.standalone(&item.rule_head());
                rule_evidence.push((term, item.span, item.value));
            }
            Item::Evidence(item) => {
                let (term, _) = lowerer.standalone(&item.atom);
                evidence.push((term, item.value, item.span));
            }
            _ => {}
        }
    }
    for query in &config.queries {
        let (term, _) = lowerer.standalone(query);
        queries.push(ground::QueryInput {
            term,
            span: query.span,
            negated: false,
        });
    }
    for (atom, value) in &config.evidence {
        let (term, _) = lowerer.standalone(atom);
        evidence.retain(|(existing, _, _)| *existing != term);
        evidence.push((term, *value, atom.span));
    }
    let from_config = evidence.len() - config.evidence.len().min(evidence.len());
    let limits = config.limits.unwrap_or_default();
    if !rule_queries.is_empty() || !rule_evidence.is_empty() {
        // One grounding finds the instances of both: the query rules first, then the evidence rules
        // (at positions past the queries, appended in order).
        let mut rules = rule_queries.clone();
        rules.extend(
            rule_evidence
                .iter()
                .map(|(term, span, _)| (usize::MAX, term.clone(), *span, false)),
        );
        match rule_query_instances(
            &clauses,
            builtins,
            limits,
            config.effective_node_budget(),
            &config.cancel,
            &rules,
            interner,
        ) {
            Ok((mut instances, kept)) => {
                interner = kept;
                let evidence_instances = instances.split_off(rule_queries.len());
                for ((_, expanded), (_, _, value)) in
                    evidence_instances.into_iter().zip(&rule_evidence)
                {
                    for instance in expanded {
                        // The command line's evidence on the same atom wins, as over a fact.
                        let overridden = evidence
                            .get(from_config..)
                            .is_some_and(|flags| flags.iter().any(|e| e.0 == instance.term));
                        if !overridden {
                            evidence.push((instance.term, *value, instance.span));
                        }
                    }
                }
                // Inserted from the back, so the earlier positions stay right.
                for (position, expanded) in instances.into_iter().rev() {
                    queries.splice(position..position, expanded);
                }
            }
            Err(errors) => return (None, errors),
        }
    }
    let mut diagnostics = Vec::new();
    for (term, _, span) in &evidence {
        if !term.is_ground() {
            diagnostics.push(
                Diagnostic::new(
                    Code::NonGroundQuery,
                    *span,
                    "evidence must be a ground atom",
                )
                .with_label("has a variable"),
            );
        }
    }
    if !diagnostics.is_empty() {
        return (None, diagnostics);
    }
    let input = GroundInput {
        clauses: &clauses,
        builtins,
        queries,
        evidence,
        limits,
        node_budget: config.effective_node_budget(),
        cancel: config.cancel.clone(),
    };
    let (program, ground_diagnostics) = ground::ground(&input, interner);
    diagnostics.extend(ground_diagnostics);
    if coco_grammar::diagnostic::has_errors(&diagnostics) {
        return (None, diagnostics);
    }
    (program, diagnostics)
}

/// The queries that rules give: every instance of `'$query'(Q)` that grounding finds possible (ProbLog
/// queries them whatever their probability), as ground queries sorted by their text, each at the
/// position of its rule among the queries. Errors of that grounding are returned as they are.
#[allow(clippy::type_complexity)]
fn rule_query_instances(
    clauses: &[LoweredClause],
    builtins: &BTreeMap<(String, usize), BuiltinKind>,
    limits: Limits,
    node_budget: usize,
    cancel: &crate::Cancel,
    rule_queries: &[(usize, ground::term::T, Span, bool)],
    interner: Interner,
) -> Result<(Vec<(usize, Vec<ground::QueryInput>)>, Interner), Vec<Diagnostic>> {
    let input = GroundInput {
        clauses,
        builtins,
        queries: rule_queries
            .iter()
            .map(|(_, term, span, _)| ground::QueryInput {
                term: term.clone(),
                span: *span,
                negated: false,
            })
            .collect(),
        evidence: Vec::new(),
        limits,
        node_budget,
        cancel: cancel.clone(),
    };
    let (program, diagnostics) = ground::ground(&input, interner);
    let Some(program) = program else {
        return Err(diagnostics);
    };
    if coco_grammar::diagnostic::has_errors(&diagnostics) {
        return Err(diagnostics);
    }
    let mut out = Vec::new();
    for ((position, _, span, negated), result) in rule_queries.iter().zip(&program.queries) {
        let mut instances: Vec<(String, ground::term::T)> = result
            .answers
            .iter()
            .filter_map(|&atom| program.atoms.get(atom as usize))
            .filter_map(|term| term.args().first().cloned())
            .filter_map(|written| {
                // The rule's head holds the query as written: strip the `\+` of a negated one.
                let atom = if *negated {
                    written.args().first().cloned()?
                } else {
                    written
                };
                atom.is_ground()
                    .then(|| (ground::term::term_text(&program.interner, &atom), atom))
            })
            .collect();
        instances.sort_by(|a, b| a.0.cmp(&b.0));
        instances.dedup_by(|a, b| a.0 == b.0);
        let expanded = instances
            .into_iter()
            .map(|(_, term)| ground::QueryInput {
                term,
                span: *span,
                negated: *negated,
            })
            .collect();
        out.push((*position, expanded));
    }
    Ok((out, program.interner))
}

/// The variables that read a sample column (inputs from `first_input` on), when there are samples.
fn arena_sampled_vars(
    arena: &FormulaArena,
    first_input: u32,
    sampling: bool,
) -> std::collections::BTreeSet<crate::logic::VarId> {
    if !sampling {
        return std::collections::BTreeSet::new();
    }
    arena
        .vars()
        .iter()
        .enumerate()
        .filter(|(_, var)| {
            var.weights.iter().any(|weight| {
                weight
                    .max_input()
                    .is_some_and(|input| input.0 >= first_input)
            })
        })
        .map(|(idx, _)| crate::logic::VarId(idx as u32))
        .collect()
}

/// Whether the formula mentions any of the variables.
fn mentions_any(
    arena: &FormulaArena,
    root: crate::logic::FormulaId,
    vars: &std::collections::BTreeSet<crate::logic::VarId>,
) -> bool {
    use crate::logic::Formula;
    if vars.is_empty() {
        return false;
    }
    let mut stack = vec![root];
    let mut seen = std::collections::HashSet::new();
    while let Some(id) = stack.pop() {
        if !seen.insert(id) {
            continue;
        }
        match arena.formula(id) {
            Formula::Value(var, _) if vars.contains(var) => return true,
            Formula::Not(child) => stack.push(*child),
            Formula::And(children) | Formula::Or(children) => {
                stack.extend(children.iter().copied())
            }
            _ => {}
        }
    }
    false
}

/// Nodes a compilation may build when the caller does not say: about 2.5 GB of decision diagrams, far
/// more than any program that finishes in minutes needs (the 6 x 6 grid reliability takes 19 million).
pub const DEFAULT_NODE_BUDGET: usize = 25_000_000;

/// What one circuit node weighs against the node budget, in decision-diagram nodes: its memory while the
/// knowledge compiler builds it (the node, its hash-consing key, the compiler's memo entries and
/// conditioned residual formulas: 0.84-1.14 KB a node measured, docs/notes/inference.md) over a live
/// diagram node's (a triple, its unique-table entry and a share of the computed table: about 110 bytes,
/// what the command line's default budget assumes). So the circuit may have a tenth of the budget's nodes,
/// and a circuit too big for the memory stops with E0411 before the machine runs out of it.
pub const CIRCUIT_NODE_WEIGHT: usize = 10;

/// Draws of the Monte Carlo fallback when the caller does not say.
pub const DEFAULT_SAMPLES: usize = 10_000;

fn compile_ground(
    program: &GroundProgram,
    sampling: continuous::SamplingConfig,
    node_budget: usize,
    cancel: &crate::Cancel,
    diagnostics: &mut Vec<Diagnostic>,
) -> Option<CompiledProgram> {
    let mut arena = FormulaArena::new();
    let continuous = continuous::build(program, &mut arena, sampling);
    let span_of = |id: u32| {
        program
            .comparisons
            .get(id as usize)
            .map_or(Span::default(), |(_, span)| *span)
    };
    for (id, reason) in &continuous.inexact {
        let mut diagnostic =
            Diagnostic::new(Code::MonteCarloEstimate, span_of(*id), "comparison has no exact form: its probability is estimated")
                .with_label(reason.clone())
                .with_note(format!(
                    "estimated from {} seeded draws (seed {}); exact inference handles one random variable against constants, and linear combinations of independent normals",
                    sampling.n_samples, sampling.seed
                ));
        if let Some(error) = &continuous.sampling_error {
            diagnostic = diagnostic
                .with_severity(coco_grammar::Severity::Error)
                .with_help(format!("it cannot be sampled either: {error}"));
        }
        diagnostics.push(diagnostic);
    }
    if continuous.sampling_error.is_some() {
        return None;
    }
    if continuous.samples.is_some() && !program.inputs.is_empty() {
        let span = continuous
            .inexact
            .first()
            .map_or(Span::default(), |(id, _)| span_of(*id));
        diagnostics.push(
            Diagnostic::new(
                Code::MonteCarloEstimate,
                span,
                "sampling a comparison over a map is not supported yet",
            )
            .with_severity(coco_grammar::Severity::Error)
            .with_help("rewrite the comparison as one random variable against a constant"),
        );
        return None;
    }
    let mut continuous = continuous;
    let samples = continuous.samples.take();
    // The variables whose weights are draws of the Monte Carlo fallback.
    let first_sample_input = sampling.first_input;
    let sampled_vars: std::collections::BTreeSet<crate::logic::VarId> =
        arena_sampled_vars(&arena, first_sample_input, samples.is_some());
    let mut builder = formula::FormulaBuilder::new(program, arena, continuous, node_budget);
    builder.cancel = cancel.clone();
    // Exactness per query: a formula is first built with the exact forms of the comparisons that are only
    // sampled because they share a random variable with an inexact one; only when it still needs a draw
    // (an inexact comparison) is it rebuilt with every entangled comparison sampled, so the draws see the
    // shared variables jointly. Either form is a correct encoding, so roots may mix them.
    let try_exact = builder.continuous.has_entangled_exact_forms();
    let evidence_in_mode = |builder: &mut formula::FormulaBuilder<'_>| {
        let mut evidence_parts = Vec::new();
        for (atom, value, _) in &program.evidence {
            let formula = builder.atom(*atom);
            evidence_parts.push(if *value {
                formula
            } else {
                builder.arena.not(formula)
            });
        }
        builder.arena.and(evidence_parts)
    };
    builder.set_exact_mode(try_exact);
    let mut evidence_formula = evidence_in_mode(&mut builder);
    // Evidence that needs a draw is conditioned on jointly with every query: then all of them are sampled.
    let try_exact = try_exact && !mentions_any(&builder.arena, evidence_formula, &sampled_vars);
    builder.set_exact_mode(false);
    let sampled_evidence = evidence_in_mode(&mut builder);
    if !try_exact {
        evidence_formula = sampled_evidence;
    }
    let mut roots = Vec::new();
    let mut queries = Vec::new();
    for query in &program.queries {
        let derivable = query
            .answers
            .iter()
            .any(|atom| program.rules.contains_key(atom) || program.input_facts.contains_key(atom));
        if !derivable && !query.negated {
            diagnostics.push(
                Diagnostic::new(
                    Code::QueryMatchesNothing,
                    query.span,
                    "query has no derivation",
                )
                .with_label("its probability is 0")
                .with_help("check the spelling of the atom and that some clause can derive it"),
            );
        }
        let mut answers: Vec<(String, ground::AtomId)> = query
            .answers
            .iter()
            .map(|&atom| (query.instance_text(program, atom), atom))
            .collect();
        // Instances of one query in a stable order: by their text, as ProbLog prints them.
        answers.sort();
        answers.dedup();
        for (text, atom) in answers {
            let signed = |builder: &mut formula::FormulaBuilder<'_>| {
                let formula = builder.atom(atom);
                if query.negated {
                    builder.arena.not(formula)
                } else {
                    formula
                }
            };
            builder.set_exact_mode(try_exact);
            // An instance of an open query whose formula is false (a negation that fails once its
            // table is complete) has no derivation: ProbLog's grounding never lists it.
            if query.open && builder.atom(atom) == builder.arena.fls() {
                continue;
            }
            let formula = signed(&mut builder);
            let mut joint = builder.arena.and([formula, evidence_formula]);
            let mut estimated = mentions_any(&builder.arena, joint, &sampled_vars);
            if try_exact && estimated {
                builder.set_exact_mode(false);
                let formula = signed(&mut builder);
                joint = builder.arena.and([formula, sampled_evidence]);
                estimated = mentions_any(&builder.arena, joint, &sampled_vars);
            }
            queries.push(CompiledQuery {
                text,
                root: roots.len(),
                span: query.span,
                estimated,
            });
            roots.push(joint);
        }
    }
    let evidence_root = if program.evidence.is_empty() {
        None
    } else {
        roots.push(evidence_formula);
        Some(roots.len() - 1)
    };
    let query_span = program.queries.first().map_or(Span::default(), |q| q.span);
    if cancel.is_set() {
        diagnostics.push(crate::cancel::cancelled(query_span, "compilation"));
        return None;
    }
    if let Some(atoms) = &builder.over_budget {
        diagnostics.push(over_budget(
            program,
            atoms,
            node_budget,
            "its cyclic rules' least fixpoint",
        ));
        return None;
    }
    let solved = builder.solved_diagrams();
    let circuit_budget = (node_budget / CIRCUIT_NODE_WEIGHT).max(16);
    let compiled =
        crate::knowledge::to_ddnnf_solved(&builder.arena, &roots, circuit_budget, cancel, solved);
    let Some(circuit) = compiled.filter(|_| !cancel.is_set()) else {
        diagnostics.push(if cancel.is_set() {
            crate::cancel::cancelled(query_span, "compilation")
        } else {
            over_budget(program, &[], circuit_budget, "the circuit").with_note(format!(
                "a circuit node counts as {CIRCUIT_NODE_WEIGHT} nodes of the node budget ({node_budget}): \
                 it takes about {CIRCUIT_NODE_WEIGHT} times a decision-diagram node's memory"
            ))
        });
        return None;
    };
    Some(CompiledProgram {
        circuit,
        queries,
        evidence_root,
        inputs: program.inputs.clone(),
        // Filled in by `compile`: a subquery's compilation (`exact_point_values`) does not show it.
        ground_text: String::new(),
        samples,
    })
}

/// Exact inference of a ground program without per-cell inputs, random variables or comparisons, at
/// one point: the same compilation as [`compile`] and the scaled arithmetic `coco query` evaluates with
/// (`runtime/eval/src/query.rs`), so evidence of tiny probability still conditions exactly. Gives, per
/// compiled query instance (its text), the joint value with the evidence, and the evidence's value
/// (`Scaled::ONE` without evidence); `None` when compilation stopped (budget, cancel), with its
/// diagnostics. The grounder's `subquery/2,3,5` runs it on the part of the program it has grounded.
pub(crate) fn exact_point_values(
    program: &GroundProgram,
    node_budget: usize,
    cancel: &crate::Cancel,
    diagnostics: &mut Vec<Diagnostic>,
) -> Option<(
    Vec<(String, crate::circuit::Scaled)>,
    crate::circuit::Scaled,
)> {
    let sampling = continuous::SamplingConfig {
        n_samples: 1,
        seed: 0,
        first_input: 0,
    };
    let compiled = compile_ground(program, sampling, node_budget, cancel, diagnostics)?;
    let roots = crate::circuit::Tape::new(&compiled.circuit).evaluate_point_scaled(&[]);
    let value = |root: usize| {
        roots
            .get(root)
            .copied()
            .unwrap_or(crate::circuit::Scaled::ZERO)
    };
    let evidence = compiled
        .evidence_root
        .map_or(crate::circuit::Scaled::ONE, value);
    let joints = compiled
        .queries
        .iter()
        .map(|query| (query.text.clone(), value(query.root)))
        .collect();
    Some((joints, evidence))
}

/// The predicate (`name/arity`) of a ground atom's text.
fn predicate_of(text: &str) -> String {
    match text.split_once('(') {
        Some((name, args)) => {
            // Commas at nesting depth zero separate the arguments.
            let mut depth = 0usize;
            let mut arity = 1usize;
            for ch in args.chars() {
                match ch {
                    '(' | '[' => depth += 1,
                    ')' | ']' => depth = depth.saturating_sub(1),
                    ',' if depth == 0 => arity += 1,
                    _ => {}
                }
            }
            format!("{name}/{arity}")
        }
        None => format!("{text}/0"),
    }
}

/// The error for a compilation over its node budget: what went over, and the predicates with the most
/// ground rules (those of the cyclic component first, when it was one).
fn over_budget(
    program: &GroundProgram,
    component: &[ground::AtomId],
    node_budget: usize,
    what: &str,
) -> Diagnostic {
    let mut rules_per_predicate: BTreeMap<String, usize> = BTreeMap::new();
    let atoms: Vec<ground::AtomId> = if component.is_empty() {
        program.rules.keys().copied().collect()
    } else {
        component.to_vec()
    };
    for atom in atoms {
        let n_rules = program.rules.get(&atom).map_or(0, Vec::len);
        *rules_per_predicate
            .entry(predicate_of(&program.atom_text(atom)))
            .or_default() += n_rules;
    }
    let mut largest: Vec<(usize, String)> = rules_per_predicate
        .into_iter()
        .map(|(predicate, n)| (n, predicate))
        .collect();
    largest.sort_by(|a, b| b.0.cmp(&a.0).then_with(|| a.1.cmp(&b.1)));
    let named: Vec<String> = largest
        .iter()
        .take(3)
        .map(|(n, predicate)| format!("{predicate} ({n} ground rules)"))
        .collect();
    let span = program
        .queries
        .first()
        .map_or(Span::default(), |query| query.span);
    Diagnostic::new(
        Code::CircuitTooLarge,
        span,
        format!("compiling {what} needs more than {node_budget} nodes"),
    )
    .with_label("exact inference for this query is too large")
    .with_note(format!("the largest grounding: {}", named.join(", ")))
    .with_help(
        "raise the budget with `--node-budget N`, or query a smaller part of the program (fewer nodes, fewer cycles)",
    )
}
