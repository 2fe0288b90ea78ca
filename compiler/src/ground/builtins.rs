//! Deterministic builtins of the grounder (arithmetic itself is `arithmetic.rs`): the logical builtins `between/3`, `succ/2`, `plus/3`, `member/2`, `append/3`, `length/2`, `true/0`, `fail/0`,
//! `false/0`.
//!
//! A builtin call gets the resolved argument terms and the current substitution and returns every solution
//! as a substitution of its own (the solver continues from each). Modes follow Prolog; a mode that would
//! enumerate infinitely many solutions (`length(L, N)` with both unbound) is an error, not a hang.

use super::arithmetic::apply;
pub use super::arithmetic::{eval, EvalError, Num};
use super::term::{Interner, Subst, T};
use std::rc::Rc;

/// The deterministic builtins the grounder implements: name and arity. The stdlib declares them; a test
/// checks that the two lists agree.
// Only the agreement test below reads the list; the solver dispatches on the names themselves.
#[cfg_attr(not(test), allow(dead_code))]
pub(crate) const DETERMINISTIC: &[(&str, usize)] = &[
    ("true", 0),
    ("fail", 0),
    ("false", 0),
    ("between", 3),
    ("succ", 2),
    ("plus", 3),
    ("member", 2),
    ("append", 3),
    ("length", 2),
    ("memberchk", 2),
    ("nth0", 3),
    ("nth1", 3),
    ("reverse", 2),
    ("sum_list", 2),
    ("max_list", 2),
    ("min_list", 2),
    // Meta-calls: the solver reads `call(G, A...)` and `once(G)` as the goal they build (solve.rs).
    ("call", 1),
    ("call", 2),
    ("call", 3),
    ("call", 4),
    ("call", 5),
    ("call", 6),
    ("call", 7),
    ("call", 8),
    ("once", 1),
    // Reflection (reflect.rs).
    ("try_call", 1),
    ("clause", 2),
    // All solutions (collect.rs).
    ("findall", 3),
    ("all", 3),
    ("all_or_none", 3),
    ("aggregate_all", 3),
    ("forall", 2),
    ("aggregate", 5),
    // A nested exact inference (subquery.rs).
    ("subquery", 2),
    ("subquery", 3),
    ("subquery", 5),
];

/// Largest number of solutions one builtin call may enumerate (`between(1, 1000000000, X)` is refused).
const MAX_SOLUTIONS: i64 = 1_000_000;

#[cfg(test)]
mod tests {
    use super::DETERMINISTIC;

    /// The stdlib declares exactly the deterministic builtins the grounder implements.
    #[test]
    fn stdlib_declarations_match_the_implementation() {
        let builtins = crate::stdlib::builtins();
        assert!(
            builtins.diagnostics.is_empty(),
            "{:?}",
            builtins.diagnostics
        );
        let mut declared: Vec<(String, usize)> = builtins
            .decls
            .values()
            .filter(|decl| decl.kind == crate::stdlib::BuiltinKind::Deterministic)
            .map(|decl| (decl.key.name.clone(), decl.key.arity))
            .collect();
        let mut implemented: Vec<(String, usize)> = DETERMINISTIC
            .iter()
            .chain(crate::ground::inspect::INSPECTION)
            .map(|(n, a)| (n.to_string(), *a))
            .collect();
        declared.sort();
        implemented.sort();
        assert_eq!(declared, implemented);
    }
}

