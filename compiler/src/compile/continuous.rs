//! Exact treatment of comparisons on continuous random variables.
//!
//! Each comparison is brought to the form `sum_i a_i * X_i + c  op  0`. With one random variable it is a
//! threshold on that variable: all thresholds compared against one variable partition the real line into
//! intervals, and the variable becomes one categorical variable whose values are those intervals (weights
//! `P(lo < X <= hi)`), so `d > 2, d < 5` is the interval (2, 5] and not a product of two independent events.
//! A linear combination of several independent normals with constant parameters used in no other
//! comparison is itself a normal, `N(sum a_i mu_i + c, sqrt(sum a_i^2 sigma_i^2))`, compared with 0. Anything
//! else (a product of random variables, a shared variable in a combination, non-normal sums) has no exact
//! form here and is reported, so that the caller can estimate it by sampling.

use crate::ground::{AtomId, CompareOpKey, Dist, GroundProgram, Lit, Param};
use crate::logic::{Distribution, FormulaArena, InputId, RandomVar, Scalar, VarId, Weight};
use coco_grammar::ast::CompareOp;
use std::collections::{BTreeMap, BTreeSet, HashMap};

use crate::ground::term::T;

/// A comparison as a formula: a conjunction over variables of "takes one of these values", and the
/// definedness conditions of the random variables it mentions (each a disjunction of proofs).
#[derive(Clone, Debug)]
pub(crate) struct ComparisonFormula {
    pub values: Vec<(VarId, Vec<u32>)>,
    pub conditions: Vec<Vec<Vec<Lit>>>,
}

#[derive(Default)]
pub(crate) struct Continuous {
    formulas: HashMap<u32, ComparisonFormula>,
    /// Comparisons with no exact form, with a reason (they are sampled).
    pub inexact: Vec<(u32, String)>,
    /// Comparisons sampled only because they share a variable with an inexact one.
    pub entangled: Vec<u32>,
    /// The draws of the sampled comparisons; their columns follow the map inputs.
    pub samples: Option<super::montecarlo::SampleTable>,
    /// Why sampling was impossible, when it was.
    pub sampling_error: Option<String>,
    /// The exact forms of the entangled comparisons: a query that needs no inexact comparison reads these
    /// instead of the draws, so it stays exact (`exact_mode`).
    exact_entangled: HashMap<u32, ComparisonFormula>,
    /// Whether `comparison` answers with the exact forms of entangled comparisons.
    pub exact_mode: bool,
}

/// How many draws the Monte Carlo fallback takes, with which seed, and where its input columns start.
#[derive(Clone, Copy, Debug)]
pub(crate) struct SamplingConfig {
    pub n_samples: usize,
    pub seed: u64,
    pub first_input: u32,
}

impl Continuous {
    pub fn comparison(&self, id: u32) -> Option<&ComparisonFormula> {
        if self.exact_mode {
            if let Some(exact) = self.exact_entangled.get(&id) {
                return Some(exact);
            }
        }
        self.formulas.get(&id)
    }

    /// Whether some comparison has both an exact and a sampled form (so queries may differ in exactness).
    pub fn has_entangled_exact_forms(&self) -> bool {
        !self.exact_entangled.is_empty()
    }
}

/// `sum coeffs[x] * x + constant`.
#[derive(Clone, Debug, Default)]
struct Linear {
    constant: f64,
    coeffs: BTreeMap<AtomId, f64>,
}

impl Linear {
    fn scale(mut self, factor: f64) -> Linear {
        self.constant *= factor;
        for coeff in self.coeffs.values_mut() {
            *coeff *= factor;
        }
        self
    }

    fn add(mut self, other: Linear) -> Linear {
        self.constant += other.constant;
        for (atom, coeff) in other.coeffs {
            *self.coeffs.entry(atom).or_insert(0.0) += coeff;
        }
        self.coeffs.retain(|_, coeff| *coeff != 0.0);
        self
    }
}

