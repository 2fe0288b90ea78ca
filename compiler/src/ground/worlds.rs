//! ProbLog's other modes on the ground program: seeded possible worlds (`coco sample`) and the most probable
//! explanation under the evidence (`coco mpe`).
//!
//! How it works. A world is a value for every probabilistic choice of the relevant ground program; its
//! atoms follow by the least model, computed component by component of the ground dependency graph
//! (dependencies first, so a negation reads a finished component; inside a component only positive
//! literals occur, iterated to their least fixpoint). Sampling draws each choice from its distribution
//! with a ChaCha8 stream from the seed and keeps the worlds where the evidence holds (rejection sampling,
//! so a world's frequency is its probability given the evidence). The MPE is an exact branch and bound
//! over the choices: each choice tries its values from the most probable down, and a partial assignment
//! whose probability times the best of every choice still open cannot beat the best complete world found
//! is cut. Programs with continuous distributions, comparisons on them or map relations are refused: their
//! worlds are not a finite assignment of choices.

use super::program::{AtomId, GroundProgram, Lit};
use crate::driver::Checked;
use coco_grammar::{Code, Diagnostic, Span};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Worlds the MPE search may evaluate before it gives up (E0406).
const MPE_WORLD_LIMIT: usize = 5_000_000;
/// Draws a sample may take per kept world before the evidence counts as too improbable to sample.
const REJECTIONS_PER_WORLD: usize = 100_000;

/// The most probable explanation: each choice's value and the world's probability (with the evidence).
#[derive(Clone, Debug, PartialEq)]
pub struct Explanation {
    /// Per choice, in the program's order: its text (`burglary`, `\+earthquake`, `c(2)`).
    pub choices: Vec<String>,
    pub probability: f64,
}

/// The relevant ground program of a checked program without continuous parts, for the world modes.
fn ground_for_worlds(
    file: &coco_grammar::ast::SourceFile,
    mode: &str,
) -> (Option<Worlds>, Vec<Diagnostic>) {
    let builtins = crate::stdlib::builtin_kinds();
    let (program, diagnostics) =
        crate::compile::ground_file(file, &builtins, &crate::compile::CompileConfig::default());
    let Some(program) = program else {
        return (None, diagnostics);
    };
    let mut diagnostics = diagnostics;
    let continuous = program
        .random_vars
        .values()
        .map(|rv| rv.span)
        .chain(program.comparisons.iter().map(|(_, span)| *span))
        .next();
    if continuous.is_some() || !program.input_facts.is_empty() {
        diagnostics.push(
            Diagnostic::new(
                Code::Unsupported,
                continuous.unwrap_or_default(),
                format!(
                    "`coco {mode}` of a program with continuous distributions or map relations"
                ),
            )
            .with_label("its worlds are not a finite assignment of probabilistic choices")
            .with_help("`coco query` answers it (exactly, or by seeded Monte Carlo draws)"),
        );
        return (None, diagnostics);
    }
    (Some(Worlds::new(program)), diagnostics)
}

/// Draws `n` worlds where the evidence holds; each is the list of the query instances true in it.
pub fn sample_worlds(
    checked: &Checked,
    n: usize,
    seed: u64,
) -> (Option<Vec<Vec<String>>>, Vec<Diagnostic>) {
    let (worlds, mut diagnostics) = ground_for_worlds(checked.program(), "sample");
    let Some(worlds) = worlds else {
        return (None, diagnostics);
    };
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut out = Vec::with_capacity(n);
    let mut draws = 0usize;
    while out.len() < n {
        draws += 1;
        if draws > REJECTIONS_PER_WORLD.saturating_mul(out.len() + 1) {
            let span = worlds
                .program
                .evidence
                .first()
                .map_or(Span::default(), |e| e.2);
            diagnostics.push(
                Diagnostic::new(
                    Code::ImpossibleEvidence,
                    span,
                    "no sampled world satisfies the evidence",
                )
                .with_note(format!(
                    "{draws} worlds were drawn for sample {}",
                    out.len() + 1
                ))
                .with_help("`coco query` gives exact probabilities under improbable evidence"),
            );
            return (None, diagnostics);
        }
        let assignment: Vec<u32> = worlds
            .program
            .choices
            .iter()
            .map(|choice| {
                let mut u: f64 = rng.random::<f64>();
                let mut value = choice.probs.len().saturating_sub(1);
                for (idx, p) in choice.probs.iter().enumerate() {
                    if u < *p {
                        value = idx;
                        break;
                    }
                    u -= p;
                }
                value as u32
            })
            .collect();
        let truth = worlds.least_model(&assignment);
        if worlds.evidence_holds(&truth) {
            out.push(worlds.true_queries(&truth));
        }
    }
    (Some(out), diagnostics)
}

/// The most probable assignment of the choices under the evidence.
pub fn most_probable_explanation(checked: &Checked) -> (Option<Explanation>, Vec<Diagnostic>) {
    most_probable_explanation_of(checked.program())
}

