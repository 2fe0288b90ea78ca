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
use crate::ground::term::{Interner, T};
use crate::ground::{AtomId, Dist, GroundProgram, Param};
use coco_grammar::ast::CompareOp;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Beta, Distribution, Exp, Normal, Uniform};
use std::collections::{BTreeSet, HashMap};

/// The 0/1 columns of the sampled comparisons, one value per draw, and what they were drawn from.
#[derive(Clone, Debug, PartialEq)]
pub struct SampleTable {
    pub n_samples: usize,
    pub seed: u64,
    /// `columns[k][draw]` for the k-th sampled comparison, in the order of `comparisons`.
    pub columns: Vec<Vec<f64>>,
    /// The comparison ids, in column order (positions `0..k` in a table read from a file).
    pub comparisons: Vec<u32>,
    /// The random variables and comparisons, enough to draw `columns` again from `seed`: what the
    /// compiled-program file keeps instead of the columns themselves.
    pub spec: SampleSpec,
}

/// A sampled random variable: its name and its distribution (constant parameters only).
#[derive(Clone, Debug, PartialEq)]
pub struct SampledVar {
    pub name: String,
    pub dist: SampledDist,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SampledDist {
    Normal(f64, f64),
    Uniform(f64, f64),
    Beta(f64, f64),
    Exponential(f64),
}

/// An arithmetic term of a sampled comparison, over the sampled variables.
#[derive(Clone, Debug, PartialEq)]
pub enum DrawTerm {
    Int(i64),
    Float(f64),
    /// The sampled variable at this position of [`SampleSpec::variables`].
    Var(usize),
    Atom(String),
    Call(String, Vec<DrawTerm>),
}

/// A sampled comparison `lhs op rhs`.
#[derive(Clone, Debug, PartialEq)]
pub struct SampledComparison {
    pub op: CompareOp,
    pub lhs: DrawTerm,
    pub rhs: DrawTerm,
}

/// The draws' specification: N seeded draws of `variables` (each variable's N values in turn, from one
/// ChaCha8 stream), every comparison evaluated per draw.
#[derive(Clone, Debug, PartialEq)]
pub struct SampleSpec {
    pub n_samples: usize,
    pub seed: u64,
    pub variables: Vec<SampledVar>,
    pub comparisons: Vec<SampledComparison>,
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
    let spec = specification(program, atom_ids, comparisons, variables, n_samples, seed)?;
    let mut table = spec.draw()?;
    table.comparisons = comparisons.to_vec();
    Ok(table)
}

/// The specification of the draws, from the ground program.
fn specification(
    program: &GroundProgram,
    atom_ids: &HashMap<&T, AtomId>,
    comparisons: &[u32],
    variables: &BTreeSet<AtomId>,
    n_samples: usize,
    seed: u64,
) -> Result<SampleSpec, String> {
    let mut position: HashMap<AtomId, usize> = HashMap::new();
    let mut sampled_vars = Vec::with_capacity(variables.len());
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
        let dist = match rv.dist {
            Dist::Normal(mu, sigma) => SampledDist::Normal(constant(mu)?, constant(sigma)?),
            Dist::Uniform(lo, hi) => SampledDist::Uniform(constant(lo)?, constant(hi)?),
            Dist::Beta(a, b) => SampledDist::Beta(constant(a)?, constant(b)?),
            Dist::Exponential(rate) => SampledDist::Exponential(constant(rate)?),
        };
        position.insert(atom, sampled_vars.len());
        sampled_vars.push(SampledVar {
            name: program.atom_text(atom),
            dist,
        });
    }
    let mut sampled_comparisons = Vec::with_capacity(comparisons.len());
    for &id in comparisons {
        let Some((comparison, _)) = program.comparisons.get(id as usize) else {
            continue;
        };
        let convert = |term: &T| draw_term(program, atom_ids, &position, term);
        sampled_comparisons.push(SampledComparison {
            op: comparison.op.op(),
            lhs: convert(&comparison.lhs),
            rhs: convert(&comparison.rhs),
        });
    }
    Ok(SampleSpec {
        n_samples,
        seed,
        variables: sampled_vars,
        comparisons: sampled_comparisons,
    })
}

