//! Differential test of exact inference on cyclic programs: reachability over random dense digraphs and
//! over grids of probabilistic edges (the programs whose least fixpoint `compile/fixpoint.rs` computes),
//! against a brute-force oracle that enumerates every subset of the edges and searches the graph. Each
//! program also asks a two-way question (`connected(X, Y) :- path(X, Y), path(Y, X)`: two components that
//! share every edge variable) and a negated one (`cut :- \+ path(s, t)`, a lower stratum over a cycle),
//! and some carry evidence on another reachability atom. Half of them define the closure by non-linear
//! recursion (two calls of `path/2` in one body).

// Benchmarks and tests may do IO; the crate itself may not (compiler/clippy.toml).
#![allow(clippy::disallowed_methods, clippy::disallowed_macros)]
#![allow(clippy::panic, clippy::unwrap_used, clippy::expect_used)]

use coco_compiler::testing::{self, CompileConfig};
use proptest::prelude::*;
use std::collections::BTreeMap;

#[derive(Clone, Debug)]
struct Graph {
    n_nodes: usize,
    /// Directed edges with their probability.
    edges: Vec<(usize, usize, f64)>,
    /// Edges go both ways (one fact per undirected edge, `link/2` in both directions).
    undirected: bool,
    source: usize,
    target: usize,
    /// Evidence `path(a, b)` = value.
    evidence: Option<(usize, usize, bool)>,
    /// Transitive closure by non-linear recursion (`path(X,Y) :- path(X,Z), path(Z,Y).`).
    nonlinear: bool,
}

fn text(graph: &Graph) -> String {
    let mut out = String::new();
    for (from, to, p) in &graph.edges {
        out.push_str(&format!("{p}::e(n{from},n{to}).\n"));
    }
    out.push_str("link(X,Y) :- e(X,Y).\n");
    if graph.undirected {
        out.push_str("link(X,Y) :- e(Y,X).\n");
    }
    out.push_str("path(X,Y) :- link(X,Y).\n");
    if graph.nonlinear {
        out.push_str("path(X,Y) :- path(X,Z), path(Z,Y).\n");
    } else {
        out.push_str("path(X,Y) :- link(X,Z), path(Z,Y).\n");
    }
    out.push_str("connected(X,Y) :- path(X,Y), path(Y,X).\n");
    let (s, t) = (graph.source, graph.target);
    out.push_str(&format!("cut :- \\+ path(n{s},n{t}).\n"));
    out.push_str(&format!(
        "query(path(n{s},n{t})).\nquery(connected(n{s},n{t})).\nquery(cut).\n"
    ));
    if let Some((a, b, value)) = graph.evidence {
        out.push_str(&format!("evidence(path(n{a},n{b}), {value}).\n"));
    }
    out
}

/// Whether `to` is reachable from `from` in one or more steps over the edges that are on.
fn reaches(graph: &Graph, on: &[bool], from: usize, to: usize) -> bool {
    let mut seen = vec![false; graph.n_nodes];
    let mut stack = vec![from];
    while let Some(node) = stack.pop() {
        for ((a, b, _), &is_on) in graph.edges.iter().zip(on) {
            if !is_on {
                continue;
            }
            let mut step = |x: usize, y: usize| {
                if x == node && !seen[y] {
                    seen[y] = true;
                    stack.push(y);
                }
            };
            step(*a, *b);
            if graph.undirected {
                step(*b, *a);
            }
        }
    }
    seen[to]
}

/// The oracle: `[P(path(s,t)), P(connected(s,t)), P(cut)]` given the evidence, by enumerating every
/// subset of the edges; `None` when the evidence is impossible.
fn brute_force(graph: &Graph) -> Option<Vec<f64>> {
    let n = graph.edges.len();
    let mut joint = [0.0; 3];
    let mut evidence_mass = 0.0;
    for world in 0..(1u64 << n) {
        let on: Vec<bool> = (0..n).map(|i| world >> i & 1 == 1).collect();
        let weight: f64 = graph
            .edges
            .iter()
            .zip(&on)
            .map(|((_, _, p), &is_on)| if is_on { *p } else { 1.0 - p })
            .product();
        if let Some((a, b, value)) = graph.evidence {
            if reaches(graph, &on, a, b) != value {
                continue;
            }
        }
        evidence_mass += weight;
        let forward = reaches(graph, &on, graph.source, graph.target);
        let backward = reaches(graph, &on, graph.target, graph.source);
        let answers = [forward, forward && backward, !forward];
        for (slot, holds) in joint.iter_mut().zip(answers) {
            if holds {
                *slot += weight;
            }
        }
    }
    (evidence_mass > 1e-12).then(|| joint.iter().map(|j| j / evidence_mass).collect())
}

fn pipeline(source: &str) -> Result<Option<Vec<f64>>, String> {
    let compiled = testing::compile_source(source)?;
    coco_compiler::Circuit::check_properties(&compiled.circuit)
        .map_err(|e| format!("circuit: {e}"))?;
    let values = compiled.circuit.evaluate(&[]);
    if compiled.evidence_probability(&values) <= 0.0 {
        return Ok(None);
    }
    Ok(Some(compiled.probabilities(&values)))
}

