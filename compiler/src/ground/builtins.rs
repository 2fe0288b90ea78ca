//! Deterministic builtins of the grounder: arithmetic evaluation for `is` and comparisons, and the logical
//! builtins `between/3`, `succ/2`, `plus/3`, `member/2`, `append/3`, `length/2`, `true/0`, `fail/0`,
//! `false/0`.
//!
//! A builtin call gets the resolved argument terms and the current substitution and returns every solution
//! as a substitution of its own (the solver continues from each). Modes follow Prolog; a mode that would
//! enumerate infinitely many solutions (`length(L, N)` with both unbound) is an error, not a hang.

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
];

/// Largest number of solutions one builtin call may enumerate (`between(1, 1000000000, X)` is refused).
const MAX_SOLUTIONS: i64 = 1_000_000;

#[derive(Clone, Debug, PartialEq)]
pub enum EvalError {
    /// A variable without a value.
    Unbound,
    /// A term that is not a number or an arithmetic function.
    NotNumeric(T),
    /// A random variable occurs: the caller treats the expression symbolically.
    Random,
    /// Division by zero, a log of a negative number, an integer overflow.
    Undefined(&'static str),
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Num {
    Int(i64),
    Float(f64),
}

impl Num {
    pub fn as_f64(self) -> f64 {
        match self {
            Num::Int(value) => value as f64,
            Num::Float(value) => value,
        }
    }

    pub fn to_term(self) -> T {
        match self {
            Num::Int(value) => T::Int(value),
            Num::Float(value) => T::float(value),
        }
    }
}

/// Evaluates an arithmetic term; `is_random` says whether a callable term denotes a random variable.
pub fn eval(
    interner: &Interner,
    term: &T,
    is_random: &dyn Fn(&T) -> bool,
) -> Result<Num, EvalError> {
    match term {
        T::Var(_) => Err(EvalError::Unbound),
        T::Int(value) => Ok(Num::Int(*value)),
        T::Float(bits) => Ok(Num::Float(f64::from_bits(*bits))),
        T::Str(_) => Err(EvalError::NotNumeric(term.clone())),
        T::Atom(sym) => match interner.name(*sym) {
            "pi" => Ok(Num::Float(std::f64::consts::PI)),
            "e" => Ok(Num::Float(std::f64::consts::E)),
            "inf" | "infinite" => Ok(Num::Float(f64::INFINITY)),
            _ if is_random(term) => Err(EvalError::Random),
            _ => Err(EvalError::NotNumeric(term.clone())),
        },
        T::Compound(functor, args) => {
            if is_random(term) {
                return Err(EvalError::Random);
            }
            let name = interner.name(*functor);
            let mut values = Vec::with_capacity(args.len());
            let mut random = false;
            for arg in args.iter() {
                match eval(interner, arg, is_random) {
                    Ok(value) => values.push(value),
                    Err(EvalError::Random) => random = true,
                    Err(error) => return Err(error),
                }
            }
            if random {
                return Err(EvalError::Random);
            }
            apply(name, &values).ok_or_else(|| EvalError::NotNumeric(term.clone()))?
        }
    }
}

fn apply(name: &str, args: &[Num]) -> Option<Result<Num, EvalError>> {
    use Num::{Float, Int};
    let float = |f: fn(f64) -> f64, x: Num| Ok(Float(f(x.as_f64())));
    Some(match (name, args) {
        ("+", [a, b]) => match (a, b) {
            (Int(x), Int(y)) => x
                .checked_add(*y)
                .map(Int)
                .ok_or(EvalError::Undefined("integer overflow")),
            _ => Ok(Float(a.as_f64() + b.as_f64())),
        },
        ("-", [a, b]) => match (a, b) {
            (Int(x), Int(y)) => x
                .checked_sub(*y)
                .map(Int)
                .ok_or(EvalError::Undefined("integer overflow")),
            _ => Ok(Float(a.as_f64() - b.as_f64())),
        },
        ("*", [a, b]) => match (a, b) {
            (Int(x), Int(y)) => x
                .checked_mul(*y)
                .map(Int)
                .ok_or(EvalError::Undefined("integer overflow")),
            _ => Ok(Float(a.as_f64() * b.as_f64())),
        },
        ("/", [a, b]) => match (a, b) {
            (_, Int(0)) => Err(EvalError::Undefined("division by zero")),
            (Int(x), Int(y)) if x % y == 0 => Ok(Int(x / y)),
            _ if b.as_f64() == 0.0 => Err(EvalError::Undefined("division by zero")),
            _ => Ok(Float(a.as_f64() / b.as_f64())),
        },
        ("//", [Int(x), Int(y)]) => {
            if *y == 0 {
                Err(EvalError::Undefined("division by zero"))
            } else {
                x.checked_div(*y)
                    .map(Int)
                    .ok_or(EvalError::Undefined("integer overflow"))
            }
        }
        ("mod", [Int(x), Int(y)]) => {
            if *y == 0 {
                Err(EvalError::Undefined("division by zero"))
            } else {
                x.checked_rem_euclid(*y)
                    .map(|r| Int(if *y < 0 && r != 0 { r + y } else { r }))
                    .ok_or(EvalError::Undefined("integer overflow"))
            }
        }
        ("**" | "^", [Int(x), Int(y)]) if *y >= 0 && name == "^" => u32::try_from(*y)
            .ok()
            .and_then(|y| x.checked_pow(y))
            .map(Int)
            .ok_or(EvalError::Undefined("integer overflow")),
        ("**" | "^", [a, b]) => Ok(Float(a.as_f64().powf(b.as_f64()))),
        ("-", [a]) => match a {
            Int(x) => x
                .checked_neg()
                .map(Int)
                .ok_or(EvalError::Undefined("integer overflow")),
            Float(x) => Ok(Float(-x)),
        },
        ("+", [a]) => Ok(*a),
        ("abs", [a]) => match a {
            Int(x) => x
                .checked_abs()
                .map(Int)
                .ok_or(EvalError::Undefined("integer overflow")),
            Float(x) => Ok(Float(x.abs())),
        },
        ("sqrt", [a]) if a.as_f64() < 0.0 => {
            Err(EvalError::Undefined("square root of a negative number"))
        }
        ("sqrt", [a]) => float(f64::sqrt, *a),
        ("exp", [a]) => float(f64::exp, *a),
        ("log", [a]) if a.as_f64() <= 0.0 => {
            Err(EvalError::Undefined("logarithm of a number <= 0"))
        }
        ("log", [a]) => float(f64::ln, *a),
        ("log", [base, a]) if a.as_f64() <= 0.0 || base.as_f64() <= 0.0 => {
            Err(EvalError::Undefined("logarithm of a number <= 0"))
        }
        ("log", [base, a]) => Ok(Float(a.as_f64().ln() / base.as_f64().ln())),
        ("sin", [a]) => float(f64::sin, *a),
        ("cos", [a]) => float(f64::cos, *a),
        ("tan", [a]) => float(f64::tan, *a),
        ("asin", [a]) => float(f64::asin, *a),
        ("acos", [a]) => float(f64::acos, *a),
        ("atan", [a]) => float(f64::atan, *a),
        ("atan2" | "atan", [a, b]) => Ok(Float(a.as_f64().atan2(b.as_f64()))),
        ("min", [a, b]) => Ok(if a.as_f64() <= b.as_f64() { *a } else { *b }),
        ("max", [a, b]) => Ok(if a.as_f64() >= b.as_f64() { *a } else { *b }),
        ("floor", [a]) => Ok(Int(a.as_f64().floor() as i64)),
        ("ceiling", [a]) => Ok(Int(a.as_f64().ceil() as i64)),
        ("round", [a]) => Ok(Int(a.as_f64().round() as i64)),
        ("truncate" | "integer", [a]) => Ok(Int(a.as_f64().trunc() as i64)),
        ("float", [a]) => Ok(Float(a.as_f64())),
        _ => return None,
    })
}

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
