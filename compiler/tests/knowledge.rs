//! Differential tests of the knowledge compiler: for thousands of random small formulas over Boolean and
//! categorical variables (constant, input and normal-interval weights), the compiled circuit passes
//! `check_properties` and every root's value equals brute-force enumeration of worlds, by direct circuit
//! evaluation and through the tape; the circuit also survives a `to_text`/`from_text` round trip. A second
//! family builds wide, nested conjunctions and disjunctions of variable-disjoint parts (the chain path of
//! the compiler), each part a small random formula over its own variables. Large noisy-ors and conjunctions
//! check linear size and that compiling 100,000 facts does not overflow the test thread's stack.

// Benchmarks and tests may do IO; the crate itself may not (compiler/clippy.toml).
#![allow(clippy::disallowed_methods, clippy::disallowed_macros)]

use coco_compiler::testing::to_ddnnf;
use coco_compiler::testing::{
    probability_by_enumeration, Distribution, Formula, FormulaArena, FormulaId, InputId, RandomVar,
    Scalar, VarId, Weight,
};
use coco_compiler::{Circuit, Tape};
use proptest::prelude::*;

/// A formula shape; atoms name variables and values modulo the actual counts.
#[derive(Clone, Debug)]
enum Tree {
    Atom(u32, u32),
    Const(bool),
    Not(Box<Tree>),
    And(Vec<Tree>),
    Or(Vec<Tree>),
}

fn tree() -> impl Strategy<Value = Tree> {
    let leaf = prop_oneof![
        8 => (0u32..8, 0u32..4).prop_map(|(var, value)| Tree::Atom(var, value)),
        1 => any::<bool>().prop_map(Tree::Const),
    ];
    leaf.prop_recursive(5, 40, 4, |inner| {
        prop_oneof![
            inner.clone().prop_map(|t| Tree::Not(Box::new(t))),
            prop::collection::vec(inner.clone(), 1..4).prop_map(Tree::And),
            prop::collection::vec(inner, 1..4).prop_map(Tree::Or),
        ]
    })
}

/// Kind of variable: 0 Boolean constant, 1 Boolean input, 2 categorical constant, 3 normal intervals.
fn var_spec() -> impl Strategy<Value = (u8, Vec<f64>)> {
    let kind = prop_oneof![3 => Just(0u8), 3 => Just(1u8), 1 => Just(2u8), 1 => Just(3u8)];
    (kind, prop::collection::vec(0.01f64..1.0, 4))
}

fn make_var(idx: usize, kind: u8, raw: &[f64]) -> RandomVar {
    let name = format!("v{idx}");
    match kind {
        0 => RandomVar::boolean(name, raw.first().copied().unwrap_or(0.5)),
        1 => RandomVar::boolean_input(name, InputId(0)),
        2 => {
            let n = 3 + (idx % 2);
            let total: f64 = raw.iter().take(n).sum();
            RandomVar {
                weights: raw
                    .iter()
                    .take(n)
                    .map(|w| Weight::Const(w / total))
                    .collect(),
                name,
            }
        }
        _ => {
            let dist = Distribution::Normal {
                mu: Scalar::Input(InputId(1)),
                sigma: Scalar::Input(InputId(2)),
            };
            let bounds = [f64::NEG_INFINITY, -0.5, 0.25, 1.0, f64::INFINITY];
            let weights = bounds
                .windows(2)
                .map(|pair| Weight::Interval {
                    dist,
                    lo: pair[0],
                    hi: pair[1],
                })
                .collect();
            RandomVar { weights, name }
        }
    }
}

fn build(arena: &mut FormulaArena, tree: &Tree) -> FormulaId {
    match tree {
        Tree::Atom(var, value) => {
            let n_vars = arena.vars().len() as u32;
            let var = VarId(var % n_vars);
            let n_values = arena.var(var).map_or(1, RandomVar::n_values);
            arena.value(var, value % n_values)
        }
        Tree::Const(true) => arena.tru(),
        Tree::Const(false) => arena.fls(),
        Tree::Not(child) => {
            let child = build(arena, child);
            arena.not(child)
        }
        Tree::And(children) => {
            let children: Vec<FormulaId> =
                children.iter().map(|child| build(arena, child)).collect();
            arena.and(children)
        }
        Tree::Or(children) => {
            let children: Vec<FormulaId> =
                children.iter().map(|child| build(arena, child)).collect();
            arena.or(children)
        }
    }
}