/// A ground arithmetic term with the sampled variables replaced by their positions.
fn draw_term(
    program: &GroundProgram,
    atom_ids: &HashMap<&T, AtomId>,
    position: &HashMap<AtomId, usize>,
    term: &T,
) -> DrawTerm {
    if let Some(k) = atom_ids.get(term).and_then(|atom| position.get(atom)) {
        return DrawTerm::Var(*k);
    }
    match term {
        T::Int(value) => DrawTerm::Int(*value),
        T::Float(bits) => DrawTerm::Float(f64::from_bits(*bits)),
        T::Compound(functor, args) => DrawTerm::Call(
            program.interner.name(*functor).to_string(),
            args.iter()
                .map(|arg| draw_term(program, atom_ids, position, arg))
                .collect(),
        ),
        T::Atom(sym) | T::Str(sym) => DrawTerm::Atom(program.interner.name(*sym).to_string()),
        // A variable cannot be in a ground comparison; it evaluates to nothing (the draw fails).
        T::Var(_) => DrawTerm::Atom("_".to_string()),
    }
}

impl SampleSpec {
    /// Draws the variables and evaluates every comparison per draw: the same columns from the same
    /// specification, on every machine. `Err` for an invalid distribution (a uniform with lo >= hi).
    pub fn draw(&self) -> Result<SampleTable, String> {
        let n_samples = self.n_samples;
        let mut rng = ChaCha8Rng::seed_from_u64(self.seed);
        let mut draws: Vec<Vec<f64>> = Vec::with_capacity(self.variables.len());
        for var in &self.variables {
            let values: Vec<f64> = match var.dist {
                SampledDist::Normal(mu, sigma) => {
                    let normal = Normal::new(mu, sigma).map_err(|e| e.to_string())?;
                    (0..n_samples).map(|_| normal.sample(&mut rng)).collect()
                }
                SampledDist::Uniform(lo, hi) => {
                    if lo.partial_cmp(&hi) != Some(std::cmp::Ordering::Less) {
                        return Err("uniform with lo >= hi".to_string());
                    }
                    let uniform = Uniform::new(lo, hi).map_err(|e| e.to_string())?;
                    (0..n_samples).map(|_| uniform.sample(&mut rng)).collect()
                }
                SampledDist::Beta(a, b) => {
                    let beta = Beta::new(a, b).map_err(|e| e.to_string())?;
                    (0..n_samples).map(|_| beta.sample(&mut rng)).collect()
                }
                SampledDist::Exponential(rate) => {
                    let exp = Exp::new(rate).map_err(|e| e.to_string())?;
                    (0..n_samples).map(|_| exp.sample(&mut rng)).collect()
                }
            };
            draws.push(values);
        }
        let mut interner = Interner::default();
        let mut columns = Vec::with_capacity(self.comparisons.len());
        for comparison in &self.comparisons {
            let mut column = Vec::with_capacity(n_samples);
            for draw in 0..n_samples {
                let lhs = to_term(&mut interner, &comparison.lhs, &draws, draw);
                let rhs = to_term(&mut interner, &comparison.rhs, &draws, draw);
                let holds = match (
                    builtins::eval(&interner, &lhs, &|_| false),
                    builtins::eval(&interner, &rhs, &|_| false),
                ) {
                    (Ok(a), Ok(b)) => crate::ground::compare(comparison.op, a.as_f64(), b.as_f64()),
                    // Undefined arithmetic in a draw (a log of a negative draw): the comparison fails there.
                    _ => false,
                };
                column.push(if holds { 1.0 } else { 0.0 });
            }
            columns.push(column);
        }
        Ok(SampleTable {
            n_samples,
            seed: self.seed,
            columns,
            comparisons: (0..self.comparisons.len() as u32).collect(),
            spec: self.clone(),
        })
    }
}

/// The term of one draw: each sampled variable replaced by its value in that draw.
fn to_term(interner: &mut Interner, term: &DrawTerm, draws: &[Vec<f64>], draw: usize) -> T {
    match term {
        DrawTerm::Int(value) => T::Int(*value),
        DrawTerm::Float(value) => T::float(*value),
        DrawTerm::Var(k) => T::float(
            draws
                .get(*k)
                .and_then(|values| values.get(draw))
                .copied()
                .unwrap_or(f64::NAN),
        ),
        DrawTerm::Atom(name) => T::Atom(interner.intern(name)),
        DrawTerm::Call(name, args) => {
            let functor = interner.intern(name);
            T::Compound(
                functor,
                args.iter()
                    .map(|arg| to_term(interner, arg, draws, draw))
                    .collect(),
            )
        }
    }
}
