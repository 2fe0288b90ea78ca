//! The propositional IR between grounding and knowledge compilation.
//!
//! A ground program becomes a set of discrete random variables ([`RandomVar`], each with mutually exclusive
//! values `0..n` and one [`Weight`] per value) and Boolean formulas over "variable `v` takes value `k`" atoms,
//! stored in a hash-consed [`FormulaArena`]. The arena owns the variables too (`FormulaArena::add_var`), so a
//! formula id and the variables it mentions always travel together.
//!
//! Hash-consing: every distinct node is stored once, so structurally equal formulas get the same
//! [`FormulaId`] and the knowledge compiler can memoise on the id. The constructors simplify cheaply as they
//! build: `and`/`or` flatten nested nodes of the same kind, drop neutral constants, short-circuit on absorbing
//! ones, sort and dedupe children, and detect `x & !x`, `x | !x` and two different values of one variable
//! in a conjunction. `not` folds double negation and negates a Boolean variable's value in place.
//!
//! Weights: a Boolean probabilistic fact is a variable with weights `[1 - p, p]` (value 1 = true); an
//! annotated disjunction with k heads has k + 1 values (the last = "none"); comparisons on a continuous
//! random variable become one categorical variable whose values are the intervals between the thresholds.
//! Every variable's weights are assumed to sum to one for every input row, so a variable a formula does not
//! mention contributes a factor of one.

mod distribution;
mod enumerate;

use std::collections::HashMap;

pub use distribution::{normal_cdf, normal_sf};
pub use enumerate::probability_by_enumeration;

/// A discrete random variable, an index into [`FormulaArena::vars`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct VarId(pub u32);

/// The k-th per-cell input parameter (an over-probability, a distance mean, a distance sigma, ...), i.e. the
/// k-th column of the input table the circuit is evaluated over.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct InputId(pub u32);

/// A number that is either fixed at compile time or read from an input column.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Scalar {
    Const(f64),
    Input(InputId),
}

/// A continuous distribution whose parameters may vary from cell to cell.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Distribution {
    Normal { mu: Scalar, sigma: Scalar },
    Uniform { lo: Scalar, hi: Scalar },
    Beta { a: Scalar, b: Scalar },
    Exponential { rate: Scalar },
}

/// The probability of one value of a [`RandomVar`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Weight {
    Const(f64),
    Input(InputId),
    /// `1 - input`: the "false" value of a fact whose probability is an input.
    OneMinusInput(InputId),
    /// `P(lo < X <= hi)` for `X ~ dist`; `lo` may be `-inf` and `hi` may be `+inf`.
    Interval {
        dist: Distribution,
        lo: f64,
        hi: f64,
    },
}

/// A discrete random variable with mutually exclusive values `0..weights.len()`.
#[derive(Clone, Debug, PartialEq)]
pub struct RandomVar {
    pub weights: Vec<Weight>,
    /// For dumps and diagnostics only (e.g. the ground atom the variable came from).
    pub name: String,
}

impl RandomVar {
    /// A Boolean probabilistic fact with constant probability `p`: weights `[1 - p, p]`.
    pub fn boolean(name: impl Into<String>, p: f64) -> RandomVar {
        RandomVar {
            weights: vec![Weight::Const(1.0 - p), Weight::Const(p)],
            name: name.into(),
        }
    }

    /// A Boolean fact whose probability is read from input column `input`.
    pub fn boolean_input(name: impl Into<String>, input: InputId) -> RandomVar {
        RandomVar {
            weights: vec![Weight::OneMinusInput(input), Weight::Input(input)],
            name: name.into(),
        }
    }

    /// The number of values.
    pub fn n_values(&self) -> u32 {
        u32::try_from(self.weights.len()).unwrap_or(u32::MAX)
    }
}

/// A formula node, an index into a [`FormulaArena`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct FormulaId(pub u32);

/// One hash-consed node. `And`/`Or` children are sorted by id, deduplicated and at least two.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub enum Formula {
    True,
    False,
    /// The variable takes this value.
    Value(VarId, u32),
    Not(FormulaId),
    And(Vec<FormulaId>),
    Or(Vec<FormulaId>),
}