fn check(graph: &Graph) -> Result<(), String> {
    let source = text(graph);
    let expected = brute_force(graph);
    let actual = pipeline(&source).map_err(|e| format!("{e}\n{source}"))?;
    match (&expected, &actual) {
        (Some(e), Some(a)) if e.len() == a.len() => {
            for (x, y) in e.iter().zip(a) {
                if (x - y).abs() > 1e-9 {
                    return Err(format!("expected {e:?}, got {a:?} for\n{source}"));
                }
            }
            Ok(())
        }
        (None, None) => Ok(()),
        _ => Err(format!(
            "expected {expected:?}, got {actual:?} for\n{source}"
        )),
    }
}

fn grid(n: usize, p: f64) -> Graph {
    let node = |i: usize, j: usize| i * n + j;
    let mut edges = Vec::new();
    for i in 0..n {
        for j in 0..n {
            if j + 1 < n {
                edges.push((node(i, j), node(i, j + 1), p));
            }
            if i + 1 < n {
                edges.push((node(i, j), node(i + 1, j), p));
            }
        }
    }
    Graph {
        n_nodes: n * n,
        edges,
        undirected: true,
        source: 0,
        target: n * n - 1,
        evidence: None,
        nonlinear: false,
    }
}

#[test]
fn grid_reliability_matches_enumeration() {
    for n in [2, 3] {
        check(&grid(n, 0.6)).unwrap();
    }
    // 3 x 3 with evidence that the middle node reaches the corner opposite the source's.
    let mut with_evidence = grid(3, 0.7);
    with_evidence.evidence = Some((4, 6, true));
    check(&with_evidence).unwrap();
    // The same grid by non-linear recursion: one component over all pairs of nodes.
    let mut nonlinear = grid(3, 0.5);
    nonlinear.nonlinear = true;
    check(&nonlinear).unwrap();
    // A 2 x 5 ladder: long and thin, many cycles through the rungs.
    let ladder = Graph {
        n_nodes: 10,
        edges: (0..4)
            .flat_map(|k| [(k, k + 1, 0.5), (k + 5, k + 6, 0.6)])
            .chain((0..5).map(|k| (k, k + 5, 0.4)))
            .collect(),
        undirected: true,
        source: 0,
        target: 9,
        evidence: None,
        nonlinear: false,
    };
    check(&ladder).unwrap();
}

/// A random digraph on up to 5 nodes with up to 12 edges (possibly self-loops and both directions),
/// directed or undirected.
fn graph() -> impl Strategy<Value = Graph> {
    (2usize..6).prop_flat_map(|n_nodes| {
        (
            proptest::collection::vec((0..n_nodes, 0..n_nodes, 1u32..10), 1..13),
            (any::<bool>(), any::<bool>()),
            0..n_nodes,
            0..n_nodes,
            proptest::option::of((0..n_nodes, 0..n_nodes, any::<bool>())),
        )
            .prop_map(
                move |(edges, (undirected, nonlinear), source, target, evidence)| {
                    let mut edges: Vec<(usize, usize, f64)> = edges
                        .into_iter()
                        .map(|(a, b, p)| (a, b, f64::from(p) / 10.0))
                        .collect();
                    // One fact per edge: a repeated `p::e(a,b).` would be two independent facts in ProbLog,
                    // which the oracle does not model.
                    edges.sort_by_key(|(a, b, _)| (*a, *b));
                    edges.dedup_by_key(|(a, b, _)| (*a, *b));
                    Graph {
                        n_nodes,
                        edges,
                        undirected,
                        source,
                        target,
                        evidence,
                        nonlinear,
                    }
                },
            )
    })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 400, ..ProptestConfig::default() })]

    #[test]
    fn dense_digraph_reachability_matches_enumeration(graph in graph()) {
        check(&graph).map_err(TestCaseError::fail)?;
    }
}

#[test]
fn a_compilation_over_its_node_budget_names_the_largest_predicates() {
    let source = text(&grid(4, 0.6));
    let (file, _) = coco_grammar::parse(coco_grammar::FileId::default(), &source);
    let config = CompileConfig {
        node_budget: Some(500),
        ..CompileConfig::default()
    };
    let (compiled, diagnostics) = testing::compile_program(&file, &BTreeMap::new(), &config);
    assert!(compiled.is_none());
    let rendered = format!("{diagnostics:?}");
    assert!(rendered.contains("needs more than 500 nodes"), "{rendered}");
    assert!(rendered.contains("path/2"), "{rendered}");
    // The same program within the default budget compiles.
    if let Err(e) = testing::compile_source(&source) {
        panic!("{e}");
    }
}