#[derive(Clone, Debug, PartialEq)]
pub enum BuiltinError {
    /// An argument must be bound (to a number, a list) in this mode.
    Instantiation(&'static str),
    /// Too many solutions to enumerate.
    TooMany,
}

fn list_items(interner: &Interner, term: &T) -> Option<(Vec<T>, T)> {
    let mut items = Vec::new();
    let mut current = term.clone();
    loop {
        match &current {
            T::Compound(functor, args) if interner.name(*functor) == "." && args.len() == 2 => {
                items.push(args[0].clone());
                let next = args[1].clone();
                current = next;
            }
            _ => return Some((items, current)),
        }
    }
}

fn is_nil(interner: &Interner, term: &T) -> bool {
    matches!(term, T::Atom(sym) if interner.name(*sym) == "[]")
}

fn make_list(interner: &Interner, items: &[T], tail: T) -> T {
    let cons = interner.lookup(".").unwrap_or(0);
    items.iter().rev().fold(tail, |list, item| {
        T::Compound(cons, Rc::from(vec![item.clone(), list]))
    })
}

/// Runs a deterministic builtin on resolved arguments; `None` when `name/arity` is not one.
pub fn call(
    interner: &mut Interner,
    name: &str,
    args: &[T],
    subst: &Subst,
) -> Option<Result<Vec<Subst>, BuiltinError>> {
    if let Some(result) = super::inspect::call(interner, name, args, subst) {
        return Some(result);
    }
    // `'.'` and `[]` must exist for list construction.
    interner.intern(".");
    let nil = T::Atom(interner.intern("[]"));
    let interner = &*interner;
    let unify_all = |pairs: &[(T, T)]| -> Vec<Subst> {
        let mut next = subst.clone();
        if pairs.iter().all(|(a, b)| next.unify(a, b)) {
            vec![next]
        } else {
            Vec::new()
        }
    };
    Some(match (name, args) {
        ("true", []) => Ok(vec![subst.clone()]),
        ("fail" | "false", []) => Ok(Vec::new()),
        ("between", [lo, hi, x]) => match (lo, hi) {
            (T::Int(lo), T::Int(hi)) => match x {
                T::Int(value) => Ok(if lo <= value && value <= hi {
                    vec![subst.clone()]
                } else {
                    Vec::new()
                }),
                T::Var(_) => {
                    if hi.saturating_sub(*lo) > MAX_SOLUTIONS {
                        Err(BuiltinError::TooMany)
                    } else {
                        Ok((*lo..=*hi)
                            .flat_map(|value| unify_all(&[(x.clone(), T::Int(value))]))
                            .collect())
                    }
                }
                _ => Ok(Vec::new()),
            },
            _ => Err(BuiltinError::Instantiation(
                "between/3 needs integer bounds",
            )),
        },
        ("succ", [x, y]) => match (x, y) {
            (T::Int(a), _) if *a >= 0 => Ok(unify_all(&[(y.clone(), T::Int(a.saturating_add(1)))])),
            (T::Var(_), T::Int(b)) if *b > 0 => Ok(unify_all(&[(x.clone(), T::Int(b - 1))])),
            (T::Var(_), T::Int(_)) => Ok(Vec::new()),
            _ => Err(BuiltinError::Instantiation("succ/2 needs a natural number")),
        },
        ("plus", [x, y, z]) => match (x, y, z) {
            (T::Int(a), T::Int(b), _) => {
                Ok(unify_all(&[(z.clone(), T::Int(a.saturating_add(*b)))]))
            }
            (T::Int(a), _, T::Int(c)) => {
                Ok(unify_all(&[(y.clone(), T::Int(c.saturating_sub(*a)))]))
            }
            (_, T::Int(b), T::Int(c)) => {
                Ok(unify_all(&[(x.clone(), T::Int(c.saturating_sub(*b)))]))
            }
            _ => Err(BuiltinError::Instantiation("plus/3 needs two integers")),
        },
        ("member", [x, list]) => match list_items(interner, list) {
            Some((items, _)) => Ok(items
                .iter()
                .flat_map(|item| unify_all(&[(x.clone(), item.clone())]))
                .collect()),
            None => Ok(Vec::new()),
        },
        ("append", [a, b, c]) => match list_items(interner, a) {
            Some((items, tail)) if is_nil(interner, &tail) => Ok(unify_all(&[(
                c.clone(),
                make_list(interner, &items, b.clone()),
            )])),
            _ => match list_items(interner, c) {
                Some((items, tail)) if is_nil(interner, &tail) => Ok((0..=items.len())
                    .flat_map(|split| {
                        let front = make_list(interner, &items[..split], nil.clone());
                        let back = make_list(interner, &items[split..], nil.clone());
                        unify_all(&[(a.clone(), front), (b.clone(), back)])
                    })
                    .collect()),
                _ => Err(BuiltinError::Instantiation(
                    "append/3 needs its first or third argument to be a list",
                )),
            },
        },
        ("length", [list, n]) => match list_items(interner, list) {
            Some((items, tail)) if is_nil(interner, &tail) => {
                Ok(unify_all(&[(n.clone(), T::Int(items.len() as i64))]))
            }
            Some((items, T::Var(_))) => match n {
                T::Int(count)
                    if *count >= items.len() as i64
                        && *count - (items.len() as i64) <= MAX_SOLUTIONS =>
                {
                    let mut next = subst.clone();
                    let missing = (*count as usize) - items.len();
                    let offset = next.fresh(missing as u32);
                    let fresh: Vec<T> = (0..missing as u32).map(|i| T::Var(offset + i)).collect();
                    let mut all = items.clone();
                    all.extend(fresh);
                    if next.unify(list, &make_list(interner, &all, nil.clone())) {
                        Ok(vec![next])
                    } else {
                        Ok(Vec::new())
                    }
                }
                T::Int(_) => Ok(Vec::new()),
                _ => Err(BuiltinError::Instantiation(
                    "length/2 needs a list or a length",
                )),
            },
            _ => Ok(Vec::new()),
        },
        ("memberchk", [x, list]) => match list_items(interner, list) {
            Some((items, _)) => Ok(items
                .iter()
                .find_map(|item| {
                    let found = unify_all(&[(x.clone(), item.clone())]);
                    (!found.is_empty()).then_some(found)
                })
                .unwrap_or_default()),
            None => Ok(Vec::new()),
        },
        ("nth0" | "nth1", [index, list, elem]) => {
            let base = if name == "nth0" { 0 } else { 1 };
            match (index, list_items(interner, list)) {
                (T::Int(i), Some((items, _))) => Ok(usize::try_from(*i - base)
                    .ok()
                    .and_then(|i| items.get(i))
                    .map(|item| unify_all(&[(elem.clone(), item.clone())]))
                    .unwrap_or_default()),
                (T::Var(_), Some((items, _))) => Ok(items
                    .iter()
                    .enumerate()
                    .flat_map(|(i, item)| {
                        unify_all(&[
                            (index.clone(), T::Int(i as i64 + base)),
                            (elem.clone(), item.clone()),
                        ])
                    })
                    .collect()),
                _ => Err(BuiltinError::Instantiation("nth0/3 and nth1/3 need a list")),
            }
        }
        ("reverse", [list, reversed]) => match list_items(interner, list) {
            Some((mut items, tail)) if is_nil(interner, &tail) => {
                items.reverse();
                Ok(unify_all(&[(
                    reversed.clone(),
                    make_list(interner, &items, nil.clone()),
                )]))
            }
            _ => Err(BuiltinError::Instantiation("reverse/2 needs a list")),
        },
        ("sum_list" | "max_list" | "min_list", [list, result]) => {
            match list_items(interner, list) {
                Some((items, tail)) if is_nil(interner, &tail) => {
                    let mut values = Vec::with_capacity(items.len());
                    for item in &items {
                        match eval(interner, item, &|_| false) {
                            Ok(value) => values.push(value),
                            Err(_) => {
                                return Some(Err(BuiltinError::Instantiation(
                                    "the list must hold numbers",
                                )))
                            }
                        }
                    }
                    let folded = match name {
                        "sum_list" => values.iter().try_fold(Num::Int(0), |acc, v| {
                            apply("+", &[acc, *v]).and_then(Result::ok)
                        }),
                        "max_list" => values.iter().copied().reduce(|a, b| {
                            if b.as_f64() > a.as_f64() {
                                b
                            } else {
                                a
                            }
                        }),
                        _ => values.iter().copied().reduce(|a, b| {
                            if b.as_f64() < a.as_f64() {
                                b
                            } else {
                                a
                            }
                        }),
                    };
                    Ok(folded
                        .map(|value| unify_all(&[(result.clone(), value.to_term())]))
                        .unwrap_or_default())
                }
                _ => Err(BuiltinError::Instantiation(
                    "the list must be a proper list",
                )),
            }
        }
        _ => return None,
    })
}
