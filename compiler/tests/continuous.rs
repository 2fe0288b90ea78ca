//! Known answers for continuous random variables: intervals from several comparisons on one variable,
//! exact linear combinations of independent normals, the paper's testbed constitution computed by hand,
//! and the seeded Monte Carlo fallback (deterministic for a seed, close to the exact value).

// Benchmarks and tests may do IO; the crate itself may not (compiler/clippy.toml).
#![allow(clippy::disallowed_methods, clippy::disallowed_macros)]
#![allow(clippy::panic, clippy::unwrap_used, clippy::expect_used)]

use coco_compiler::testing::{self, CompileConfig};
use coco_compiler::testing::{normal_cdf, normal_sf};
use std::collections::BTreeMap;

/// Every query's probability (and whether it is an estimate).
fn answers(source: &str, config: &CompileConfig) -> (Vec<(String, f64)>, bool) {
    let (file, diagnostics) = coco_grammar::parse(coco_grammar::FileId::default(), source);
    assert!(diagnostics.is_empty(), "{diagnostics:?}");
    let (compiled, diagnostics) = testing::compile_program(&file, &BTreeMap::new(), config);
    let compiled = compiled.unwrap_or_else(|| panic!("{diagnostics:?}"));
    compiled
        .circuit
        .check_properties()
        .unwrap_or_else(|e| panic!("{e}"));
    let values = match &compiled.samples {
        None => compiled.circuit.evaluate(&[]),
        Some(samples) => {
            let n = samples.n_samples;
            let mut sums = vec![0.0; compiled.circuit.roots().len()];
            for draw in 0..n {
                let inputs: Vec<f64> = samples.columns.iter().map(|column| column[draw]).collect();
                for (sum, value) in sums.iter_mut().zip(compiled.circuit.evaluate(&inputs)) {
                    *sum += value / n as f64;
                }
            }
            sums
        }
    };
    let probabilities = compiled.probabilities(&values);
    let named = compiled
        .queries
        .iter()
        .map(|q| q.text.clone())
        .zip(probabilities)
        .collect();
    (named, compiled.samples.is_some())
}

fn exact(source: &str) -> Vec<f64> {
    let (answers, estimated) = answers(source, &CompileConfig::default());
    assert!(!estimated, "expected an exact answer for\n{source}");
    answers.into_iter().map(|(_, p)| p).collect()
}

#[test]
fn several_comparisons_on_one_variable_are_an_interval() {
    // d > 2, d < 5 is P(2 < d < 5) = Φ(5 - 3) - Φ(2 - 3), not the product of the two events.
    let p = exact("d ~ normal(3, 1).\nq :- d > 2, d < 5.\nquery(q).\n");
    let expected = normal_cdf(2.0) - normal_cdf(-1.0);
    assert!((p[0] - expected).abs() < 1e-12, "{} vs {expected}", p[0]);
    // Disjoint intervals: d < 1 or d > 4.
    let p = exact("d ~ normal(3, 1).\nq :- d < 1.\nq :- d > 4.\nquery(q).\n");
    let expected = normal_cdf(-2.0) + normal_sf(1.0);
    assert!((p[0] - expected).abs() < 1e-12);
    // A contradiction has probability 0, a tautology 1.
    let p = exact(
        "d ~ normal(3, 1).\nq :- d > 4, d < 2.\nr :- d > 4.\nr :- d =< 4.\nquery(q).\nquery(r).\n",
    );
    assert!(p[0].abs() < 1e-15 && (p[1] - 1.0).abs() < 1e-12, "{p:?}");
}

#[test]
fn other_distributions_use_their_cdf() {
    let p = exact("u ~ uniform(0, 4).\nq :- u > 1, u < 2.\nquery(q).\n");
    assert!((p[0] - 0.25).abs() < 1e-12);
    let p = exact("t ~ exponential(2).\nq :- t > 1.\nquery(q).\n");
    assert!((p[0] - (-2.0f64).exp()).abs() < 1e-12);
    // beta(2, 2) has CDF 3x^2 - 2x^3: P(X < 0.5) = 0.5.
    let p = exact("b ~ beta(2, 2).\nq :- b < 0.5.\nquery(q).\n");
    assert!((p[0] - 0.5).abs() < 1e-9, "{}", p[0]);
}

