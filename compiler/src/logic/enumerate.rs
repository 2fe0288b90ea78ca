//! The test oracle: the probability of a formula by brute-force enumeration of all worlds.
//!
//! A world assigns one value to every variable of the arena; its weight is the product of the chosen
//! values' weights; the probability of a formula is the sum of the weights of the worlds where it holds.
//! This is exponential in the number of variables and exists only for differential tests of the knowledge
//! compiler (circuit value == enumeration); nothing in the toolchain evaluates programs this way.

use super::{Formula, FormulaArena, FormulaId};

/// `P(root)` by enumerating every assignment of the arena's variables, with weights evaluated on `inputs`.
/// Test oracle only: cost is the product of all variables' value counts.
pub fn probability_by_enumeration(arena: &FormulaArena, root: FormulaId, inputs: &[f64]) -> f64 {
    let weights: Vec<Vec<f64>> = arena
        .vars()
        .iter()
        .map(|var| {
            var.weights
                .iter()
                .map(|weight| weight.value(inputs))
                .collect()
        })
        .collect();
    let mut world = vec![0u32; weights.len()];
    let mut total = 0.0;
    loop {
        if holds(arena, root, &world) {
            let mut product = 1.0;
            for (values, value) in weights.iter().zip(&world) {
                product *= values.get(*value as usize).copied().unwrap_or(0.0);
            }
            total += product;
        }
        // Next world, like incrementing a mixed-radix counter.
        let mut position = 0;
        loop {
            let (Some(value), Some(values)) = (world.get_mut(position), weights.get(position))
            else {
                return total;
            };
            *value += 1;
            if (*value as usize) < values.len() {
                break;
            }
            *value = 0;
            position += 1;
        }
    }
}

/// Whether the formula holds in the world (`world[v]` = value of variable `v`).
fn holds(arena: &FormulaArena, formula: FormulaId, world: &[u32]) -> bool {
    match arena.formula(formula) {
        Formula::True => true,
        Formula::False => false,
        Formula::Value(var, value) => world.get(var.0 as usize) == Some(value),
        Formula::Not(child) => !holds(arena, *child, world),
        Formula::And(children) => children.iter().all(|child| holds(arena, *child, world)),
        Formula::Or(children) => children.iter().any(|child| holds(arena, *child, world)),
    }
}

#[cfg(test)]
mod tests {
    use super::super::{InputId, RandomVar};
    use super::*;

    #[test]
    fn enumerates_small_formulas() {
        let mut arena = FormulaArena::new();
        let a = arena.add_var(RandomVar::boolean("a", 0.3));
        let b = arena.add_var(RandomVar::boolean_input("b", InputId(0)));
        let a1 = arena.boolean(a);
        let b1 = arena.boolean(b);
        let either = arena.or([a1, b1]);
        let both = arena.and([a1, b1]);
        let p = probability_by_enumeration(&arena, either, &[0.5]);
        assert!((p - (1.0 - 0.7 * 0.5)).abs() < 1e-15);
        let p = probability_by_enumeration(&arena, both, &[0.5]);
        assert!((p - 0.15).abs() < 1e-15);
        let t = arena.tru();
        assert!((probability_by_enumeration(&arena, t, &[0.5]) - 1.0).abs() < 1e-15);
    }
}