/// A circuit node weighs ten nodes of the budget (its memory while compiled, against a diagram node's):
/// all 36 pairs of a 6-node circulant digraph take 3,004 circuit nodes, whose diagrams fit in a budget of
/// 20,000 nodes but whose circuit does not fit in the tenth of it.
#[test]
fn a_circuit_node_weighs_ten_nodes_of_the_budget() {
    let mut source = String::new();
    for from in 0..6 {
        for (k, step) in [1, 2, 5].into_iter().enumerate() {
            let p = 0.2 + 0.1 * ((from + k) % 6) as f64;
            source.push_str(&format!("{p}::edge(n{from},n{}).\n", (from + step) % 6));
        }
    }
    source.push_str(
        "path(X,Y) :- edge(X,Y).\npath(X,Y) :- edge(X,Z), path(Z,Y).\nquery(path(X,Y)).\n",
    );
    let (file, _) = coco_grammar::parse(coco_grammar::FileId::default(), &source);
    let compile = |budget: usize| {
        let config = CompileConfig {
            node_budget: Some(budget),
            ..CompileConfig::default()
        };
        testing::compile_program(&file, &BTreeMap::new(), &config)
    };
    let (compiled, diagnostics) = compile(20_000);
    assert!(compiled.is_none());
    let rendered = format!("{diagnostics:?}");
    assert!(
        rendered.contains("compiling the circuit needs more than 2000 nodes"),
        "{rendered}"
    );
    assert!(rendered.contains("path/2"), "{rendered}");
    assert!(rendered.contains("counts as 10 nodes"), "{rendered}");
    let (compiled, diagnostics) = compile(40_000);
    assert!(compiled.is_some(), "{diagnostics:?}");
}

/// All pairs of a dense cyclic digraph at once (`query(path(X, Y))`: one cyclic component per target,
/// every pair's formula written out from its component's diagram, `knowledge/solved.rs`), against
/// enumerating every subset of the edges, with and without evidence.
#[test]
fn all_pairs_reachability_matches_enumeration() {
    // A circulant digraph: node i has edges to i+1, i+2 and i+5 (mod 6), each with its own probability.
    let n_nodes = 6;
    let edges: Vec<(usize, usize, f64)> = (0..n_nodes)
        .flat_map(|i| {
            [1, 2, 5]
                .into_iter()
                .enumerate()
                .map(move |(k, step)| (i, (i + step) % n_nodes, 0.2 + 0.1 * ((i + k) % 6) as f64))
        })
        .collect();
    let mut source = String::new();
    for (from, to, p) in &edges {
        source.push_str(&format!("{p}::edge(n{from},n{to}).\n"));
    }
    source.push_str(
        "path(X,Y) :- edge(X,Y).\npath(X,Y) :- edge(X,Z), path(Z,Y).\nquery(path(X,Y)).\n",
    );
    let graph = Graph {
        n_nodes,
        edges: edges.clone(),
        undirected: false,
        source: 0,
        target: 0,
        evidence: None,
        nonlinear: false,
    };
    for evidence in [None, Some((3usize, 1usize, true)), Some((2, 2, false))] {
        let mut program = source.clone();
        if let Some((a, b, value)) = evidence {
            program.push_str(&format!("evidence(path(n{a},n{b}), {value}).\n"));
        }
        let compiled = testing::compile_source(&program).unwrap_or_else(|e| panic!("{e}"));
        coco_compiler::Circuit::check_properties(&compiled.circuit).unwrap();
        let values = compiled.circuit.evaluate(&[]);
        let probabilities = compiled.probabilities(&values);
        assert_eq!(compiled.queries.len(), n_nodes * n_nodes);
        // The oracle: P(path(a, b) | evidence) for every pair, over all 2^18 worlds.
        let mut joint = vec![0.0; n_nodes * n_nodes];
        let mut evidence_mass = 0.0;
        for world in 0..(1u64 << edges.len()) {
            let on: Vec<bool> = (0..edges.len()).map(|i| world >> i & 1 == 1).collect();
            if let Some((a, b, value)) = evidence {
                if reaches(&graph, &on, a, b) != value {
                    continue;
                }
            }
            let weight: f64 = edges
                .iter()
                .zip(&on)
                .map(|((_, _, p), &is_on)| if is_on { *p } else { 1.0 - p })
                .product();
            evidence_mass += weight;
            for a in 0..n_nodes {
                for b in 0..n_nodes {
                    if reaches(&graph, &on, a, b) {
                        joint[a * n_nodes + b] += weight;
                    }
                }
            }
        }
        for (query, actual) in compiled.queries.iter().zip(&probabilities) {
            let pair: Vec<usize> = query
                .text
                .trim_start_matches("path(")
                .trim_end_matches(')')
                .split(',')
                .map(|node| node.trim_start_matches('n').parse().unwrap())
                .collect();
            let expected = joint[pair[0] * n_nodes + pair[1]] / evidence_mass;
            assert!(
                (expected - actual).abs() < 1e-9,
                "{}: expected {expected}, got {actual} (evidence {evidence:?})",
                query.text
            );
        }
    }
}
