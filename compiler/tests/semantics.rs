//! Differential test of exact inference: thousands of random small ProbLog programs (probabilistic facts,
//! annotated disjunctions, rules with positive recursion and stratified negation, evidence) evaluated by the
//! whole pipeline (parse, ground, compile, circuit) and by a brute-force oracle that enumerates every
//! possible world of the choices and computes each world's stratified least model directly from the
//! generated structure. The two must agree to 1e-9. The same program is written in several ProbLog forms
//! that must mean the same: a fifth of the body literals are meta-calls (`call(a3)`, `\+ call(a3)`), a
//! fifth all-solutions tests (`findall(x, a3, [_ | _])` for `a3`, `findall(x, a3, [])` for `\+ a3`, which
//! hold in the same worlds whatever the number of proofs; only over atoms that reach no cycle and no other
//! collection, and only while a rule's collected atoms have at most 16 proofs together, so that no program
//! passes the documented limit on collected proofs), a third of the facts are non-ground facts called with
//! a constant (`0.3::f2(_).` and `a1 :- f2(7).`), and a quarter of the rules have a head
//! argument that the caller binds (`r4(Y) :- a0.` and `a2 :- r4(4).`). A second property compares the most
//! probable explanation (`coco mpe`) with the best world of the same enumeration, on the plain form.

// Benchmarks and tests may do IO; the crate itself may not (compiler/clippy.toml).
#![allow(clippy::disallowed_methods, clippy::disallowed_macros)]
#![allow(clippy::panic, clippy::unwrap_used, clippy::expect_used)]

use coco_compiler::testing;
use proptest::prelude::*;

const N_ATOMS: usize = 6;

/// The documented limit on the uncertain proofs one all-solutions call collects (E0406); the generator
/// keeps every rule's collected atoms within it together, so a rule has at most `2^16` selections.
const MAX_COLLECTED_PROOFS: usize = 16;

#[derive(Clone, Debug)]
enum Source {
    /// `p::a_i.`
    Fact(usize, f64),
    /// `p1::a_i; p2::a_j.`
    Disjunction(Vec<(usize, f64)>),
    /// `[p::] a_i :- body.` with literals (atom, positive).
    Rule(usize, Option<f64>, Vec<(usize, bool)>),
}

#[derive(Clone, Debug)]
struct Program {
    sources: Vec<Source>,
    query: usize,
    evidence: Option<(usize, bool)>,
}

fn prob() -> impl Strategy<Value = f64> {
    (1u32..10).prop_map(|k| k as f64 / 10.0)
}

/// Atom i lives in stratum i / 2: negation only refers to lower strata, positive literals to any atom of
/// the same or a lower stratum (so positive cycles occur, negative ones cannot).
fn source() -> impl Strategy<Value = Source> {
    prop_oneof![
        (0..N_ATOMS, prob()).prop_map(|(a, p)| Source::Fact(a, p)),
        (0..N_ATOMS, 0..N_ATOMS, 1u32..5, 1u32..5).prop_map(|(a, b, x, y)| {
            Source::Disjunction(vec![(a, x as f64 / 10.0), (b, y as f64 / 10.0)])
        }),
        (
            0..N_ATOMS,
            proptest::option::of(prob()),
            proptest::collection::vec((0..N_ATOMS, any::<bool>()), 1..4)
        )
            .prop_map(|(head, p, body)| {
                let stratum = head / 2;
                let body = body
                    .into_iter()
                    .map(|(atom, positive)| {
                        if positive {
                            (atom.min(stratum * 2 + 1), true)
                        } else if stratum == 0 {
                            (atom % 2, true).min((head, true))
                        } else {
                            (atom % (stratum * 2), false)
                        }
                    })
                    .collect();
                Source::Rule(head, p, body)
            }),
    ]
}

