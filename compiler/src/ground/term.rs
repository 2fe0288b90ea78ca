//! Terms of the grounder: interned symbols, terms with clause-local variables, and a trail-based
//! substitution with unification.
//!
//! A clause's variables are numbered `0..n_vars`; an activation of the clause shifts them by the current
//! size of the binding store, so activations never share variables. Bindings are undone through a trail, so
//! backtracking costs only what it bound. Lists are Prolog's `'.'(Head, Tail)` and `[]`.

use std::collections::HashMap;
use std::rc::Rc;

/// An interned name (atom, functor or string text).
pub type Sym = u32;

#[derive(Clone, Debug, Default)]
pub struct Interner {
    names: Vec<String>,
    index: HashMap<String, Sym>,
}

impl Interner {
    pub fn intern(&mut self, name: &str) -> Sym {
        if let Some(&sym) = self.index.get(name) {
            return sym;
        }
        let sym = self.names.len() as Sym;
        self.names.push(name.to_string());
        self.index.insert(name.to_string(), sym);
        sym
    }

    pub fn lookup(&self, name: &str) -> Option<Sym> {
        self.index.get(name).copied()
    }

    pub fn name(&self, sym: Sym) -> &str {
        self.names.get(sym as usize).map_or("?", String::as_str)
    }
}

/// A term; `Var` indexes the binding store of the current derivation.
#[derive(Clone, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum T {
    Var(u32),
    Atom(Sym),
    Int(i64),
    /// A float by its bit pattern, so that terms can be hashed and ordered; `-0.0` is stored as `0.0`.
    Float(u64),
    Str(Sym),
    Compound(Sym, Rc<[T]>),
}

impl T {
    pub fn float(value: f64) -> T {
        T::Float(if value == 0.0 {
            0.0f64.to_bits()
        } else {
            value.to_bits()
        })
    }

    pub fn as_number(&self) -> Option<f64> {
        match self {
            T::Int(value) => Some(*value as f64),
            T::Float(bits) => Some(f64::from_bits(*bits)),
            _ => None,
        }
    }

    pub fn functor(&self) -> Option<(Sym, usize)> {
        match self {
            T::Atom(sym) => Some((*sym, 0)),
            T::Compound(sym, args) => Some((*sym, args.len())),
            _ => None,
        }
    }

    pub fn args(&self) -> &[T] {
        match self {
            T::Compound(_, args) => args,
            _ => &[],
        }
    }

    /// Shifts every variable by `offset` (renaming a clause apart for one activation).
    pub fn shift(&self, offset: u32) -> T {
        match self {
            T::Var(var) => T::Var(var + offset),
            T::Compound(functor, args) => {
                T::Compound(*functor, args.iter().map(|arg| arg.shift(offset)).collect())
            }
            other => other.clone(),
        }
    }

    pub fn is_ground(&self) -> bool {
        match self {
            T::Var(_) => false,
            T::Compound(_, args) => args.iter().all(T::is_ground),
            _ => true,
        }
    }
}

/// The binding store of one derivation: `bindings[v]` is the term bound to variable `v`.
#[derive(Clone, Debug, Default)]
pub struct Subst {
    bindings: Vec<Option<T>>,
    trail: Vec<u32>,
}

impl Subst {
    /// Makes room for `n` fresh variables; returns the offset to shift a clause's variables by.
    pub fn fresh(&mut self, n: u32) -> u32 {
        let offset = self.bindings.len() as u32;
        self.bindings.extend(std::iter::repeat_n(None, n as usize));
        offset
    }

    /// Bytes the store holds (bindings and trail), for the grounder's memory budget.
    pub fn heap_bytes(&self) -> usize {
        self.bindings.len() * std::mem::size_of::<Option<T>>()
            + self.trail.len() * std::mem::size_of::<u32>()
    }

    pub fn mark(&self) -> usize {
        self.trail.len()
    }