/// A wide junction of parts; a leaf is a random formula over its own block of `n_local` variables.
#[derive(Clone, Debug)]
enum Wide {
    Leaf(Tree, u32),
    Junction {
        is_and: bool,
        negated: bool,
        parts: Vec<Wide>,
    },
}

fn wide() -> impl Strategy<Value = Wide> {
    let leaf = (tree(), 1u32..=2).prop_map(|(tree, n_local)| Wide::Leaf(tree, n_local));
    leaf.prop_recursive(3, 8, 6, |inner| {
        (
            any::<bool>(),
            prop::bool::weighted(0.2),
            prop::collection::vec(inner, 2..=6),
        )
            .prop_map(|(is_and, negated, parts)| Wide::Junction {
                is_and,
                negated,
                parts,
            })
    })
}

/// The arena's variables are handed out block by block, wrapping around when a large shape runs out (the
/// parts then share variables, which the compiler must handle too).
fn build_wide(arena: &mut FormulaArena, wide: &Wide, next_var: &mut u32) -> FormulaId {
    match wide {
        Wide::Leaf(tree, n_local) => {
            let n_vars = arena.vars().len() as u32;
            let base = *next_var;
            *next_var = (*next_var + n_local) % n_vars;
            let local = relabel(tree, base, *n_local, n_vars);
            build(arena, &local)
        }
        Wide::Junction {
            is_and,
            negated,
            parts,
        } => {
            let parts: Vec<FormulaId> = parts
                .iter()
                .map(|part| build_wide(arena, part, next_var))
                .collect();
            let junction = if *is_and {
                arena.and(parts)
            } else {
                arena.or(parts)
            };
            if *negated {
                arena.not(junction)
            } else {
                junction
            }
        }
    }
}

/// The tree with every atom's variable moved into the block `base .. base + n_local` (mod `n_vars`).
fn relabel(tree: &Tree, base: u32, n_local: u32, n_vars: u32) -> Tree {
    match tree {
        Tree::Atom(var, value) => Tree::Atom((base + var % n_local) % n_vars, *value),
        Tree::Const(value) => Tree::Const(*value),
        Tree::Not(child) => Tree::Not(Box::new(relabel(child, base, n_local, n_vars))),
        Tree::And(children) => Tree::And(
            children
                .iter()
                .map(|child| relabel(child, base, n_local, n_vars))
                .collect(),
        ),
        Tree::Or(children) => Tree::Or(
            children
                .iter()
                .map(|child| relabel(child, base, n_local, n_vars))
                .collect(),
        ),
    }
}

/// Compiles the roots and compares every root with enumeration, directly and through the tape.
fn check_against_enumeration(
    arena: &FormulaArena,
    roots: &[FormulaId],
    inputs: &[f64],
) -> Result<(), TestCaseError> {
    let circuit = to_ddnnf(arena, roots);
    prop_assert_eq!(circuit.check_properties(), Ok(()));
    let values = circuit.evaluate(inputs);
    let tape = Tape::new(&circuit);
    let columns: Vec<&[f64]> = inputs.iter().map(std::slice::from_ref).collect();
    let (mut scratch, mut tape_values) = (Vec::new(), Vec::new());
    tape.evaluate_chunk(&columns, 1, &mut scratch, &mut tape_values);
    for (root_idx, root) in roots.iter().enumerate() {
        let expected = probability_by_enumeration(arena, *root, inputs);
        let actual = values.get(root_idx).copied().unwrap_or(f64::NAN);
        prop_assert!(
            (actual - expected).abs() <= 1e-12,
            "root {}: {} vs {}",
            root_idx,
            actual,
            expected
        );
        let from_tape = tape_values.get(root_idx).copied().unwrap_or(f64::NAN);
        prop_assert!((from_tape - expected.clamp(0.0, 1.0)).abs() <= 1e-12);
    }
    prop_assert_eq!(Circuit::from_text(&circuit.to_text()), Ok(circuit));
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 600, ..ProptestConfig::default() })]

    #[test]
    fn wide_disjoint_junctions_equal_enumeration(
        specs in prop::collection::vec(var_spec(), 4..=11),
        shapes in prop::collection::vec(wide(), 1..=2),
        p in 0.0f64..=1.0,
        mu in -1.0f64..1.0,
        sigma in 0.1f64..2.0,
    ) {
        let mut arena = FormulaArena::new();
        for (idx, (kind, raw)) in specs.iter().enumerate() {
            arena.add_var(make_var(idx, *kind, raw));
        }
        let mut next_var = 0;
        let roots: Vec<FormulaId> = shapes
            .iter()
            .map(|shape| build_wide(&mut arena, shape, &mut next_var))
            .collect();
        check_against_enumeration(&arena, &roots, &[p, mu, sigma])?;
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 3000, ..ProptestConfig::default() })]

    #[test]
    fn circuit_equals_enumeration(
        specs in prop::collection::vec(var_spec(), 1..=8),
        trees in prop::collection::vec(tree(), 1..=3),
        p in 0.0f64..=1.0,
        mu in -1.0f64..1.0,
        sigma in 0.1f64..2.0,
    ) {
        let mut arena = FormulaArena::new();
        for (idx, (kind, raw)) in specs.iter().enumerate() {
            arena.add_var(make_var(idx, *kind, raw));
        }
        let roots: Vec<FormulaId> = trees.iter().map(|tree| build(&mut arena, tree)).collect();
        check_against_enumeration(&arena, &roots, &[p, mu, sigma])?;
    }
}