fn program() -> impl Strategy<Value = Program> {
    (
        proptest::collection::vec(source(), 1..9),
        0..N_ATOMS,
        proptest::option::of((0..N_ATOMS, any::<bool>())),
    )
        .prop_map(|(sources, query, evidence)| Program {
            sources,
            query,
            evidence,
        })
}

/// The program's text; `variants` writes some facts, rules and literals in the other ProbLog forms (module
/// documentation), the plain form otherwise.
fn text(program: &Program, variants: bool) -> String {
    let collectable = collectable_atoms(program);
    let proofs = proof_bounds(program);
    let mut out = String::new();
    for (idx, source) in program.sources.iter().enumerate() {
        match source {
            // A non-ground probabilistic fact, grounded for the one constant its caller passes.
            Source::Fact(a, p) if variants && idx % 3 == 1 => {
                out.push_str(&format!("{p}::f{idx}(_).\na{a} :- f{idx}({}).\n", idx + 5))
            }
            Source::Fact(a, p) => out.push_str(&format!("{p}::a{a}.\n")),
            Source::Disjunction(choices) => {
                let parts: Vec<String> =
                    choices.iter().map(|(a, p)| format!("{p}::a{a}")).collect();
                out.push_str(&format!("{}.\n", parts.join("; ")));
            }
            Source::Rule(head, p, body) => {
                // What is left of the limit on collected proofs for this rule's `findall/3` literals.
                let mut budget = MAX_COLLECTED_PROOFS;
                let lits: Vec<String> = body
                    .iter()
                    .enumerate()
                    .map(|(position, (a, positive))| {
                        // Some literals go through a meta-call or `findall/3`, which must mean the same.
                        // `findall/3` only over an atom whose proofs can be listed (`collectable_atoms`)
                        // and are few enough (`proof_bounds`).
                        let form = match (head + position + a) % 5 {
                            1 if !collectable[*a] || proofs[*a] > budget => 4,
                            form if variants => form,
                            _ => 4,
                        };
                        if form == 1 {
                            budget -= proofs[*a];
                        }
                        match (form, *positive) {
                            (0, true) => format!("call(a{a})"),
                            (0, false) => format!("\\+ call(a{a})"),
                            (1, true) => format!("findall(x, a{a}, [_ | _])"),
                            (1, false) => format!("findall(x, a{a}, [])"),
                            (_, true) => format!("a{a}"),
                            (_, false) => format!("\\+ a{a}"),
                        }
                    })
                    .collect();
                let prefix = p.map(|p| format!("{p}::")).unwrap_or_default();
                if variants && idx % 4 == 2 {
                    // A head argument that only the caller binds.
                    out.push_str(&format!(
                        "{prefix}r{idx}(Y) :- {}.\na{head} :- r{idx}({idx}).\n",
                        lits.join(", ")
                    ));
                } else {
                    out.push_str(&format!("{prefix}a{head} :- {}.\n", lits.join(", ")));
                }
            }
        }
    }
    out.push_str(&format!("query(a{}).\n", program.query));
    if let Some((atom, value)) = program.evidence {
        out.push_str(&format!("evidence(a{atom}, {value}).\n"));
    }
    out
}

/// The atoms whose proofs `findall/3` may list: no cycle of the rules' dependencies can be reached from
/// them (CoCo refuses to collect the proofs of a cyclic goal, E0103), and no rule they depend on may
/// itself collect (nested collection multiplies the proofs: a goal over a list of `k` uncertain proofs
/// has up to `2^k` of its own, past the documented limit of 16 per call, E0406).
fn collectable_atoms(program: &Program) -> [bool; N_ATOMS] {
    let mut reach = [[false; N_ATOMS]; N_ATOMS];
    // Atoms with a rule that has a literal of the `findall/3` form (before this restriction).
    let mut collects = [false; N_ATOMS];
    for source in &program.sources {
        if let Source::Rule(head, _, body) = source {
            for (position, (atom, _)) in body.iter().enumerate() {
                reach[*head][*atom] = true;
                collects[*head] |= (head + position + atom) % 5 == 1;
            }
        }
    }
    for k in 0..N_ATOMS {
        for i in 0..N_ATOMS {
            for j in 0..N_ATOMS {
                reach[i][j] = reach[i][j] || (reach[i][k] && reach[k][j]);
            }
        }
    }
    // Listable: neither cyclic itself nor reaching a cyclic or collecting atom.
    let mut collectable = [true; N_ATOMS];
    for (atom, flag) in collectable.iter_mut().enumerate() {
        *flag = (0..N_ATOMS).all(|other| {
            !(reach[atom][other] || atom == other) || !(reach[other][other] || collects[other])
        });
    }
    collectable
}

