//! ProbLog's term comparison and inspection builtins: `==` (the classifier reads `A \== B` as
//! `\+ A == B`), the standard order (`@<`, `@>`, `@=<`,
//! `@>=`, `compare/3`, `sort/2`), the type tests (`var/1`, `nonvar/1`, `atom/1`, `atomic/1`,
//! `compound/1`, `callable/1`, `number/1`, `integer/1`, `float/1`, `simple/1`, `ground/1`, `is_list/1`, which as in ProbLog also holds for a partial list)
//! and term construction (`=../2`, `functor/3`, `arg/3`).
//!
//! They run on resolved terms like the other deterministic builtins. The standard order is ProbLog's
//! (`struct_cmp` in its engine): variables, then numbers by value (a float before an equal integer), then
//! strings, then atoms and compounds by arity, then name, then arguments left to right. Type tests look at
//! the term as it is when the goal runs, so `var(X)` depends on the goal order, as in Prolog.

use super::builtins::BuiltinError;
use super::term::{Interner, Subst, T};
use std::cmp::Ordering;
use std::rc::Rc;

/// The inspection builtins: name and arity (the stdlib declares them; the agreement test reads this).
#[cfg_attr(not(test), allow(dead_code))]
pub(crate) const INSPECTION: &[(&str, usize)] = &[
    ("==", 2),
    ("@<", 2),
    ("@>", 2),
    ("@=<", 2),
    ("@>=", 2),
    ("compare", 3),
    ("sort", 2),
    ("var", 1),
    ("nonvar", 1),
    ("atom", 1),
    ("atomic", 1),
    ("compound", 1),
    ("callable", 1),
    ("number", 1),
    ("integer", 1),
    ("float", 1),
    ("simple", 1),
    ("ground", 1),
    ("is_list", 1),
    ("=..", 2),
    ("functor", 3),
    ("arg", 3),
];

/// ProbLog's standard order of terms.
pub fn standard_order(interner: &Interner, a: &T, b: &T) -> Ordering {
    fn rank(term: &T) -> u8 {
        match term {
            T::Var(_) => 0,
            T::Int(_) | T::Float(_) => 1,
            T::Str(_) => 2,
            T::Atom(_) | T::Compound(..) => 3,
        }
    }
    match (a, b) {
        (T::Var(x), T::Var(y)) => x.cmp(y),
        (T::Int(x), T::Int(y)) => x.cmp(y),
        (T::Int(_) | T::Float(_), T::Int(_) | T::Float(_)) => {
            let (x, y) = (number(a), number(b));
            match x.partial_cmp(&y).unwrap_or(Ordering::Equal) {
                // Equal values: the float comes first.
                Ordering::Equal => matches!(a, T::Int(_)).cmp(&matches!(b, T::Int(_))),
                order => order,
            }
        }
        (T::Str(x), T::Str(y)) => interner.name(*x).cmp(interner.name(*y)),
        _ if rank(a) != rank(b) => rank(a).cmp(&rank(b)),
        _ => {
            let (fa, fb) = (a.functor(), b.functor());
            let (name_a, arity_a) = fa.map_or(("", 0), |(sym, n)| (interner.name(sym), n));
            let (name_b, arity_b) = fb.map_or(("", 0), |(sym, n)| (interner.name(sym), n));
            arity_a
                .cmp(&arity_b)
                .then_with(|| name_a.cmp(name_b))
                .then_with(|| {
                    a.args()
                        .iter()
                        .zip(b.args())
                        .map(|(x, y)| standard_order(interner, x, y))
                        .find(|order| *order != Ordering::Equal)
                        .unwrap_or(Ordering::Equal)
                })
        }
    }
}

fn number(term: &T) -> f64 {
    term.as_number().unwrap_or(f64::NAN)
}

fn is_nil(interner: &Interner, term: &T) -> bool {
    matches!(term, T::Atom(sym) if interner.name(*sym) == "[]")
}

/// The items of a proper list; `None` for a partial list or a non-list.
fn proper_list(interner: &Interner, term: &T) -> Option<Vec<T>> {
    let mut items = Vec::new();
    let mut current = term;
    loop {
        match current {
            T::Compound(functor, args) if interner.name(*functor) == "." && args.len() == 2 => {
                items.push(args[0].clone());
                current = &args[1];
            }
            _ if is_nil(interner, current) => return Some(items),
            _ => return None,
        }
    }
}

fn list_or_partial(interner: &Interner, term: &T) -> bool {
    let mut current = term;
    loop {
        match current {
            T::Compound(functor, args) if interner.name(*functor) == "." && args.len() == 2 => {
                current = &args[1];
            }
            T::Var(_) => return !std::ptr::eq(current, term),
            _ => return is_nil(interner, current),
        }
    }
}

fn make_list(interner: &mut Interner, items: Vec<T>) -> T {
    let cons = interner.intern(".");
    let nil = T::Atom(interner.intern("[]"));
    items.into_iter().rev().fold(nil, |list, item| {
        T::Compound(cons, Rc::from(vec![item, list]))
    })
}

