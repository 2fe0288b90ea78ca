//! The clause library (`stdlib/lists.pl`) where ProbLog 2.3 is no oracle: its own `min_member/2` gives
//! the largest element, its `append/2` finds nothing, and a non-ground `permutation/2` query misses
//! instances (docs/notes/problog.md). These cases have answers any Prolog agrees on; the rest of the
//! library is checked against ProbLog in `tests/programs/library_*.pl`.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use coco_compiler::{analyse, compile, CompileConfig, FrontConfig};
use coco_grammar::SourceMap;

/// Every answer of a program as (atom, probability), through the driver as every front end calls it.
fn answers(source: &str) -> Vec<(String, f64)> {
    let sources = SourceMap::single("test.pl", source);
    let (checked, diagnostics) = analyse(&sources, &FrontConfig::default()).into_checked();
    let checked = checked.unwrap_or_else(|| panic!("{diagnostics:?}"));
    let (compiled, diagnostics) = compile(&checked, &CompileConfig::default());
    let compiled = compiled.unwrap_or_else(|| panic!("{diagnostics:?}"));
    let values = compiled.circuit.evaluate(&[]);
    let probabilities = compiled.probabilities(&values);
    compiled
        .queries
        .iter()
        .zip(probabilities)
        .map(|(query, p)| (query.text.clone(), p))
        .collect()
}

fn texts(answers: &[(String, f64)]) -> Vec<&str> {
    answers.iter().map(|(text, _)| text.as_str()).collect()
}

#[test]
fn min_member_is_the_smallest_and_max_member_the_largest() {
    let got = answers(
        "0.5::ok.\nlow(M) :- min_member([b, d, a, c], M), ok.\nhigh(M) :- max_member([b, d, a, c], M).\nquery(low(_)).\nquery(high(_)).\n",
    );
    assert_eq!(texts(&got), ["low(a)", "high(d)"]);
    assert!((got[0].1 - 0.5).abs() < 1e-12 && (got[1].1 - 1.0).abs() < 1e-12);
}

#[test]
fn append_of_a_list_of_lists_concatenates_them() {
    let got = answers("joined(L) :- append([[a], [b, c], [], [d]], L).\nquery(joined(_)).\n");
    assert_eq!(texts(&got), ["joined([a,b,c,d])"]);
}

#[test]
fn a_non_ground_permutation_query_has_every_instance() {
    let got = answers("0.5::x.\nperm(P) :- permutation([1, 2, 3], P), x.\nquery(perm(_)).\n");
    assert_eq!(got.len(), 6, "{got:?}");
    assert!(got.iter().all(|(_, p)| (p - 0.5).abs() < 1e-12));
}

#[test]
fn a_program_s_own_definition_wins_over_the_library() {
    // ProbLog programs written without `use_module` define their own `last/2`: theirs is used.
    let got = answers("last([X], X).\nlast([_ | T], X) :- last(T, X).\nlast(_, never).\nq(X) :- last([a, b], X).\nquery(q(_)).\n");
    assert_eq!(texts(&got), ["q(b)", "q(never)"]);
}

#[test]
fn a_program_calls_library_predicates_through_meta_calls() {
    let got = answers(
        "0.6::ok(a).\n0.3::ok(b).\nends(L) :- maplist(last, [[x, a], [y, b]], L), maplist(ok, L).\nquery(ends(_)).\n",
    );
    assert_eq!(texts(&got), ["ends([a,b])"]);
    assert!((got[0].1 - 0.18).abs() < 1e-12);
}