/// Children of a nested junction of the same kind are merged into the parent up to this many.
const FLATTEN_LIMIT: usize = 64;

/// The hash-consed store of formulas and of the random variables they mention.
#[derive(Clone, Debug)]
pub struct FormulaArena {
    nodes: Vec<Formula>,
    index: HashMap<Formula, FormulaId>,
    vars: Vec<RandomVar>,
}

impl Default for FormulaArena {
    fn default() -> Self {
        FormulaArena::new()
    }
}

impl FormulaArena {
    /// An arena holding only `True` and `False`.
    pub fn new() -> FormulaArena {
        let mut arena = FormulaArena {
            nodes: Vec::new(),
            index: HashMap::new(),
            vars: Vec::new(),
        };
        arena.intern(Formula::True);
        arena.intern(Formula::False);
        arena
    }

    /// Adds a variable; its id is the number of variables added before it.
    pub fn add_var(&mut self, var: RandomVar) -> VarId {
        let id = VarId(u32::try_from(self.vars.len()).unwrap_or(u32::MAX));
        self.vars.push(var);
        id
    }

    /// All variables, indexed by `VarId.0`.
    pub fn vars(&self) -> &[RandomVar] {
        &self.vars
    }

    /// The variable with this id, if it exists.
    pub fn var(&self, var: VarId) -> Option<&RandomVar> {
        self.vars.get(var.0 as usize)
    }

    /// The number of stored formula nodes.
    pub fn n_formulas(&self) -> usize {
        self.nodes.len()
    }

    /// The node behind an id. Ids are only ever made by this arena; an id from another arena reads as
    /// `False` rather than crashing.
    pub fn formula(&self, id: FormulaId) -> &Formula {
        self.nodes.get(id.0 as usize).unwrap_or(&Formula::False)
    }

    /// The id of a formula already in the arena (`None` when it was never built).
    pub fn formula_id_of(&self, formula: &Formula) -> Option<FormulaId> {
        self.index.get(formula).copied()
    }

    /// The constant true formula.
    pub fn tru(&self) -> FormulaId {
        FormulaId(0)
    }

    /// The constant false formula.
    pub fn fls(&self) -> FormulaId {
        FormulaId(1)
    }

    /// `var = value`. A value the variable does not have is `False`; the only value of a one-valued
    /// variable is `True`.
    pub fn value(&mut self, var: VarId, value: u32) -> FormulaId {
        match self.var(var).map(RandomVar::n_values) {
            Some(n) if value < n && n > 1 => self.intern(Formula::Value(var, value)),
            Some(1) if value == 0 => self.tru(),
            _ => self.fls(),
        }
    }

    /// `var = 1`: the Boolean fact is true.
    pub fn boolean(&mut self, var: VarId) -> FormulaId {
        self.value(var, 1)
    }

    /// Negation; `!!x = x`, `!(b = 0) = (b = 1)` for a Boolean `b`.
    pub fn not(&mut self, child: FormulaId) -> FormulaId {
        match self.formula(child).clone() {
            Formula::True => self.fls(),
            Formula::False => self.tru(),
            Formula::Not(inner) => inner,
            Formula::Value(var, value) if self.var(var).map(RandomVar::n_values) == Some(2) => {
                self.value(var, 1 - value.min(1))
            }
            _ => self.intern(Formula::Not(child)),
        }
    }

    /// Conjunction of any number of children (`True` for none).
    pub fn and(&mut self, children: impl IntoIterator<Item = FormulaId>) -> FormulaId {
        self.junction(children, true)
    }

    /// Disjunction of any number of children (`False` for none).
    pub fn or(&mut self, children: impl IntoIterator<Item = FormulaId>) -> FormulaId {
        self.junction(children, false)
    }

    /// `a -> b`, i.e. `!a | b`.
    pub fn implies(&mut self, a: FormulaId, b: FormulaId) -> FormulaId {
        let not_a = self.not(a);
        self.or([not_a, b])
    }

