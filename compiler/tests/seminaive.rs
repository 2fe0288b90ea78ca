//! Differential test of the semi-naive grounding of non-linear recursion (`ground/tables.rs`): the
//! transitive closure defined with two or three calls of `path/2` in one body (and, as the reference in
//! the same harness, by linear recursion), queried with open
//! arguments (`path(X, Y)`, `path(nS, Y)`, `path(X, nT)`), so that the calls resolve to many call
//! variants of one predicate whose answers arrive in different rounds. Every query's answer set must be
//! the pairs the naive closure (a graph search with every edge on) finds, and every answer's probability
//! the one enumerating all subsets of the edges gives. Larger deterministic graphs (chains, random
//! digraphs up to 30 nodes) check the answer sets alone, over many rounds.

// Benchmarks and tests may do IO; the crate itself may not (compiler/clippy.toml).
#![allow(clippy::disallowed_methods, clippy::disallowed_macros)]
#![allow(clippy::panic, clippy::unwrap_used, clippy::expect_used)]

use coco_compiler::testing;
use proptest::prelude::*;
use std::collections::BTreeSet;

#[derive(Clone, Copy, Debug)]
enum Recursion {
    Linear,
    TwoCalls,
    ThreeCalls,
}

#[derive(Clone, Debug)]
struct Closure {
    n_nodes: usize,
    /// Directed edges with their probability (1.0: a plain fact).
    edges: Vec<(usize, usize, f64)>,
    recursion: Recursion,
    source: usize,
    target: usize,
}

fn text(closure: &Closure) -> String {
    let mut out = String::new();
    for (from, to, p) in &closure.edges {
        if *p >= 1.0 {
            out.push_str(&format!("e(n{from},n{to}).\n"));
        } else {
            out.push_str(&format!("{p}::e(n{from},n{to}).\n"));
        }
    }
    out.push_str("path(X,Y) :- e(X,Y).\n");
    out.push_str(match closure.recursion {
        Recursion::Linear => "path(X,Y) :- e(X,Z), path(Z,Y).\n",
        Recursion::TwoCalls => "path(X,Y) :- path(X,Z), path(Z,Y).\n",
        // Three calls alone would only derive walks of odd length: with the two-call clause beside it,
        // the closure is the same and one clause runs three semi-naive windows.
        Recursion::ThreeCalls => {
            "path(X,Y) :- path(X,Z), path(Z,W), path(W,Y).\npath(X,Y) :- path(X,Z), path(Z,Y).\n"
        }
    });
    let (s, t) = (closure.source, closure.target);
    out.push_str(&format!(
        "query(path(X,Y)).\nquery(path(n{s},Y)).\nquery(path(X,n{t})).\n"
    ));
    out
}

/// The nodes reachable from `from` in one or more steps over the edges that are on.
fn reachable(closure: &Closure, on: &[bool], from: usize) -> Vec<bool> {
    let mut seen = vec![false; closure.n_nodes];
    let mut stack = vec![from];
    while let Some(node) = stack.pop() {
        for ((a, b, _), &is_on) in closure.edges.iter().zip(on) {
            if is_on && *a == node && !seen[*b] {
                seen[*b] = true;
                stack.push(*b);
            }
        }
    }
    seen
}

/// The expected answers of the three queries, as (text, probability) in ProbLog's order (by text);
/// the probabilities by enumerating every subset of the probabilistic edges.
fn expected(closure: &Closure) -> Vec<(String, f64)> {
    let n = closure.n_nodes;
    let uncertain: Vec<usize> = (0..closure.edges.len())
        .filter(|&i| closure.edges[i].2 < 1.0)
        .collect();
    let mut probability = vec![vec![0.0; n]; n];
    for world in 0..(1u64 << uncertain.len()) {
        let mut on = vec![true; closure.edges.len()];
        let mut weight = 1.0;
        for (bit, &edge) in uncertain.iter().enumerate() {
            let p = closure.edges[edge].2;
            on[edge] = world >> bit & 1 == 1;
            weight *= if on[edge] { p } else { 1.0 - p };
        }
        for (from, row) in probability.iter_mut().enumerate() {
            for (to, reached) in reachable(closure, &on, from).into_iter().enumerate() {
                if reached {
                    row[to] += weight;
                }
            }
        }
    }
    // The naive closure: every edge on.
    let all_on = vec![true; closure.edges.len()];
    let answers = |filter: &dyn Fn(usize, usize) -> bool| {
        let mut out: Vec<(String, f64)> = Vec::new();
        for (from, row) in probability.iter().enumerate() {
            for (to, reached) in reachable(closure, &all_on, from).into_iter().enumerate() {
                if reached && filter(from, to) {
                    out.push((format!("path(n{from},n{to})"), row[to]));
                }
            }
        }
        out.sort_by(|a, b| a.0.cmp(&b.0));
        out
    };
    let mut all = answers(&|_, _| true);
    all.extend(answers(&|from, _| from == closure.source));
    all.extend(answers(&|_, to| to == closure.target));
    all
}