    pub fn undo(&mut self, mark: usize) {
        while self.trail.len() > mark {
            if let Some(var) = self.trail.pop() {
                if let Some(slot) = self.bindings.get_mut(var as usize) {
                    *slot = None;
                }
            }
        }
    }

    fn deref<'a>(&'a self, mut term: &'a T) -> &'a T {
        while let T::Var(var) = term {
            match self.bindings.get(*var as usize) {
                Some(Some(bound)) => term = bound,
                _ => break,
            }
        }
        term
    }

    /// The term with every bound variable replaced by its value.
    pub fn resolve(&self, term: &T) -> T {
        match self.deref(term) {
            T::Compound(functor, args) => {
                T::Compound(*functor, args.iter().map(|arg| self.resolve(arg)).collect())
            }
            other => other.clone(),
        }
    }

    fn bind(&mut self, var: u32, term: T) {
        if let Some(slot) = self.bindings.get_mut(var as usize) {
            *slot = Some(term);
            self.trail.push(var);
        }
    }

    /// Unifies two terms (without occurs check, as Prolog); on failure the bindings made are undone.
    pub fn unify(&mut self, a: &T, b: &T) -> bool {
        let mark = self.mark();
        if self.unify_inner(a, b) {
            true
        } else {
            self.undo(mark);
            false
        }
    }

    fn unify_inner(&mut self, a: &T, b: &T) -> bool {
        let a = self.deref(a).clone();
        let b = self.deref(b).clone();
        match (&a, &b) {
            (T::Var(x), T::Var(y)) if x == y => true,
            (T::Var(x), _) => {
                self.bind(*x, b);
                true
            }
            (_, T::Var(y)) => {
                self.bind(*y, a);
                true
            }
            (T::Compound(f, xs), T::Compound(g, ys)) => {
                f == g
                    && xs.len() == ys.len()
                    && xs
                        .iter()
                        .zip(ys.iter())
                        .all(|(x, y)| self.unify_inner(x, y))
            }
            _ => a == b,
        }
    }
}

/// A term with its variables renumbered in order of first occurrence: two calls that are variants of each
/// other get the same key (the tabling key).
pub fn variant_key(term: &T) -> T {
    fn walk(term: &T, names: &mut Vec<u32>) -> T {
        match term {
            T::Var(var) => {
                let idx = names.iter().position(|v| v == var).unwrap_or_else(|| {
                    names.push(*var);
                    names.len() - 1
                });
                T::Var(idx as u32)
            }
            T::Compound(functor, args) => {
                T::Compound(*functor, args.iter().map(|arg| walk(arg, names)).collect())
            }
            other => other.clone(),
        }
    }
    walk(term, &mut Vec::new())
}

/// Prolog-style text of a term, for output and diagnostics.
pub fn term_text(interner: &Interner, term: &T) -> String {
    match term {
        T::Var(var) => format!("_G{var}"),
        T::Atom(sym) if interner.name(*sym) == "[]" => "[]".to_string(),
        T::Atom(sym) => coco_grammar::print::atom_text(interner.name(*sym)),
        T::Int(value) => value.to_string(),
        T::Float(bits) => python_float_text(f64::from_bits(*bits)),
        T::Str(sym) => format!("{:?}", interner.name(*sym)),
        T::Compound(functor, args) => {
            let name = interner.name(*functor);
            if name == "." && args.len() == 2 {
                return list_text(interner, term);
            }
            if let (Some((priority, kind)), [lhs, rhs]) = (binary_operator(name), &args[..]) {
                return operator_text(interner, name, priority, kind, lhs, rhs);
            }
            let args: Vec<String> = args
                .iter()
                .map(|arg| argument_text(interner, arg))
                .collect();
            format!(
                "{}({})",
                coco_grammar::print::atom_text(name),
                args.join(",")
            )
        }
    }
}