/// An upper bound on the number of proofs of each collectable atom, as `findall/3` expands them down to the
/// choices (`ground/collect.rs`): one per fact or disjunct with that head, and per rule the product of
/// its positive literals' proofs (a negated literal is one leaf). `usize::MAX` for the other atoms. For
/// example three facts `a0` and `a3 :- a0, a0, a0.` give `a3` 27 proofs, past the limit of 16.
fn proof_bounds(program: &Program) -> [usize; N_ATOMS] {
    fn bound(
        atom: usize,
        program: &Program,
        collectable: &[bool; N_ATOMS],
        memo: &mut [Option<usize>; N_ATOMS],
    ) -> usize {
        if !collectable[atom] {
            return usize::MAX;
        }
        if let Some(known) = memo[atom] {
            return known;
        }
        let mut total = 0usize;
        for source in &program.sources {
            let count = match source {
                Source::Fact(a, _) => usize::from(*a == atom),
                Source::Disjunction(choices) => choices.iter().filter(|(a, _)| *a == atom).count(),
                Source::Rule(head, _, body) if *head == atom => body
                    .iter()
                    .filter(|(_, positive)| *positive)
                    // Collectable atoms reach no cycle: the recursion ends.
                    .fold(1usize, |product, (a, _)| {
                        product.saturating_mul(bound(*a, program, collectable, memo))
                    }),
                Source::Rule(..) => 0,
            };
            total = total.saturating_add(count);
        }
        memo[atom] = Some(total);
        total
    }
    let collectable = collectable_atoms(program);
    let mut memo = [None; N_ATOMS];
    std::array::from_fn(|atom| bound(atom, program, &collectable, &mut memo))
}

/// The oracle: P(query | evidence) by enumerating the worlds of all choices.
fn brute_force(program: &Program) -> Option<f64> {
    // Each source with a probability is one choice with its options and their probabilities.
    let mut options: Vec<Vec<f64>> = Vec::new();
    for source in &program.sources {
        match source {
            Source::Fact(_, p) | Source::Rule(_, Some(p), _) => options.push(vec![1.0 - p, *p]),
            Source::Disjunction(choices) => {
                let mut probs: Vec<f64> = choices.iter().map(|(_, p)| *p).collect();
                probs.push(1.0 - probs.iter().sum::<f64>());
                options.push(probs);
            }
            Source::Rule(_, None, _) => {}
        }
    }
    let mut joint = 0.0;
    let mut evidence_mass = 0.0;
    let mut world = vec![0usize; options.len()];
    loop {
        let weight: f64 = world
            .iter()
            .zip(&options)
            .map(|(&v, probs)| probs[v])
            .product();
        let model = least_model(program, &world);
        let evidence_ok = program
            .evidence
            .is_none_or(|(atom, value)| model[atom] == value);
        if evidence_ok {
            evidence_mass += weight;
            if model[program.query] {
                joint += weight;
            }
        }
        // Next world.
        let mut idx = 0;
        loop {
            if idx == world.len() {
                return (evidence_mass > 1e-12).then(|| joint / evidence_mass);
            }
            world[idx] += 1;
            if world[idx] < options[idx].len() {
                break;
            }
            world[idx] = 0;
            idx += 1;
        }
    }
}