#[test]
fn linear_combinations_of_independent_normals_are_exact() {
    // 0 < B + 2*O*D with D = 1.5 a constant: B + 3 O ~ N(1 + 3 * -0.5, sqrt(1 + 9 * 0.25)).
    let source = "b ~ normal(1, 1).\no ~ normal(-0.5, 0.5).\nd(1.5).\nq :- d(D), 0 < b + 2 * o * D.\nquery(q).\n";
    let p = exact(source);
    let (mean, sigma) = (1.0 - 1.5, (1.0f64 + 9.0 * 0.25).sqrt());
    let expected = normal_sf((0.0 - mean) / sigma);
    assert!((p[0] - expected).abs() < 1e-12, "{} vs {expected}", p[0]);
}

#[test]
fn the_testbed_constitution_by_hand() {
    // P = P(not red) * P(distance > 0.1) * P(not green or velocity < 0.8)
    //   = 0.8 * (1 - Φ((0.1 - 1.0) / 0.2)) * (1 - 0.1 * (1 - Φ((0.8 - 0.3) / 0.1)))
    //   = 0.8 * Φ(4.5) * (1 - 0.1 * (1 - Φ(5)))
    let source = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../examples/testbed/testbed_literal.coco"
    ))
    .unwrap_or_else(|e| panic!("{e}"));
    let p = exact(&source);
    let expected = 0.8 * normal_cdf(4.5) * (1.0 - 0.1 * normal_sf(5.0));
    assert!((p[0] - expected).abs() < 1e-12, "{} vs {expected}", p[0]);
    assert!((p[0] - 0.799_997_258_9).abs() < 1e-9);
}

#[test]
fn nonlinear_comparisons_fall_back_to_seeded_sampling() {
    let source = "a ~ normal(0, 1).\nb ~ normal(0, 1).\np :- a * b > 0.5.\ns :- a > 0, a < 1.\nquery(p).\nquery(s).\n";
    let config = CompileConfig {
        samples: Some(20_000),
        seed: Some(7),
        ..CompileConfig::default()
    };
    let (first, estimated) = answers(source, &config);
    assert!(estimated);
    let (second, _) = answers(source, &config);
    assert_eq!(first, second, "the same seed gives the same estimate");
    // s is a plain interval of a: it shares a with the sampled p, but its own circuit needs no draw, so
    // it is exact (to rounding), not an estimate.
    let exact_s = normal_cdf(1.0) - 0.5;
    assert!(
        (first[1].1 - exact_s).abs() < 1e-12,
        "{} vs {exact_s}",
        first[1].1
    );
    let (other_seed, _) = answers(
        source,
        &CompileConfig {
            seed: Some(8),
            ..config
        },
    );
    assert_ne!(first, other_seed);
}

#[test]
fn only_queries_that_depend_on_draws_are_estimates() {
    let source = "a ~ normal(0, 1).\nb ~ normal(0, 1).\nd ~ normal(3, 1).\np :- a * b > 0.5.\ns :- d > 2, d < 5.\n0.5::coin.\nquery(p).\nquery(s).\nquery(coin).\n";
    let (file, _) = coco_grammar::parse(coco_grammar::FileId::default(), source);
    let (compiled, diagnostics) =
        testing::compile_program(&file, &BTreeMap::new(), &CompileConfig::default());
    let compiled = compiled.unwrap_or_else(|| panic!("{diagnostics:?}"));
    assert!(compiled.samples.is_some());
    let estimated: Vec<(String, bool)> = compiled
        .queries
        .iter()
        .map(|q| (q.text.clone(), q.estimated))
        .collect();
    assert_eq!(
        estimated,
        vec![
            ("p".to_string(), true),
            ("s".to_string(), false),
            ("coin".to_string(), false)
        ]
    );
}

/// Which queries of a compiled program are marked as estimates.
fn estimated_queries(source: &str) -> Vec<(String, bool)> {
    let (file, _) = coco_grammar::parse(coco_grammar::FileId::default(), source);
    let (compiled, diagnostics) =
        testing::compile_program(&file, &BTreeMap::new(), &CompileConfig::default());
    let compiled = compiled.unwrap_or_else(|| panic!("{diagnostics:?}"));
    compiled
        .queries
        .iter()
        .map(|q| (q.text.clone(), q.estimated))
        .collect()
}