fn linearize(
    program: &GroundProgram,
    atom_ids: &HashMap<&T, AtomId>,
    term: &T,
) -> Result<Linear, String> {
    if let Some(&atom) = atom_ids.get(term) {
        if program.random_vars.contains_key(&atom) {
            return Ok(Linear {
                constant: 0.0,
                coeffs: BTreeMap::from([(atom, 1.0)]),
            });
        }
    }
    if let Some(value) = term.as_number() {
        return Ok(Linear {
            constant: value,
            coeffs: BTreeMap::new(),
        });
    }
    let name = term
        .functor()
        .map(|(sym, _)| program.interner.name(sym))
        .unwrap_or("");
    let args = term.args();
    let lin = |t: &T| linearize(program, atom_ids, t);
    match (name, args) {
        ("+", [a, b]) => Ok(lin(a)?.add(lin(b)?)),
        ("-", [a, b]) => Ok(lin(a)?.add(lin(b)?.scale(-1.0))),
        ("-", [a]) => Ok(lin(a)?.scale(-1.0)),
        ("+", [a]) => lin(a),
        ("*", [a, b]) => {
            let (x, y) = (lin(a)?, lin(b)?);
            if x.coeffs.is_empty() {
                Ok(y.scale(x.constant))
            } else if y.coeffs.is_empty() {
                Ok(x.scale(y.constant))
            } else {
                Err("a product of two random variables is not linear".to_string())
            }
        }
        ("/", [a, b]) => {
            let (x, y) = (lin(a)?, lin(b)?);
            if y.coeffs.is_empty() && y.constant != 0.0 {
                Ok(x.scale(1.0 / y.constant))
            } else {
                Err("a division by a random variable is not linear".to_string())
            }
        }
        _ => Err(format!(
            "`{}` is not a linear function of random variables",
            crate::ground::term::term_text(&program.interner, term)
        )),
    }
}

fn scalar(param: Param) -> Scalar {
    match param {
        Param::Const(value) => Scalar::Const(value),
        Param::Input(input) => Scalar::Input(InputId(input)),
    }
}

fn distribution(dist: &Dist) -> Distribution {
    match dist {
        Dist::Normal(mu, sigma) => Distribution::Normal {
            mu: scalar(*mu),
            sigma: scalar(*sigma),
        },
        Dist::Uniform(lo, hi) => Distribution::Uniform {
            lo: scalar(*lo),
            hi: scalar(*hi),
        },
        Dist::Beta(a, b) => Distribution::Beta {
            a: scalar(*a),
            b: scalar(*b),
        },
        Dist::Exponential(rate) => Distribution::Exponential {
            rate: scalar(*rate),
        },
    }
}

/// `x op t` after moving everything to one side: `a * X + c op 0` becomes a threshold on X.
fn threshold(op: CompareOp, coeff: f64, constant: f64) -> (CompareOp, f64) {
    let t = -constant / coeff;
    let op = if coeff < 0.0 {
        match op {
            CompareOp::Lt => CompareOp::Gt,
            CompareOp::Gt => CompareOp::Lt,
            CompareOp::Le => CompareOp::Ge,
            CompareOp::Ge => CompareOp::Le,
            other => other,
        }
    } else {
        op
    };
    (op, t)
}

/// Indices of the intervals (between sorted `cuts`) that satisfy `X op t` for a continuous X.
fn satisfying(cuts: &[f64], op: CompareOp, t: f64) -> Vec<u32> {
    let n_intervals = cuts.len() + 1;
    let lo = |i: usize| {
        if i == 0 {
            f64::NEG_INFINITY
        } else {
            cuts[i - 1]
        }
    };
    let hi = |i: usize| {
        if i == cuts.len() {
            f64::INFINITY
        } else {
            cuts[i]
        }
    };
    (0..n_intervals)
        .filter(|&i| match op {
            CompareOp::Lt | CompareOp::Le => hi(i) <= t,
            CompareOp::Gt | CompareOp::Ge => lo(i) >= t,
            CompareOp::Eq => false,
            CompareOp::Ne => true,
        })
        .map(|i| i as u32)
        .collect()
}