fn least_model(program: &Program, world: &[usize]) -> Vec<bool> {
    // The facts and rules that are "on" in this world.
    let mut rules: Vec<(usize, Vec<(usize, bool)>)> = Vec::new();
    let mut choice = 0;
    for source in &program.sources {
        match source {
            Source::Fact(a, _) => {
                if world[choice] == 1 {
                    rules.push((*a, Vec::new()));
                }
                choice += 1;
            }
            Source::Disjunction(choices) => {
                if let Some((a, _)) = choices.get(world[choice]) {
                    rules.push((*a, Vec::new()));
                }
                choice += 1;
            }
            Source::Rule(head, Some(_), body) => {
                if world[choice] == 1 {
                    rules.push((*head, body.clone()));
                }
                choice += 1;
            }
            Source::Rule(head, None, body) => rules.push((*head, body.clone())),
        }
    }
    let mut model = vec![false; N_ATOMS];
    for stratum in 0..N_ATOMS.div_ceil(2) {
        loop {
            let mut changed = false;
            for (head, body) in &rules {
                if head / 2 != stratum || model[*head] {
                    continue;
                }
                if body
                    .iter()
                    .all(|(atom, positive)| model[*atom] == *positive)
                {
                    model[*head] = true;
                    changed = true;
                }
            }
            if !changed {
                break;
            }
        }
    }
    model
}

fn pipeline(source: &str) -> Result<Option<f64>, String> {
    let compiled = testing::compile_source(source)?;
    coco_compiler::Circuit::check_properties(&compiled.circuit)
        .map_err(|e| format!("circuit: {e}"))?;
    let values = compiled.circuit.evaluate(&[]);
    if compiled.evidence_probability(&values) <= 0.0 {
        return Ok(None);
    }
    let probabilities = compiled.probabilities(&values);
    match probabilities.as_slice() {
        [p] => Ok(Some(*p)),
        other => Err(format!("expected one answer, got {other:?}")),
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 3000, ..ProptestConfig::default() })]

    #[test]
    fn circuit_equals_brute_force(program in program()) {
        let source = text(&program, true);
        let expected = brute_force(&program);
        let actual = pipeline(&source).map_err(|e| TestCaseError::fail(format!("{e}\n{source}")))?;
        match (expected, actual) {
            (Some(e), Some(a)) => prop_assert!((e - a).abs() < 1e-9, "expected {e}, got {a} for\n{source}"),
            (None, None) => {}
            (e, a) => prop_assert!(false, "expected {e:?}, got {a:?} for\n{source}"),
        }
    }
}

/// The program that shows the limit `proof_bounds` keeps: three facts `a0`, `a3 :- a0, a0, a0.` (27 proofs)
/// and `a2 :- a0, a3.`, whose `a3` literal the variant form would write as `findall/3` (E0406 in CoCo).
/// The generator writes it plainly, and the pipeline agrees with the oracle.
#[test]
fn the_generator_collects_no_atom_past_the_limit_on_proofs() {
    let program = Program {
        sources: vec![
            Source::Fact(0, 0.3),
            Source::Fact(0, 0.4),
            Source::Fact(0, 0.5),
            Source::Rule(3, None, vec![(0, true), (0, true), (0, true)]),
            Source::Rule(2, None, vec![(0, true), (3, true)]),
        ],
        query: 2,
        evidence: None,
    };
    assert!(collectable_atoms(&program)[3]);
    assert_eq!(proof_bounds(&program)[3], 27);
    let source = text(&program, true);
    assert!(!source.contains("findall"), "{source}");
    // With `a3`'s third literal gone it has 9 proofs, within the limit: the same rule collects them.
    let within = Program {
        sources: vec![
            Source::Fact(0, 0.3),
            Source::Fact(0, 0.4),
            Source::Fact(0, 0.5),
            Source::Rule(3, None, vec![(0, true), (0, true)]),
            Source::Rule(2, None, vec![(0, true), (3, true)]),
        ],
        ..program.clone()
    };
    let collected = text(&within, true);
    assert!(collected.contains("findall(x, a3, [_ | _])"), "{collected}");
    for (program, source) in [(&program, source), (&within, collected)] {
        let expected = brute_force(program).unwrap();
        let actual = pipeline(&source).unwrap().unwrap();
        assert!(
            (expected - actual).abs() < 1e-9,
            "{expected} vs {actual} for\n{source}"
        );
    }
}