/// [`most_probable_explanation`] of a parsed file, without the checker (the differential tests).
pub fn most_probable_explanation_of(
    file: &coco_grammar::ast::SourceFile,
) -> (Option<Explanation>, Vec<Diagnostic>) {
    let (worlds, mut diagnostics) = ground_for_worlds(file, "mpe");
    let Some(worlds) = worlds else {
        return (None, diagnostics);
    };
    let choices = &worlds.program.choices;
    let heads = worlds.choice_heads();
    let used = worlds.used_atoms();
    // Per choice, its values from the most probable down, and the best probability still open from it on.
    // As in ProbLog, the heads of an annotated disjunction that nothing uses are one value with "none":
    // which of them holds changes nothing, so their probabilities add up.
    let orders: Vec<Vec<(u32, f64)>> = choices
        .iter()
        .enumerate()
        .map(|(c, choice)| {
            let last = choice.probs.len().saturating_sub(1);
            let mut values: Vec<(u32, f64)> = Vec::new();
            let mut rest = 0.0;
            for (idx, p) in choice.probs.iter().enumerate() {
                let head = heads.get(&(c as u32, idx as u32));
                let matters =
                    choice.probs.len() == 2 || head.is_some_and(|atom| used.contains(atom));
                if matters && idx != last {
                    values.push((idx as u32, *p));
                } else {
                    rest += p;
                }
            }
            values.push((last as u32, rest));
            values.sort_by(|a, b| b.1.total_cmp(&a.1));
            values
        })
        .collect();
    let mut best_rest = vec![1.0; choices.len() + 1];
    for idx in (0..choices.len()).rev() {
        let top = orders
            .get(idx)
            .and_then(|values| values.first())
            .map_or(1.0, |v| v.1);
        best_rest[idx] = best_rest[idx + 1] * top;
    }
    let mut search = Search {
        worlds: &worlds,
        orders: &orders,
        best_rest: &best_rest,
        assignment: vec![0; choices.len()],
        best: None,
        evaluated: 0,
    };
    search.descend(0, 1.0);
    if search.evaluated > MPE_WORLD_LIMIT {
        diagnostics.push(
            Diagnostic::new(
                Code::GroundingLimit,
                choices.first().map_or(Span::default(), |c| c.span),
                "the most probable explanation needs more worlds than the search evaluates",
            )
            .with_note(format!(
                "{} probabilistic choices; the search stops after {MPE_WORLD_LIMIT} worlds",
                choices.len()
            )),
        );
        return (None, diagnostics);
    }
    let Some((probability, assignment)) = search.best else {
        let span = worlds
            .program
            .evidence
            .first()
            .map_or(Span::default(), |e| e.2);
        diagnostics.push(Diagnostic::new(
            Code::ImpossibleEvidence,
            span,
            "no world satisfies the evidence",
        ));
        return (None, diagnostics);
    };
    // The choices of probabilistic rules are not shown (ProbLog hides them too); facts and annotated
    // disjunctions are: a fact true or false, the chosen head, or each used head negated.
    let rule_choices = worlds.rule_choices();
    let mut texts = Vec::new();
    for (c, (choice, &value)) in choices.iter().zip(&assignment).enumerate() {
        if rule_choices.contains(&(c as u32)) {
            continue;
        }
        let names: Vec<&str> = choice.name.split("; ").collect();
        match (choice.probs.len(), names.as_slice()) {
            (2, [one]) if value == 1 => texts.push(one.to_string()),
            (2, [one]) => texts.push(format!("\\+{one}")),
            (_, names) => match names.get(value as usize) {
                Some(head) => texts.push(head.to_string()),
                None => {
                    for (idx, name) in names.iter().enumerate() {
                        let head = heads.get(&(c as u32, idx as u32));
                        if head.is_some_and(|atom| used.contains(atom)) {
                            texts.push(format!("\\+{name}"));
                        }
                    }
                }
            },
        }
    }
    (
        Some(Explanation {
            choices: texts,
            probability,
        }),
        diagnostics,
    )
}

struct Search<'a> {
    worlds: &'a Worlds,
    orders: &'a [Vec<(u32, f64)>],
    best_rest: &'a [f64],
    assignment: Vec<u32>,
    best: Option<(f64, Vec<u32>)>,
    evaluated: usize,
}

impl Search<'_> {
    fn descend(&mut self, idx: usize, probability: f64) {
        if self.evaluated > MPE_WORLD_LIMIT {
            return;
        }
        let bound = probability * self.best_rest.get(idx).copied().unwrap_or(1.0);
        if bound <= 0.0 || self.best.as_ref().is_some_and(|(best, _)| bound <= *best) {
            return;
        }
        let Some(values) = self.orders.get(idx) else {
            self.evaluated += 1;
            let truth = self.worlds.least_model(&self.assignment);
            if self.worlds.evidence_holds(&truth) {
                self.best = Some((probability, self.assignment.clone()));
            }
            return;
        };
        for &(value, p) in values {
            if let Some(slot) = self.assignment.get_mut(idx) {
                *slot = value;
            }
            self.descend(idx + 1, probability * p);
        }
    }
}

