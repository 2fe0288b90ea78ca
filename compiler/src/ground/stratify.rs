//! Stratification decided on the ground program: a ground atom may not depend on its own negation.
//!
//! How it works: the ground atoms are the nodes of a graph with an edge from the head of every ground rule
//! to each atom of its body, marked negative when the atom sits under a negation (a `\+`, or a proof
//! `findall/3` and the other collecting builtins require not to hold). The strongly connected components
//! come from the checker's Tarjan search; a negative edge inside a component is a real cycle through
//! negation, reported as E0402 at the clause whose instance makes the edge, with the shortest ground cycle
//! through it as a note. Programs that only look unstratified per predicate (`even(N) :- ... \+ even(M).`
//! with `M < N`, a game on an acyclic move graph) have no such edge and are answered, as in ProbLog; the
//! checker's predicate-level E0402 is a warning (W0412) for them.

use super::program::{AtomId, GroundProgram, Lit};
use crate::check::graph;
use coco_grammar::{Code, Diagnostic, Span};

/// One edge of the ground dependency graph: from a rule's head to an atom of its body.
struct Edge {
    from: usize,
    to: usize,
    negated: bool,
    span: Span,
}

/// E0402 for the first negative edge inside a strongly connected component, if there is one.
pub(super) fn negative_cycle(program: &GroundProgram) -> Option<Diagnostic> {
    let n_atoms = program.atoms.len();
    let mut edges = Vec::new();
    for (&atom, rules) in &program.rules {
        for rule in rules {
            for lit in &rule.body {
                lit_edges(atom as usize, lit, false, rule.span, &mut edges);
            }
        }
    }
    let successors = graph::successor_lists(n_atoms, edges.iter().map(|edge| (edge.from, edge.to)));
    let component = graph::strongly_connected_components(&successors);
    let edge = edges.iter().find(|edge| {
        edge.negated
            && component.get(edge.from).is_some()
            && component.get(edge.from) == component.get(edge.to)
    })?;
    let in_component = component.get(edge.from).copied();
    let path = graph::shortest_path(&successors, edge.to, edge.from, |node| {
        component.get(node).copied() == in_component
    })
    .unwrap_or_default();
    let name = |node: usize| program.atom_text(node as AtomId);
    let mut cycle = vec![name(edge.from), format!("\\+ {}", name(edge.to))];
    cycle.extend(path.into_iter().skip(1).map(name));
    if edge.from == edge.to {
        cycle.truncate(2);
        cycle.push(name(edge.from));
    }
    Some(
        Diagnostic::new(
            Code::NegativeCycle,
            edge.span,
            "cycle through negation in the ground program",
        )
        .with_label(format!(
            "`{}` depends on the negation of `{}`, which depends on `{}`",
            name(edge.from),
            name(edge.to),
            name(edge.from)
        ))
        .with_note(format!("cycle: {}", cycle.join(" -> ")))
        .with_help("negation as failure needs a stratified program: no ground atom may depend on its own negation"),
    )
}

fn lit_edges(from: usize, lit: &Lit, negated: bool, span: Span, edges: &mut Vec<Edge>) {
    match lit {
        Lit::Pos(atom) => edges.push(Edge {
            from,
            to: *atom as usize,
            negated,
            span,
        }),
        Lit::Neg(proofs) => {
            for proof in proofs {
                for inner in proof {
                    lit_edges(from, inner, true, span, edges);
                }
            }
        }
        Lit::Compare(_) => {}
    }
}
