//! The Monte Carlo fallback for comparisons that have no exact form (a product of random variables, a
//! comparison of two non-normal variables, a random variable shared by a combination and another
//! comparison).
//!
//! The random variables of such comparisons, and every comparison that mentions one of them (they are not
//! independent of each other), are sampled jointly: N seeded draws of all those variables, each sampled
//! comparison evaluated per draw to 0 or 1. Each sampled comparison becomes a Boolean variable whose weight
//! is an input column holding those 0/1 values, so the circuit is still compiled once and the discrete
//! part stays exact; the batch evaluator runs it over the N draws as if they were cells, and the estimate
//! is the mean over draws (Rao-Blackwellised: only the continuous part is sampled).

use crate::ground::builtins;
use crate::ground::term::T;
use crate::ground::{AtomId, Dist, GroundProgram, Param};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Beta, Distribution, Exp, Normal, Uniform};
use std::collections::{BTreeMap, BTreeSet, HashMap};

/// The 0/1 columns of the sampled comparisons, one value per draw.
#[derive(Clone, Debug, PartialEq)]
pub struct SampleTable {
    pub n_samples: usize,
    pub seed: u64,
    /// `columns[k][draw]` for the k-th sampled comparison, in the order of `comparisons`.
    pub columns: Vec<Vec<f64>>,
    /// The comparison ids, in column order.
    pub comparisons: Vec<u32>,
}

/// The random-variable atoms a ground arithmetic term mentions.
pub(crate) fn random_atoms(
    program: &GroundProgram,
    atom_ids: &HashMap<&T, AtomId>,
    term: &T,
    out: &mut BTreeSet<AtomId>,
) {
    if let Some(&atom) = atom_ids.get(term) {
        if program.random_vars.contains_key(&atom) {
            out.insert(atom);
            return;
        }
    }
    for arg in term.args() {
        random_atoms(program, atom_ids, arg, out);
    }
}

/// Draws the variables and evaluates the comparisons. `Err` names a variable whose parameters come from a
/// map (sampling those per cell is not supported).
pub(crate) fn sample(
    program: &GroundProgram,
    atom_ids: &HashMap<&T, AtomId>,
    comparisons: &[u32],
    variables: &BTreeSet<AtomId>,
    n_samples: usize,
    seed: u64,
) -> Result<SampleTable, String> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut draws: BTreeMap<AtomId, Vec<f64>> = BTreeMap::new();
    for &atom in variables {
        let Some(rv) = program.random_vars.get(&atom) else {
            continue;
        };
        let constant = |p: Param| match p {
            Param::Const(value) => Ok(value),
            Param::Input(_) => Err(format!(
                "`{}` has parameters from the map",
                program.atom_text(atom)
            )),
        };
        let values: Vec<f64> = match rv.dist {
            Dist::Normal(mu, sigma) => {
                let normal =
                    Normal::new(constant(mu)?, constant(sigma)?).map_err(|e| e.to_string())?;
                (0..n_samples).map(|_| normal.sample(&mut rng)).collect()
            }
            Dist::Uniform(lo, hi) => {
                let (lo, hi) = (constant(lo)?, constant(hi)?);
                if lo.partial_cmp(&hi) != Some(std::cmp::Ordering::Less) {
                    return Err("uniform with lo >= hi".to_string());
                }
                let uniform = Uniform::new(lo, hi);
                (0..n_samples).map(|_| uniform.sample(&mut rng)).collect()
            }
            Dist::Beta(a, b) => {
                let beta = Beta::new(constant(a)?, constant(b)?).map_err(|e| e.to_string())?;
                (0..n_samples).map(|_| beta.sample(&mut rng)).collect()
            }
            Dist::Exponential(rate) => {
                let exp = Exp::new(constant(rate)?).map_err(|e| e.to_string())?;
                (0..n_samples).map(|_| exp.sample(&mut rng)).collect()
            }
        };
        draws.insert(atom, values);
    }
    let mut columns = Vec::with_capacity(comparisons.len());
    for &id in comparisons {
        let Some((comparison, _)) = program.comparisons.get(id as usize) else {
            continue;
        };
        let mut column = Vec::with_capacity(n_samples);
        for draw in 0..n_samples {
            let lhs = substitute(atom_ids, &comparison.lhs, &draws, draw);
            let rhs = substitute(atom_ids, &comparison.rhs, &draws, draw);
            let holds = match (
                builtins::eval(&program.interner, &lhs, &|_| false),
                builtins::eval(&program.interner, &rhs, &|_| false),
            ) {
                (Ok(a), Ok(b)) => {
                    crate::ground::compare(comparison.op.op(), a.as_f64(), b.as_f64())
                }
                // Undefined arithmetic in a draw (a log of a negative draw): the comparison fails there.
                _ => false,
            };
            column.push(if holds { 1.0 } else { 0.0 });
        }
        columns.push(column);
    }
    Ok(SampleTable {
        n_samples,
        seed,
        columns,
        comparisons: comparisons.to_vec(),
    })
}

fn substitute(
    atom_ids: &HashMap<&T, AtomId>,
    term: &T,
    draws: &BTreeMap<AtomId, Vec<f64>>,
    draw: usize,
) -> T {
    if let Some(&atom) = atom_ids.get(term) {
        if let Some(value) = draws.get(&atom).and_then(|values| values.get(draw)) {
            return T::float(*value);
        }
    }
    match term {
        T::Compound(functor, args) => T::Compound(
            *functor,
            args.iter()
                .map(|arg| substitute(atom_ids, arg, draws, draw))
                .collect(),
        ),
        other => other.clone(),
    }
}