/// `or(f_1, ..., f_k)` and the noisy-or with causes `or(c_i & e_i)`: linear-size circuits.
#[test]
fn noisy_or_compiles_linearly() {
    for k in [10usize, 100, 400] {
        let mut arena = FormulaArena::new();
        let facts: Vec<FormulaId> = (0..k)
            .map(|idx| {
                let var = arena.add_var(RandomVar::boolean(format!("f{idx}"), 0.01));
                arena.boolean(var)
            })
            .collect();
        let plain = arena.or(facts.clone());
        let causes: Vec<FormulaId> = facts
            .iter()
            .enumerate()
            .map(|(idx, fact)| {
                let var = arena.add_var(RandomVar::boolean(format!("c{idx}"), 0.5));
                let cause = arena.boolean(var);
                arena.and([cause, *fact])
            })
            .collect();
        let noisy = arena.or(causes);
        let circuit = to_ddnnf(&arena, &[plain, noisy]);
        assert_eq!(circuit.check_properties(), Ok(()));
        // Both roots together: about 18 nodes and 30 edges per fact, with no quadratic term.
        assert!(
            circuit.n_nodes() <= 20 * k,
            "k = {k}: {} nodes",
            circuit.n_nodes()
        );
        assert!(
            circuit.n_edges() <= 40 * k,
            "k = {k}: {} edges",
            circuit.n_edges()
        );
        println!(
            "k = {k}: {} nodes, {} edges",
            circuit.n_nodes(),
            circuit.n_edges()
        );
        let values = circuit.evaluate(&[]);
        let expected_plain = 1.0 - 0.99f64.powi(k as i32);
        let expected_noisy = 1.0 - 0.995f64.powi(k as i32);
        assert!((values[0] - expected_plain).abs() < 1e-12);
        assert!((values[1] - expected_noisy).abs() < 1e-12);
    }
}