/// Runs an inspection builtin on resolved arguments; `None` when `name/arity` is not one.
pub fn call(
    interner: &mut Interner,
    name: &str,
    args: &[T],
    subst: &Subst,
) -> Option<Result<Vec<Subst>, BuiltinError>> {
    let test = |holds: bool| {
        Ok(if holds {
            vec![subst.clone()]
        } else {
            Vec::new()
        })
    };
    let unify = |pairs: &[(T, T)]| {
        let mut next = subst.clone();
        Ok(if pairs.iter().all(|(a, b)| next.unify(a, b)) {
            vec![next]
        } else {
            Vec::new()
        })
    };
    Some(match (name, args) {
        ("==", [a, b]) => test(a == b),
        ("@<", [a, b]) => test(standard_order(interner, a, b) == Ordering::Less),
        ("@>", [a, b]) => test(standard_order(interner, a, b) == Ordering::Greater),
        ("@=<", [a, b]) => test(standard_order(interner, a, b) != Ordering::Greater),
        ("@>=", [a, b]) => test(standard_order(interner, a, b) != Ordering::Less),
        ("compare", [order, a, b]) => {
            let symbol = match standard_order(interner, a, b) {
                Ordering::Less => "<",
                Ordering::Equal => "=",
                Ordering::Greater => ">",
            };
            let symbol = T::Atom(interner.intern(symbol));
            unify(&[(order.clone(), symbol)])
        }
        ("sort", [list, sorted]) => match proper_list(interner, list) {
            Some(mut items) => {
                items.sort_by(|a, b| standard_order(interner, a, b));
                items.dedup_by(|a, b| standard_order(interner, a, b) == Ordering::Equal);
                let sorted_list = make_list(interner, items);
                unify(&[(sorted.clone(), sorted_list)])
            }
            None => Err(BuiltinError::Instantiation("sort/2 needs a proper list")),
        },
        ("var", [x]) => test(matches!(x, T::Var(_))),
        ("nonvar", [x]) => test(!matches!(x, T::Var(_))),
        ("atom", [x]) => test(matches!(x, T::Atom(_))),
        ("atomic", [x]) => test(matches!(
            x,
            T::Atom(_) | T::Int(_) | T::Float(_) | T::Str(_)
        )),
        ("simple", [x]) => test(!matches!(x, T::Compound(..))),
        ("compound", [x]) => test(matches!(x, T::Compound(..))),
        ("callable", [x]) => test(matches!(x, T::Atom(_) | T::Compound(..))),
        ("number", [x]) => test(matches!(x, T::Int(_) | T::Float(_))),
        ("integer", [x]) => test(matches!(x, T::Int(_))),
        ("float", [x]) => test(matches!(x, T::Float(_))),
        ("ground", [x]) => test(x.is_ground()),
        // ProbLog's `is_list/1` also holds for a partial list (`[a | T]` with `T` unbound).
        ("is_list", [x]) => test(list_or_partial(interner, x)),
        ("=..", [term, parts]) => univ(interner, term, parts, subst),
        ("functor", [term, functor, arity]) => functor3(term, functor, arity, subst),
        ("arg", [index, term, arg]) => match (index, term) {
            (T::Int(i), T::Compound(_, term_args)) => {
                match usize::try_from(*i - 1).ok().and_then(|i| term_args.get(i)) {
                    Some(found) => unify(&[(arg.clone(), found.clone())]),
                    None => Ok(Vec::new()),
                }
            }
            (T::Int(_), T::Var(_)) | (T::Var(_), _) => Err(BuiltinError::Instantiation(
                "arg/3 needs an integer index and a compound term",
            )),
            _ => Ok(Vec::new()),
        },
        _ => return None,
    })
}

/// `Term =.. [Functor | Args]` in both directions.
fn univ(
    interner: &mut Interner,
    term: &T,
    parts: &T,
    subst: &Subst,
) -> Result<Vec<Subst>, BuiltinError> {
    let built = match term {
        T::Var(_) => {
            let Some(items) = proper_list(interner, parts) else {
                return Err(BuiltinError::Instantiation(
                    "=../2 needs a term or a proper list",
                ));
            };
            match items.split_first() {
                Some((head, [])) => head.clone(),
                Some((T::Atom(functor), rest)) => T::Compound(*functor, Rc::from(rest.to_vec())),
                _ => {
                    return Err(BuiltinError::Instantiation(
                        "=../2 needs a list starting with an atom",
                    ))
                }
            }
        }
        _ => term.clone(),
    };
    let items = match &built {
        T::Compound(functor, args) => {
            let mut items = vec![T::Atom(*functor)];
            items.extend(args.iter().cloned());
            items
        }
        other => vec![other.clone()],
    };
    let list = make_list(interner, items);
    let mut next = subst.clone();
    Ok(if next.unify(term, &built) && next.unify(parts, &list) {
        vec![next]
    } else {
        Vec::new()
    })
}

/// `functor(Term, Name, Arity)`: inspects a term, or builds one with fresh arguments.
fn functor3(term: &T, functor: &T, arity: &T, subst: &Subst) -> Result<Vec<Subst>, BuiltinError> {
    let mut next = subst.clone();
    let (name, n) = match term {
        T::Var(_) => {
            let built = match (functor, arity) {
                (_, T::Int(0)) if !matches!(functor, T::Var(_)) => functor.clone(),
                (T::Atom(sym), T::Int(n)) if *n > 0 && *n <= 1024 => {
                    let count = *n as u32;
                    let offset = next.fresh(count);
                    T::Compound(*sym, (0..count).map(|i| T::Var(offset + i)).collect())
                }
                _ => {
                    return Err(BuiltinError::Instantiation(
                        "functor/3 needs a term, or an atom and an arity",
                    ))
                }
            };
            return Ok(if next.unify(term, &built) {
                vec![next]
            } else {
                Vec::new()
            });
        }
        T::Compound(sym, args) => (T::Atom(*sym), args.len() as i64),
        other => (other.clone(), 0),
    };
    Ok(
        if next.unify(functor, &name) && next.unify(arity, &T::Int(n)) {
            vec![next]
        } else {
            Vec::new()
        },
    )
}