#[test]
fn only_queries_whose_circuit_samples_are_estimates() {
    // `both` needs the product (inexact) and the interval of a jointly: sampled, with a and b drawn
    // together. `s` and `t` use a and b alone: exact, although they share variables with the product.
    let source = "a ~ normal(0, 1).\nb ~ normal(0, 1).\np :- a * b > 0.5.\ns :- a > 0.\nt :- b < 1.\nboth :- p, s.\nquery(p).\nquery(s).\nquery(t).\nquery(both).\n";
    let marks = estimated_queries(source);
    assert_eq!(
        marks,
        vec![
            ("p".to_string(), true),
            ("s".to_string(), false),
            ("t".to_string(), false),
            ("both".to_string(), true),
        ]
    );
    let config = CompileConfig {
        samples: Some(20_000),
        seed: Some(3),
        ..CompileConfig::default()
    };
    let (values, _) = answers(source, &config);
    assert!((values[1].1 - 0.5).abs() < 1e-12);
    assert!((values[2].1 - normal_cdf(1.0)).abs() < 1e-12);
    // P(a b > 0.5, a > 0) = P(a b > 0.5) / 2 by symmetry; the joint draws must agree within noise.
    let standard_error = (values[3].1 * (1.0 - values[3].1) / 20_000.0).sqrt();
    assert!((values[3].1 - values[0].1 / 2.0).abs() < 5.0 * standard_error + 0.01);
    // Evidence that needs a draw makes every query sampled (they are conditioned on it jointly).
    let with_evidence = format!("{source}evidence(p, true).\n");
    assert!(estimated_queries(&with_evidence).iter().all(|(_, e)| *e));
}

#[test]
fn monte_carlo_draws_survive_the_compiled_program_file() {
    // A product (sampled), a quotient with a constant and `sqrt` (sampled with it, sharing a), and an
    // exact interval: the file keeps the seed, the count and the sampled comparisons, and the reader
    // draws the same columns again, with each query's exactness.
    let source = "a ~ normal(0, 1).\nb ~ uniform(0, 2).\np :- a * b > 0.5.\nq :- a / 2 + sqrt(b) < 1.\ns :- b > 1.\nquery(p).\nquery(q).\nquery(s).\n";
    let (file, _) = coco_grammar::parse(coco_grammar::FileId::default(), source);
    let config = CompileConfig {
        samples: Some(3_000),
        seed: Some(11),
        ..CompileConfig::default()
    };
    let (compiled, diagnostics) = testing::compile_program(&file, &BTreeMap::new(), &config);
    let compiled = compiled.unwrap_or_else(|| panic!("{diagnostics:?}"));
    let samples = compiled.samples.as_ref().expect("sampled");
    let text = compiled.to_text();
    assert!(text.contains("draws 3000 11\n"), "{text}");
    assert!(text.contains("query 0 estimate p\n"), "{text}");
    let reloaded =
        coco_compiler::CompiledProgram::from_text(&text).unwrap_or_else(|e| panic!("{e}"));
    let again = reloaded.samples.as_ref().expect("the draws are read back");
    assert_eq!(again.n_samples, 3_000);
    assert_eq!(again.seed, 11);
    assert_eq!(
        again.columns, samples.columns,
        "the same draws from the file"
    );
    let marks = |program: &coco_compiler::CompiledProgram| -> Vec<(String, bool)> {
        program
            .queries
            .iter()
            .map(|q| (q.text.clone(), q.estimated))
            .collect()
    };
    assert_eq!(marks(&reloaded), marks(&compiled));
    assert_eq!(marks(&compiled)[2], ("s".to_string(), false));
    // A file whose draws are damaged is an error with its line, not a wrong answer.
    let damaged = text.replace("draws 3000 11", "draws 3000");
    let error = coco_compiler::CompiledProgram::from_text(&damaged)
        .err()
        .unwrap_or_default();
    assert!(error.contains("expected a seed"), "{error}");
    let no_draws: String = text
        .lines()
        .filter(|line| !line.starts_with("draw"))
        .map(|line| format!("{line}\n"))
        .collect();
    let error = coco_compiler::CompiledProgram::from_text(&no_draws)
        .err()
        .unwrap_or_default();
    assert!(error.contains("reads input column"), "{error}");
}