/// The oracle of the MPE: the largest probability of a world where the evidence holds, counting the
/// choices the grounder reaches (all atoms are queried): every fact, and a probabilistic rule whose
/// positive body atoms can all be derived at all.
fn brute_force_mpe(program: &Program) -> Option<f64> {
    let mut possible = [false; N_ATOMS];
    loop {
        let mut changed = false;
        for source in &program.sources {
            let head = match source {
                Source::Fact(a, _) => Some(*a),
                Source::Rule(head, _, body) if body.iter().all(|(a, pos)| !pos || possible[*a]) => {
                    Some(*head)
                }
                _ => None,
            };
            if let Some(head) = head {
                if !possible[head] {
                    possible[head] = true;
                    changed = true;
                }
            }
        }
        if !changed {
            break;
        }
    }
    let mut options: Vec<(Vec<f64>, bool)> = Vec::new();
    for source in &program.sources {
        match source {
            Source::Fact(_, p) => options.push((vec![1.0 - p, *p], true)),
            Source::Rule(_, Some(p), body) => {
                let relevant = body.iter().all(|(a, pos)| !pos || possible[*a]);
                options.push((vec![1.0 - p, *p], relevant));
            }
            _ => {}
        }
    }
    let mut best: Option<f64> = None;
    let mut world = vec![0usize; options.len()];
    loop {
        let weight: f64 = world
            .iter()
            .zip(&options)
            .filter(|(_, (_, relevant))| *relevant)
            .map(|(&v, (probs, _))| probs[v])
            .product();
        let model = least_model(program, &world);
        if program
            .evidence
            .is_none_or(|(atom, value)| model[atom] == value)
        {
            best = Some(best.map_or(weight, |b: f64| b.max(weight)));
        }
        let mut idx = 0;
        loop {
            if idx == world.len() {
                return best;
            }
            world[idx] += 1;
            if world[idx] < options[idx].0.len() {
                break;
            }
            world[idx] = 0;
            idx += 1;
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 1000, ..ProptestConfig::default() })]

    #[test]
    fn mpe_equals_the_best_world(program in program()) {
        // Annotated disjunctions are left out: ProbLog's MPE merges the heads nothing uses.
        let program = Program {
            sources: program
                .sources
                .into_iter()
                .filter(|source| !matches!(source, Source::Disjunction(_)))
                .collect(),
            ..program
        };
        let mut source = text(&program, false);
        for atom in 0..N_ATOMS {
            source.push_str(&format!("query(a{atom}).\n"));
        }
        let (file, _) = coco_grammar::parse(coco_grammar::FileId::default(), &source);
        let (explanation, diagnostics) = testing::most_probable_explanation_of(&file);
        let expected = brute_force_mpe(&program);
        match (expected, explanation) {
            (Some(e), Some(a)) => prop_assert!(
                (e - a.probability).abs() < 1e-12,
                "expected {e}, got {} for\n{source}", a.probability
            ),
            (None, None) => prop_assert!(
                diagnostics.iter().any(|d| d.code == coco_grammar::Code::ImpossibleEvidence),
                "{diagnostics:?}"
            ),
            (e, a) => prop_assert!(false, "expected {e:?}, got {a:?} ({diagnostics:?}) for\n{source}"),
        }
    }
}