/// Analyses every comparison, creates the interval variables in the arena.
pub(crate) fn build(
    program: &GroundProgram,
    arena: &mut FormulaArena,
    sampling: SamplingConfig,
) -> Continuous {
    // Terms are looked up only to find random variables, so only theirs are indexed (a subquery's
    // compilation would otherwise index every atom of the program for each subquery).
    let atom_ids: HashMap<&T, AtomId> = program
        .random_vars
        .keys()
        .filter_map(|&atom| Some((program.atoms.get(atom as usize)?, atom)))
        .collect();
    let mut continuous = Continuous::default();
    // First pass: linear forms, and how many comparisons use each random variable.
    let mut forms = Vec::new();
    let mut uses: BTreeMap<AtomId, usize> = BTreeMap::new();
    for (id, (comparison, _)) in program.comparisons.iter().enumerate() {
        let form = linearize(program, &atom_ids, &comparison.lhs).and_then(|lhs| {
            Ok(lhs.add(linearize(program, &atom_ids, &comparison.rhs)?.scale(-1.0)))
        });
        if let Ok(form) = &form {
            for atom in form.coeffs.keys() {
                *uses.entry(*atom).or_insert(0) += 1;
            }
        }
        forms.push((id as u32, comparison.op, form));
    }
    // Which comparisons have no exact form; they and every comparison sharing a variable with them are
    // sampled jointly.
    let mut inexact: BTreeMap<u32, String> = BTreeMap::new();
    for (id, _, form) in &forms {
        match form {
            Err(reason) => {
                inexact.insert(*id, reason.clone());
            }
            Ok(form) if form.coeffs.len() >= 2 => {
                if let Err(reason) = derived_normal(program, form, &uses) {
                    inexact.insert(*id, reason);
                }
            }
            Ok(_) => {}
        }
    }
    let mut sampled: BTreeSet<u32> = inexact.keys().copied().collect();
    let mut sampled_vars: BTreeSet<AtomId> = BTreeSet::new();
    let mut comparison_vars: Vec<BTreeSet<AtomId>> = Vec::new();
    for (comparison, _) in &program.comparisons {
        let mut vars = BTreeSet::new();
        super::montecarlo::random_atoms(program, &atom_ids, &comparison.lhs, &mut vars);
        super::montecarlo::random_atoms(program, &atom_ids, &comparison.rhs, &mut vars);
        comparison_vars.push(vars);
    }
    if !sampled.is_empty() {
        loop {
            for id in &sampled {
                if let Some(vars) = comparison_vars.get(*id as usize) {
                    sampled_vars.extend(vars.iter().copied());
                }
            }
            let before = sampled.len();
            for (id, vars) in comparison_vars.iter().enumerate() {
                if vars.iter().any(|var| sampled_vars.contains(var)) {
                    sampled.insert(id as u32);
                }
            }
            if sampled.len() == before {
                break;
            }
        }
        continuous.inexact = inexact.into_iter().collect();
        continuous.entangled = sampled
            .iter()
            .copied()
            .filter(|id| !continuous.inexact.iter().any(|(i, _)| i == id))
            .collect();
        let ids: Vec<u32> = sampled.iter().copied().collect();
        match super::montecarlo::sample(
            program,
            &atom_ids,
            &ids,
            &sampled_vars,
            sampling.n_samples,
            sampling.seed,
        ) {
            Ok(table) => {
                for (column, &id) in ids.iter().enumerate() {
                    let input = InputId(sampling.first_input + column as u32);
                    let name = format!("sampled comparison k{id}");
                    let var = arena.add_var(RandomVar::boolean_input(name, input));
                    let conditions = comparison_vars
                        .get(id as usize)
                        .map(|vars| {
                            vars.iter()
                                .filter_map(|atom| program.random_vars.get(atom))
                                .map(|rv| rv.condition.clone())
                                .collect()
                        })
                        .unwrap_or_default();
                    continuous.formulas.insert(
                        id,
                        ComparisonFormula {
                            values: vec![(var, vec![1])],
                            conditions,
                        },
                    );
                }
                continuous.samples = Some(table);
            }
            Err(reason) => continuous.sampling_error = Some(reason),
        }
    }

    // Thresholds per variable; combinations become derived normals.
    let mut cuts: BTreeMap<AtomId, BTreeSet<u64>> = BTreeMap::new();
    let mut single = Vec::new();
    // Entangled comparisons get their exact forms too (for the queries that need no inexact one); the
    // sampled forms are set aside meanwhile and put back below.
    let mut sampled_forms: HashMap<u32, ComparisonFormula> = HashMap::new();
    for id in &continuous.entangled {
        if let Some(form) = continuous.formulas.remove(id) {
            sampled_forms.insert(*id, form);
        }
    }
    for (id, op, form) in forms {
        if sampled.contains(&id) && !sampled_forms.contains_key(&id) {
            continue;
        }
        let Ok(form) = form else { continue };
        let op = CompareOpKey::op(op);
        match form.coeffs.len() {
            0 => {
                // No random variable left (e.g. `X - X > 0`): a constant truth value.
                let c = form.constant;
                let holds = crate::ground::compare(op, c, 0.0);
                continuous.formulas.insert(
                    id,
                    ComparisonFormula {
                        values: Vec::new(),
                        conditions: if holds { Vec::new() } else { vec![Vec::new()] },
                    },
                );
            }
            1 => {
                let Some((&atom, &coeff)) = form.coeffs.iter().next() else {
                    continue;
                };
                let (op, t) = threshold(op, coeff, form.constant);
                if t.is_finite() {
                    cuts.entry(atom).or_default().insert(t.to_bits());
                }
                single.push((id, atom, op, t));
            }
            _ => {
                let Ok((mean, sigma)) = derived_normal(program, &form, &uses) else {
                    continue;
                };
                let dist = Distribution::Normal {
                    mu: Scalar::Const(mean),
                    sigma: Scalar::Const(sigma),
                };
                let weights = vec![
                    Weight::Interval {
                        dist,
                        lo: f64::NEG_INFINITY,
                        hi: 0.0,
                    },
                    Weight::Interval {
                        dist,
                        lo: 0.0,
                        hi: f64::INFINITY,
                    },
                ];
                let var = arena.add_var(RandomVar {
                    weights,
                    name: format!("combination k{id}"),
                });
                let values = satisfying(&[0.0], op, 0.0);
                let conditions = form
                    .coeffs
                    .keys()
                    .filter_map(|atom| program.random_vars.get(atom))
                    .map(|rv| rv.condition.clone())
                    .collect();
                continuous.formulas.insert(
                    id,
                    ComparisonFormula {
                        values: vec![(var, values)],
                        conditions,
                    },
                );
            }
        }
    }
    // Interval variables.
    let mut interval_vars: BTreeMap<AtomId, (VarId, Vec<f64>)> = BTreeMap::new();
    for (atom, bits) in &cuts {
        let Some(rv) = program.random_vars.get(atom) else {
            continue;
        };
        let sorted: Vec<f64> = {
            let mut values: Vec<f64> = bits.iter().map(|b| f64::from_bits(*b)).collect();
            values.sort_by(f64::total_cmp);
            values
        };
        let dist = distribution(&rv.dist);
        let mut weights = Vec::with_capacity(sorted.len() + 1);
        for i in 0..=sorted.len() {
            let lo = if i == 0 {
                f64::NEG_INFINITY
            } else {
                sorted[i - 1]
            };
            let hi = if i == sorted.len() {
                f64::INFINITY
            } else {
                sorted[i]
            };
            weights.push(Weight::Interval { dist, lo, hi });
        }
        let var = arena.add_var(RandomVar {
            weights,
            name: program.atom_text(*atom),
        });
        interval_vars.insert(*atom, (var, sorted));
    }
    for (id, atom, op, t) in single {
        let Some(rv) = program.random_vars.get(&atom) else {
            continue;
        };
        let formula = match interval_vars.get(&atom) {
            Some((var, sorted)) => ComparisonFormula {
                values: vec![(*var, satisfying(sorted, op, t))],
                conditions: vec![rv.condition.clone()],
            },
            // Only an infinite threshold: the comparison is constant (true where defined, or never).
            None if satisfying(&[], op, t).contains(&0) => ComparisonFormula {
                values: Vec::new(),
                conditions: vec![rv.condition.clone()],
            },
            None => ComparisonFormula {
                values: Vec::new(),
                conditions: vec![Vec::new()],
            },
        };
        continuous.formulas.insert(id, formula);
    }
    for (id, sampled_form) in sampled_forms {
        if let Some(exact) = continuous.formulas.insert(id, sampled_form) {
            continuous.exact_entangled.insert(id, exact);
        }
    }
    continuous
}

fn derived_normal(
    program: &GroundProgram,
    form: &Linear,
    uses: &BTreeMap<AtomId, usize>,
) -> Result<(f64, f64), String> {
    let mut mean = form.constant;
    let mut variance = 0.0;
    for (atom, coeff) in &form.coeffs {
        if uses.get(atom).copied().unwrap_or(0) > 1 {
            return Err(format!("`{}` is used in other comparisons too, so the combination is not independent of them", program.atom_text(*atom)));
        }
        match program.random_vars.get(atom).map(|rv| &rv.dist) {
            Some(Dist::Normal(Param::Const(mu), Param::Const(sigma))) => {
                mean += coeff * mu;
                variance += coeff * coeff * sigma * sigma;
            }
            _ => {
                return Err(format!(
                    "`{}` is not a normal with constant parameters",
                    program.atom_text(*atom)
                ))
            }
        }
    }
    if variance <= 0.0 {
        return Err("the combination has no variance".to_string());
    }
    Ok((mean, variance.sqrt()))
}