fn actual(source: &str) -> Result<Vec<(String, f64)>, String> {
    let compiled = testing::compile_source(source)?;
    let values = compiled.circuit.evaluate(&[]);
    let probabilities = compiled.probabilities(&values);
    Ok(compiled
        .queries
        .iter()
        .zip(probabilities)
        .map(|(query, p)| (query.text.clone(), p))
        .collect())
}

fn check(closure: &Closure) -> Result<(), String> {
    let source = text(closure);
    let expected = expected(closure);
    // A query without any answer is printed as no answer at all: drop the "no derivation" pairs of a
    // ground query (there are none: every query here is open).
    let actual = actual(&source).map_err(|e| format!("{e}\n{source}"))?;
    let names = |answers: &[(String, f64)]| answers.iter().map(|a| a.0.clone()).collect::<Vec<_>>();
    if names(&expected) != names(&actual) {
        return Err(format!(
            "answers differ:\nexpected {:?}\nactual   {:?}\nfor\n{source}",
            names(&expected),
            names(&actual)
        ));
    }
    for ((name, e), (_, a)) in expected.iter().zip(&actual) {
        if (e - a).abs() > 1e-9 {
            return Err(format!("{name}: expected {e}, got {a} for\n{source}"));
        }
    }
    Ok(())
}

fn recursion() -> impl Strategy<Value = Recursion> {
    prop_oneof![
        Just(Recursion::Linear),
        Just(Recursion::TwoCalls),
        Just(Recursion::ThreeCalls)
    ]
}

/// A random digraph on up to 6 nodes with up to 10 probabilistic edges and a few plain facts.
fn closure() -> impl Strategy<Value = Closure> {
    (2usize..7).prop_flat_map(|n_nodes| {
        (
            proptest::collection::vec((0..n_nodes, 0..n_nodes, 1u32..11), 1..14),
            recursion(),
            0..n_nodes,
            0..n_nodes,
        )
            .prop_map(move |(edges, recursion, source, target)| {
                let mut edges: Vec<(usize, usize, f64)> = edges
                    .into_iter()
                    .map(|(a, b, p)| (a, b, f64::from(p) / 10.0))
                    .collect();
                // One fact per edge (two `p::e(a,b).` would be two independent facts).
                edges.sort_by_key(|(a, b, _)| (*a, *b));
                edges.dedup_by_key(|(a, b, _)| (*a, *b));
                // At most 10 probabilistic edges, so the enumeration stays at 1,024 worlds.
                let mut uncertain = 0;
                for edge in &mut edges {
                    if edge.2 < 1.0 {
                        uncertain += 1;
                        if uncertain > 10 {
                            edge.2 = 1.0;
                        }
                    }
                }
                Closure {
                    n_nodes,
                    edges,
                    recursion,
                    source,
                    target,
                }
            })
    })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 300, ..ProptestConfig::default() })]

    #[test]
    fn nonlinear_closure_matches_enumeration(closure in closure()) {
        check(&closure).map_err(TestCaseError::fail)?;
    }
}

/// Deterministic edges of a seeded random digraph (a small linear congruential generator, so the test
/// needs no RNG crate beyond proptest's).
fn random_digraph(n_nodes: usize, n_edges: usize, seed: u64) -> Vec<(usize, usize, f64)> {
    let mut state = seed;
    let mut next = |bound: usize| {
        state = state
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (state >> 33) as usize % bound
    };
    let mut edges = BTreeSet::new();
    while edges.len() < n_edges {
        edges.insert((next(n_nodes), next(n_nodes)));
    }
    edges.into_iter().map(|(a, b)| (a, b, 1.0)).collect()
}

#[test]
fn nonlinear_closure_of_larger_graphs_has_the_naive_answers() {
    let chain = |n: usize| (0..n - 1).map(|i| (i, i + 1, 1.0)).collect::<Vec<_>>();
    let cases = [
        (40, chain(40)),
        (30, random_digraph(30, 45, 7)),
        (24, random_digraph(24, 30, 11)),
    ];
    for (n_nodes, edges) in cases {
        for recursion in [Recursion::TwoCalls, Recursion::ThreeCalls] {
            let closure = Closure {
                n_nodes,
                edges: edges.clone(),
                recursion,
                source: 0,
                target: n_nodes - 1,
            };
            check(&closure).unwrap();
        }
    }
}