/// A ground program ready for world evaluation: its atoms' components in dependency order.
struct Worlds {
    program: GroundProgram,
    /// The components, dependencies first, each a list of atoms.
    components: Vec<Vec<AtomId>>,
}

impl Worlds {
    fn new(program: GroundProgram) -> Worlds {
        let n_atoms = program.atoms.len();
        let mut successors = vec![Vec::new(); n_atoms];
        for (&atom, rules) in &program.rules {
            for rule in rules {
                let mut body_atoms = Vec::new();
                for lit in &rule.body {
                    lit_atoms(lit, &mut body_atoms);
                }
                if let Some(list) = successors.get_mut(atom as usize) {
                    list.extend(body_atoms.into_iter().map(|a| a as usize));
                }
            }
        }
        // Tarjan's components come out sinks first: an atom's dependencies are in earlier components.
        let component = crate::check::graph::strongly_connected_components(&successors);
        let n_components = component.iter().map(|c| c + 1).max().unwrap_or(0);
        let mut components = vec![Vec::new(); n_components];
        for (atom, &c) in component.iter().enumerate() {
            if let Some(list) = components.get_mut(c) {
                list.push(atom as AtomId);
            }
        }
        Worlds {
            program,
            components,
        }
    }

    /// The head atom each value of a choice makes true.
    fn choice_heads(&self) -> std::collections::BTreeMap<(u32, u32), AtomId> {
        let mut heads = std::collections::BTreeMap::new();
        for (&atom, rules) in &self.program.rules {
            for rule in rules {
                if let Some(choice) = rule.choice {
                    heads.insert(choice, atom);
                }
            }
        }
        heads
    }

    /// The choices made by clauses with a body (probabilistic rules).
    fn rule_choices(&self) -> std::collections::BTreeSet<u32> {
        self.program
            .rules
            .values()
            .flatten()
            .filter(|rule| !rule.body.is_empty())
            .filter_map(|rule| rule.choice.map(|(c, _)| c))
            .collect()
    }

    /// The atoms something reads: a rule body, a query, the evidence.
    fn used_atoms(&self) -> std::collections::BTreeSet<AtomId> {
        let mut used = Vec::new();
        for rule in self.program.rules.values().flatten() {
            for lit in &rule.body {
                lit_atoms(lit, &mut used);
            }
        }
        used.extend(
            self.program
                .queries
                .iter()
                .flat_map(|q| q.answers.iter().copied()),
        );
        used.extend(self.program.evidence.iter().map(|e| e.0));
        used.into_iter().collect()
    }

    /// The truth of every atom in the world where choice `i` takes `assignment[i]`.
    fn least_model(&self, assignment: &[u32]) -> Vec<bool> {
        let mut truth = vec![false; self.program.atoms.len()];
        for component in &self.components {
            loop {
                let mut changed = false;
                for &atom in component {
                    if truth.get(atom as usize).copied().unwrap_or(true) {
                        continue;
                    }
                    let holds = self.program.rules.get(&atom).is_some_and(|rules| {
                        rules.iter().any(|rule| {
                            rule.choice
                                .is_none_or(|(c, v)| assignment.get(c as usize) == Some(&v))
                                && rule.body.iter().all(|lit| lit_holds(lit, &truth))
                        })
                    });
                    if holds {
                        if let Some(slot) = truth.get_mut(atom as usize) {
                            *slot = true;
                        }
                        changed = true;
                    }
                }
                if !changed {
                    break;
                }
            }
        }
        truth
    }

    fn evidence_holds(&self, truth: &[bool]) -> bool {
        self.program
            .evidence
            .iter()
            .all(|(atom, value, _)| truth.get(*atom as usize) == Some(value))
    }

    /// The query instances true in the world, in answer order (a query's instances sorted by text).
    fn true_queries(&self, truth: &[bool]) -> Vec<String> {
        let mut out = Vec::new();
        for query in &self.program.queries {
            let mut texts: Vec<String> = query
                .answers
                .iter()
                .filter(|atom| truth.get(**atom as usize) == Some(&!query.negated))
                .map(|atom| query.instance_text(&self.program, *atom))
                .collect();
            texts.sort();
            texts.dedup();
            out.extend(texts);
        }
        out
    }
}

fn lit_atoms(lit: &Lit, out: &mut Vec<AtomId>) {
    match lit {
        Lit::Pos(atom) => out.push(*atom),
        Lit::Neg(proofs) => proofs.iter().flatten().for_each(|lit| lit_atoms(lit, out)),
        Lit::Compare(_) => {}
    }
}

fn lit_holds(lit: &Lit, truth: &[bool]) -> bool {
    match lit {
        Lit::Pos(atom) => truth.get(*atom as usize).copied().unwrap_or(false),
        Lit::Neg(proofs) => !proofs
            .iter()
            .any(|proof| proof.iter().all(|lit| lit_holds(lit, truth))),
        // Refused before any world is evaluated.
        Lit::Compare(_) => false,
    }
}
