//! The E0406 diagnostics of the grounding budget (`ground/budget.rs`) say what to do for each cause: only
//! the byte limits have a flag (`--memory-budget`); a recursion that gains answers round after round, a
//! term that grows every round and a term nested too deep are recursions that do not terminate, and their
//! help says so instead of suggesting more memory. Each reproducer of issue 14 runs under small limits so
//! it stops in milliseconds.

// Benchmarks and tests may do IO; the crate itself may not (compiler/clippy.toml).
#![allow(clippy::disallowed_methods, clippy::disallowed_macros)]
#![allow(clippy::panic, clippy::unwrap_used, clippy::expect_used)]

use coco_compiler::testing::{self, CompileConfig};
use coco_compiler::Limits;
use std::collections::BTreeMap;

/// The label and the help of the E0406 error grounding `source` under `limits` gives.
fn grounding_limit(source: &str, limits: Limits) -> (String, String) {
    let (file, diagnostics) = coco_grammar::parse(coco_grammar::FileId::default(), source);
    assert!(diagnostics.is_empty(), "{diagnostics:?}");
    let config = CompileConfig {
        limits: Some(limits),
        ..CompileConfig::default()
    };
    // On a large stack, as the command line compiles (runtime/eval/src/query.rs): grounding evaluates a
    // called table inside its caller's evaluation, 1,000 levels deep for `p(X) :- p(s(X))`.
    let (compiled, diagnostics) = std::thread::scope(|scope| {
        std::thread::Builder::new()
            .stack_size(256 << 20)
            .spawn_scoped(scope, || {
                testing::compile_program(&file, &BTreeMap::new(), &config)
            })
            .unwrap()
            .join()
            .unwrap()
    });
    assert!(compiled.is_none(), "{source} compiled");
    let diagnostic = diagnostics
        .iter()
        .find(|d| d.code == coco_grammar::Code::GroundingLimit)
        .unwrap_or_else(|| panic!("no E0406 for {source}: {diagnostics:?}"));
    (
        diagnostic.label.clone(),
        diagnostic.help.clone().unwrap_or_default(),
    )
}

fn small() -> Limits {
    Limits {
        max_bytes: 4 << 20,
        max_rounds: 500,
        ..Limits::default()
    }
}

#[test]
fn a_count_without_end_is_told_it_does_not_terminate() {
    let (label, help) = grounding_limit(
        "count(0).\ncount(N) :- count(M), N is M+1.\nquery(count(X)).\n",
        small(),
    );
    assert!(label.contains("after 500 rounds"), "{label}");
    assert!(help.contains("does not reach a fixpoint"), "{help}");
    assert!(!help.contains("--memory-budget"), "{help}");
}

#[test]
fn a_growing_list_is_told_it_does_not_terminate() {
    let (label, help) = grounding_limit(
        "l([]).\nl([a|T]) :- l(T).\nquery(l(X)).\n",
        Limits {
            max_rounds: usize::MAX,
            max_term_depth: 200,
            max_bytes: 1 << 30,
            ..Limits::default()
        },
    );
    assert!(label.contains("larger answer"), "{label}");
    assert!(help.contains("does not terminate"), "{help}");
    assert!(!help.contains("--memory-budget"), "{help}");
}

#[test]
fn a_term_too_deep_names_the_depth_limit() {
    let (label, help) = grounding_limit(
        "p(X) :- p(s(X)).\nquery(p(a)).\n",
        Limits {
            max_term_depth: 200,
            ..Limits::default()
        },
    );
    assert!(label.contains("nested deeper than"), "{label}");
    assert!(
        help.contains("deeper than 200 levels are refused"),
        "{help}"
    );
    assert!(!help.contains("--memory-budget"), "{help}");
}

#[test]
fn a_program_over_the_bytes_is_told_to_raise_the_memory_budget() {
    // 200 x 200 distinct ground atoms of a finite program: large, not endless.
    let source = "n(X) :- between(1, 200, X).\npair(X, Y) :- n(X), n(Y).\nquery(pair(X, Y)).\n";
    let (label, help) = grounding_limit(
        source,
        Limits {
            max_bytes: 1 << 20,
            ..Limits::default()
        },
    );
    assert!(label.contains("memory budget"), "{label}");
    assert!(
        help.contains("raise `--memory-budget` (now 1.0 MiB)"),
        "{help}"
    );
}