    /// Shared body of `and` (`is_and`) and `or`, written for `and` with `unit` = True and `zero` = False.
    fn junction(
        &mut self,
        children: impl IntoIterator<Item = FormulaId>,
        is_and: bool,
    ) -> FormulaId {
        let (unit, zero) = if is_and {
            (self.tru(), self.fls())
        } else {
            (self.fls(), self.tru())
        };
        let mut flat: Vec<FormulaId> = Vec::new();
        for child in children {
            match self.formula(child) {
                // Flattening a large child would copy it into every formula built on top of it: a chain of
                // k nested conjunctions (a derivation k steps deep) would cost O(k^2) memory. Large
                // children stay nested; the knowledge compiler decomposes nested junctions all the same.
                Formula::And(grand) if is_and && grand.len() <= FLATTEN_LIMIT => {
                    flat.extend_from_slice(grand)
                }
                Formula::Or(grand) if !is_and && grand.len() <= FLATTEN_LIMIT => {
                    flat.extend_from_slice(grand)
                }
                _ if child == zero => return zero,
                _ if child == unit => {}
                _ => flat.push(child),
            }
        }
        flat.sort_unstable();
        flat.dedup();
        // x & !x (or x | !x): a negated child whose operand is also a child.
        for child in &flat {
            if let Formula::Not(inner) = self.formula(*child) {
                if flat.binary_search(inner).is_ok() {
                    return zero;
                }
            }
        }
        if is_and && self.has_two_values_of_one_var(&flat) {
            return zero;
        }
        match flat.len() {
            0 => unit,
            1 => flat.first().copied().unwrap_or(unit),
            _ if is_and => self.intern(Formula::And(flat)),
            _ => self.intern(Formula::Or(flat)),
        }
    }

    /// Whether the children contain `v = a` and `v = b` with `a != b` (a contradiction in a conjunction).
    fn has_two_values_of_one_var(&self, children: &[FormulaId]) -> bool {
        let mut values: Vec<(VarId, u32)> = children
            .iter()
            .filter_map(|child| match self.formula(*child) {
                Formula::Value(var, value) => Some((*var, *value)),
                _ => None,
            })
            .collect();
        values.sort_unstable();
        values
            .windows(2)
            .any(|pair| matches!(pair, [a, b] if a.0 == b.0 && a.1 != b.1))
    }

    fn intern(&mut self, formula: Formula) -> FormulaId {
        if let Some(id) = self.index.get(&formula) {
            return *id;
        }
        let id = FormulaId(u32::try_from(self.nodes.len()).unwrap_or(u32::MAX));
        self.nodes.push(formula.clone());
        self.index.insert(formula, id);
        id
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn constructors_simplify() {
        let mut arena = FormulaArena::new();
        let a = arena.add_var(RandomVar::boolean("a", 0.3));
        let c = arena.add_var(RandomVar {
            weights: vec![Weight::Const(0.2), Weight::Const(0.3), Weight::Const(0.5)],
            name: "c".into(),
        });
        let a1 = arena.boolean(a);
        let a0 = arena.value(a, 0);
        assert_eq!(arena.not(a1), a0);
        let t = arena.tru();
        let f = arena.fls();
        assert_eq!(arena.and([a1, a0]), f);
        assert_eq!(arena.or([a1, f]), a1);
        assert_eq!(arena.and([a1, t, a1]), a1);
        let c0 = arena.value(c, 0);
        let c2 = arena.value(c, 2);
        assert_eq!(arena.and([c0, c2]), f);
        let not_c0 = arena.not(c0);
        assert!(matches!(arena.formula(not_c0), Formula::Not(_)));
        assert_eq!(arena.or([not_c0, c0]), t);
        assert_eq!(arena.value(c, 3), f);
        let ab = arena.and([a1, c2]);
        let ba = arena.and([c2, a1]);
        assert_eq!(ab, ba);
        let nested = arena.and([ab, not_c0]);
        assert!(matches!(arena.formula(nested), Formula::And(children) if children.len() == 3));
    }
}