/// A disjunction and a conjunction of 100,000 facts compile on the test thread's ordinary stack (the chain
/// is built iteratively) to circuits of a few nodes per fact with the right values.
#[test]
fn hundred_thousand_facts_do_not_overflow_the_stack() {
    let k = 100_000;
    let mut arena = FormulaArena::new();
    let facts: Vec<FormulaId> = (0..k)
        .map(|idx| {
            let var = arena.add_var(RandomVar::boolean(format!("f{idx}"), 0.00001));
            arena.boolean(var)
        })
        .collect();
    let any = arena.or(facts.clone());
    let negated: Vec<FormulaId> = facts.iter().map(|fact| arena.not(*fact)).collect();
    let none = arena.and(negated);
    let circuit = to_ddnnf(&arena, &[any, none]);
    assert!(circuit.n_nodes() <= 10 * k, "{} nodes", circuit.n_nodes());
    let values = circuit.evaluate(&[]);
    let expected_none = 0.99999f64.powi(k as i32);
    assert!(
        (values[0] - (1.0 - expected_none)).abs() < 1e-9,
        "{values:?}"
    );
    assert!((values[1] - expected_none).abs() < 1e-9, "{values:?}");
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 32, max_global_rejects: 20_000, ..ProptestConfig::default() })]

    /// Connected junctions of 64 or more children over Boolean variables take the decision-diagram path
    /// (`knowledge/diagram.rs`); the circuit must equal enumeration. The children are random clauses
    /// (under a conjunction) or terms (under a disjunction) of four to six literals over a window of
    /// neighbouring variables among thirteen, with random signs: the shape of `q :- x_i, x_i+1.`, whose
    /// diagram stays under the diagram's cap (children of five to seven literals over any of ten
    /// variables went over it and fell back to branching), and long enough terms that the junction is
    /// not a tautology (short ones over few variables made the diagram the constant, so a broken
    /// diagram passed). Checked by breaking diagram.rs: with a node's two branches swapped this fails.
    #[test]
    fn long_connected_junctions_equal_enumeration(
        kinds in prop::collection::vec((0u8..2, 0.01f64..1.0), 13),
        parts in prop::collection::vec((0u32..9, 4u32..=6, any::<[bool; 6]>()), 72..=110),
        conjunction in any::<bool>(),
        p in 0.0f64..=1.0,
    ) {
        let mut arena = FormulaArena::new();
        for (idx, (kind, raw)) in kinds.iter().enumerate() {
            arena.add_var(make_var(idx, *kind, &[*raw]));
        }
        let children: Vec<FormulaId> = parts
            .iter()
            .map(|(start, len, signs)| {
                let literals: Vec<FormulaId> = (*start..(start + len).min(13))
                    .zip(signs)
                    .map(|(var, positive)| arena.value(VarId(var), u32::from(*positive)))
                    .collect();
                // (Not negated as a whole: a negated term is a clause of single literals, which the arena
                // flattens into the junction, and a literal beside its complement collapses it.)
                if conjunction { arena.or(literals) } else { arena.and(literals) }
            })
            .collect();
        let root = if conjunction { arena.and(children) } else { arena.or(children) };
        // Only junctions that are still long after simplification take the diagram path.
        prop_assume!(matches!(
            arena.formula(root),
            Formula::And(kept) | Formula::Or(kept) if kept.len() >= 64
        ));
        let negated = arena.not(root);
        // A variable the junction does not mention: `root | y` and `root & y` compile the junction in
        // the context the chain of their two groups gives it (not only in the root context).
        let other = arena.add_var(RandomVar::boolean("y", 0.3));
        let other = arena.boolean(other);
        let either = arena.or([root, other]);
        let both = arena.and([root, other]);
        let not_both = arena.not(both);
        let roots = [root, negated, either, both, not_both];
        check_against_enumeration(&arena, &roots, &[p, 0.0, 1.0])?;
    }
}

/// `q :- x_i, x_i+1.` for i = 1..k (a connected disjunction): the circuit grows linearly in k, and its
/// value is one minus the probability that no two neighbours are both true (a two-state recurrence).
#[test]
fn long_connected_disjunction_compiles_linearly() {
    for k in [200usize, 800, 3200] {
        let mut arena = FormulaArena::new();
        let p = 0.3;
        let facts: Vec<FormulaId> = (0..=k)
            .map(|idx| {
                let var = arena.add_var(RandomVar::boolean(format!("x{idx}"), p));
                arena.boolean(var)
            })
            .collect();
        let pairs: Vec<FormulaId> = facts
            .windows(2)
            .map(|pair| arena.and([pair[0], pair[1]]))
            .collect();
        let any = arena.or(pairs);
        let circuit = to_ddnnf(&arena, &[any]);
        assert_eq!(circuit.check_properties(), Ok(()));
        assert!(
            circuit.n_nodes() <= 12 * k,
            "k = {k}: {} nodes",
            circuit.n_nodes()
        );
        // No two neighbours true among the first i facts, ending in false (a) or true (b).
        let (mut a, mut b) = (1.0 - p, p);
        for _ in 0..k {
            (a, b) = ((a + b) * (1.0 - p), a * p);
        }
        let values = circuit.evaluate(&[]);
        assert!(
            (values[0] - (1.0 - a - b)).abs() < 1e-12,
            "k = {k}: {values:?}"
        );
    }
}