/// A float as ProbLog prints it (Python's `repr`): the shortest digits that read back, in positional form
/// from 1e-4 up to 1e16 (`0.0001`, `2.0`), in exponent form outside it with a signed two-digit exponent
/// (`1e-05`, `1.5e+16`).
pub fn python_float_text(value: f64) -> String {
    if value.is_nan() {
        return "nan".to_string();
    }
    if value.is_infinite() {
        return if value > 0.0 { "inf" } else { "-inf" }.to_string();
    }
    // `{:e}` gives the shortest round-tripping digits: `d.ddde-x`.
    let scientific = format!("{value:e}");
    let (mantissa, exponent) = scientific.split_once('e').unwrap_or((&scientific, "0"));
    let exponent: i32 = exponent.parse().unwrap_or(0);
    if value == 0.0 || (-4..16).contains(&exponent) {
        let text = format!("{value}");
        if text.contains('.') {
            text
        } else {
            format!("{text}.0")
        }
    } else {
        let sign = if exponent < 0 { '-' } else { '+' };
        format!("{mantissa}e{sign}{:02}", exponent.abs())
    }
}

/// How an operator associates: `xfx` (neither side), `xfy` (right), `yfx` (left).
#[derive(Clone, Copy, PartialEq, Eq)]
enum Associativity {
    None,
    Right,
    Left,
}

/// ProbLog's binary operators that a term may hold (its parser's table), with priority and associativity.
fn binary_operator(name: &str) -> Option<(u16, Associativity)> {
    use Associativity::{Left, None, Right};
    Some(match name {
        "=" | "\\=" | "==" | "\\==" | "@<" | "@>" | "@=<" | "@>=" | "is" | "<" | ">" | "=<"
        | ">=" | "=:=" | "=\\=" | "=.." => (700, None),
        "," => (1000, Right),
        ":" => (600, Right),
        "+" | "-" | "/\\" | "\\/" | "xor" => (500, Left),
        "*" | "/" | "//" | "mod" | "rem" | "div" | "<<" | ">>" => (400, Left),
        "**" => (200, None),
        "^" => (200, Right),
        _ => return Option::None,
    })
}

/// A binary operator term as ProbLog prints it: infix, symbolic operators without spaces (`1-3`), word
/// operators with (`7 mod 2`), an argument in parentheses when its own operator binds less tightly.
fn operator_text(
    interner: &Interner,
    name: &str,
    priority: u16,
    associativity: Associativity,
    lhs: &T,
    rhs: &T,
) -> String {
    let side = |arg: &T, free: Associativity| {
        let text = term_text(interner, arg);
        let inner = match arg {
            T::Compound(functor, args) if args.len() == 2 => {
                binary_operator(interner.name(*functor)).map(|(p, _)| p)
            }
            _ => Option::None,
        };
        match inner {
            Some(p) if p > priority || (p == priority && associativity != free) => {
                format!("({text})")
            }
            _ => text,
        }
    };
    let left = side(lhs, Associativity::Left);
    let right = side(rhs, Associativity::Right);
    if name.starts_with(|c: char| c.is_ascii_lowercase()) {
        format!("{left} {name} {right}")
    } else {
        format!("{left}{name}{right}")
    }
}

/// A term as an argument or a list element, where a conjunction needs parentheses (`f((a,b))`).
fn argument_text(interner: &Interner, term: &T) -> String {
    match term {
        T::Compound(functor, args) if interner.name(*functor) == "," && args.len() == 2 => {
            format!("({})", term_text(interner, term))
        }
        _ => term_text(interner, term),
    }
}

fn list_text(interner: &Interner, term: &T) -> String {
    let mut items = Vec::new();
    let mut current = term;
    loop {
        match current {
            T::Compound(functor, args) if interner.name(*functor) == "." && args.len() == 2 => {
                items.push(argument_text(interner, &args[0]));
                current = &args[1];
            }
            T::Atom(sym) if interner.name(*sym) == "[]" => return format!("[{}]", items.join(",")),
            other => return format!("[{}|{}]", items.join(","), term_text(interner, other)),
        }
    }
}
