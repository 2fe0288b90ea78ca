//! The abstract syntax tree of a constitution file, as the parser classifies it. No meaning: names are not
//! resolved, numbers are not checked, probabilities are not evaluated. Every node carries its `Span`.
//!
//! A file is a list of items. Clauses keep ProbLog's shapes: a (possibly probabilistic) fact or rule, an
//! annotated disjunction, or a distributional clause `head ~ dist(...)`. The directives `query/1`,
//! `evidence/1,2` and `doubt_feature/2`, and the stdlib's `:- builtin(...)` declarations, are items of their
//! own, so that later phases never re-discover them from clause shapes.

use crate::span::Span;

#[derive(Clone, Debug, PartialEq, Default)]
pub struct SourceFile {
    pub items: Vec<Item>,
    /// The atoms named in clauses the parser skipped after a syntax error. The checker still runs on
    /// `items`; it does not call these names unknown or unused, since a skipped clause may define or use
    /// them.
    pub unparsed_names: std::collections::BTreeSet<String>,
}

#[derive(Clone, Debug, PartialEq)]
pub enum Item {
    Clause(Clause),
    Query(Query),
    Evidence(Evidence),
    DoubtFeature(DoubtFeature),
    Builtin(BuiltinDecl),
    /// Any other `:- Goal.` directive, e.g. `:- use_module(library(lists)).`; the compiler decides.
    Directive(Term),
}

impl Item {
    /// The predicates (name, arity) a clause item defines: one, or several for an annotated disjunction;
    /// none for a directive.
    pub fn head_keys(&self) -> Vec<(String, usize)> {
        let Item::Clause(clause) = self else {
            return Vec::new();
        };
        let atoms: Vec<&Term> = match &clause.head {
            Head::Atom { atom, .. } | Head::Distribution { atom, .. } => vec![atom],
            Head::Disjunction(choices) => choices.iter().map(|choice| &choice.atom).collect(),
        };
        atoms
            .into_iter()
            .filter_map(|atom| atom.functor())
            .map(|(name, arity)| (name.to_string(), arity))
            .collect()
    }

    pub fn span(&self) -> Span {
        match self {
            Item::Clause(clause) => clause.span,
            Item::Query(query) => query.span,
            Item::Evidence(evidence) => evidence.span,
            Item::DoubtFeature(feature) => feature.span,
            Item::Builtin(builtin) => builtin.span,
            Item::Directive(term) => term.span,
        }
    }
}

/// `head.`, `head :- body.`, `p :: head :- body.`, `p1::h1; p2::h2 :- body.`, `head ~ dist :- body.`
#[derive(Clone, Debug, PartialEq)]
pub struct Clause {
    pub head: Head,
    pub body: Option<Body>,
    /// Text of the `%!` doc comment lines directly above the clause, joined by newlines.
    pub doc: Option<String>,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub enum Head {
    /// `a(X)` or `p :: a(X)`; `prob` is the annotation as written (a number, `1/10`, a variable, ...).
    Atom { prob: Option<Term>, atom: Term },
    /// `p1::h1; p2::h2; ...`, an annotated disjunction with at least two choices.
    Disjunction(Vec<Choice>),
    /// `atom ~ dist(params...)`, a distributional clause; `dist` is kept as a term.
    Distribution { atom: Term, dist: Term },
}

/// One `p :: atom` alternative of an annotated disjunction.
#[derive(Clone, Debug, PartialEq)]
pub struct Choice {
    pub prob: Term,
    pub atom: Term,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Body {
    pub kind: BodyKind,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub enum BodyKind {
    /// A call of a predicate: an atom (`true`, `fail`, `a`) or a compound (`p(X, y)`).
    Goal(Term),
    /// `\+ G` or `not(G)`.
    Not(Box<Body>),
    /// `G1, G2, ...` (at least two).
    And(Vec<Body>),
    /// `G1; G2; ...` (at least two).
    Or(Vec<Body>),
    /// `L op R` for an arithmetic comparison.
    Compare(CompareOp, Term, Term),
    /// `L is R`.
    Is(Term, Term),
    /// `L = R`.
    Unify(Term, Term),
    /// `L \= R`.
    NotUnify(Term, Term),
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum CompareOp {
    Lt,
    Gt,
    Le,
    Ge,
    Eq,
    Ne,
}

impl CompareOp {
    pub fn as_str(self) -> &'static str {
        match self {
            CompareOp::Lt => "<",
            CompareOp::Gt => ">",
            CompareOp::Le => "=<",
            CompareOp::Ge => ">=",
            CompareOp::Eq => "=:=",
            CompareOp::Ne => "=\\=",
        }
    }

    pub fn parse(text: &str) -> Option<CompareOp> {
        Some(match text {
            "<" => CompareOp::Lt,
            ">" => CompareOp::Gt,
            "=<" => CompareOp::Le,
            ">=" => CompareOp::Ge,
            "=:=" => CompareOp::Eq,
            "=\\=" => CompareOp::Ne,
            _ => return None,
        })
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct Term {
    pub kind: TermKind,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub enum TermKind {
    /// A variable; `_` is the anonymous variable, `_Name` a named one that is allowed to be a singleton.
    Var(String),
    /// An atom, also a quoted one (`'New York'`); the name is stored unquoted.
    Atom(String),
    Int(i64),
    Float(f64),
    /// A double-quoted string.
    Str(String),
    /// `f(a1, ..., an)` with n >= 1; operators that are not arithmetic (`,`, `;`, `:-`, `::`, `~`,
    /// comparisons, `\+`) appear as compounds with the operator as functor when nested inside a term.
    Compound(String, Vec<Term>),
    /// `[a, b | Tail]`; `[]` is `List(vec![], None)`.
    List(Vec<Term>, Option<Box<Term>>),
    /// `{a, b, c}`: a set of values (the categorical domain of a doubt feature).
    Set(Vec<Term>),
    /// An arithmetic expression `L op R`.
    BinOp(ArithOp, Box<Term>, Box<Term>),
    /// Unary minus `-T`.
    Neg(Box<Term>),
}

/// Terms are dropped without recursion: a term nested 10^6 deep (a user's input, before the parser rejects
/// it) would otherwise overflow the stack while being freed.
impl Drop for Term {
    fn drop(&mut self) {
        let mut stack: Vec<Term> = Vec::new();
        take_children(&mut self.kind, &mut stack);
        while let Some(mut term) = stack.pop() {
            take_children(&mut term.kind, &mut stack);
            // `term` has no children left here, so freeing it recurses no further.
        }
    }
}

/// Moves the children of a term out onto `stack`, leaving the term childless.
fn take_children(kind: &mut TermKind, stack: &mut Vec<Term>) {
    let leaf = || Term::new(TermKind::Int(0), Span::default());
    match kind {
        TermKind::Compound(_, args) | TermKind::Set(args) => stack.append(args),
        TermKind::List(items, tail) => {
            stack.append(items);
            if let Some(tail) = tail.take() {
                stack.push(*tail);
            }
        }
        TermKind::BinOp(_, lhs, rhs) => {
            stack.push(std::mem::replace(&mut **lhs, leaf()));
            stack.push(std::mem::replace(&mut **rhs, leaf()));
        }
        TermKind::Neg(inner) => stack.push(std::mem::replace(&mut **inner, leaf())),
        _ => {}
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ArithOp {
    Add,
    Sub,
    Mul,
    Div,
    IntDiv,
    Mod,
    Pow,
}

impl ArithOp {
    pub fn as_str(self) -> &'static str {
        match self {
            ArithOp::Add => "+",
            ArithOp::Sub => "-",
            ArithOp::Mul => "*",
            ArithOp::Div => "/",
            ArithOp::IntDiv => "//",
            ArithOp::Mod => "mod",
            ArithOp::Pow => "**",
        }
    }

    /// Binding strength as in Prolog: 500 for `+ -`, 400 for `* / // mod`, 200 for `**` and `^`.
    pub fn precedence(self) -> u32 {
        match self {
            ArithOp::Add | ArithOp::Sub => 500,
            ArithOp::Mul | ArithOp::Div | ArithOp::IntDiv | ArithOp::Mod => 400,
            ArithOp::Pow => 200,
        }
    }
}

impl Term {
    pub fn new(kind: TermKind, span: Span) -> Term {
        Term { kind, span }
    }

    /// Adds the term's variables (`_` included) to `names` in order of first appearance, each once.
    pub fn collect_variables(&self, names: &mut Vec<String>) {
        match &self.kind {
            TermKind::Var(name) if !names.contains(name) => names.push(name.clone()),
            TermKind::Compound(_, items) | TermKind::Set(items) | TermKind::List(items, None) => {
                items.iter().for_each(|item| item.collect_variables(names))
            }
            TermKind::List(items, Some(tail)) => {
                items.iter().for_each(|item| item.collect_variables(names));
                tail.collect_variables(names);
            }
            TermKind::BinOp(_, lhs, rhs) => {
                lhs.collect_variables(names);
                rhs.collect_variables(names);
            }
            TermKind::Neg(inner) => inner.collect_variables(names),
            _ => {}
        }
    }

    /// The names of the atoms and functors in the term, without recursion.
    pub fn names(&self) -> std::collections::BTreeSet<String> {
        let mut names = std::collections::BTreeSet::new();
        let mut stack = vec![self];
        while let Some(term) = stack.pop() {
            match &term.kind {
                TermKind::Atom(name) => {
                    names.insert(name.clone());
                }
                TermKind::Compound(name, args) => {
                    names.insert(name.clone());
                    stack.extend(args.iter());
                }
                TermKind::Set(items) | TermKind::List(items, None) => stack.extend(items.iter()),
                TermKind::List(items, Some(tail)) => {
                    stack.extend(items.iter());
                    stack.push(tail);
                }
                TermKind::BinOp(_, lhs, rhs) => {
                    stack.push(lhs);
                    stack.push(rhs);
                }
                TermKind::Neg(inner) => stack.push(inner),
                _ => {}
            }
        }
        names
    }

    /// How deep the term nests, counted without recursion. A right-nested chain of `,` or `;` (a long
    /// clause body) counts as one level: the classifier flattens it.
    pub fn depth(&self) -> usize {
        let mut deepest = 0;
        let mut stack: Vec<(&Term, usize)> = vec![(self, 1)];
        while let Some((term, depth)) = stack.pop() {
            deepest = deepest.max(depth);
            match &term.kind {
                TermKind::Compound(name, args)
                    if (name == "," || name == ";") && args.len() == 2 =>
                {
                    stack.push((&args[0], depth + 1));
                    stack.push((&args[1], depth));
                }
                TermKind::Compound(_, args) | TermKind::Set(args) | TermKind::List(args, None) => {
                    stack.extend(args.iter().map(|arg| (arg, depth + 1)));
                }
                TermKind::List(items, Some(tail)) => {
                    stack.extend(items.iter().map(|item| (item, depth + 1)));
                    stack.push((tail, depth + 1));
                }
                TermKind::BinOp(_, lhs, rhs) => {
                    stack.push((lhs, depth + 1));
                    stack.push((rhs, depth + 1));
                }
                TermKind::Neg(inner) => stack.push((inner, depth + 1)),
                _ => {}
            }
        }
        deepest
    }

    /// Name and arity when the term is an atom or a compound (a callable term).
    pub fn functor(&self) -> Option<(&str, usize)> {
        match &self.kind {
            TermKind::Atom(name) => Some((name.as_str(), 0)),
            TermKind::Compound(name, args) => Some((name.as_str(), args.len())),
            _ => None,
        }
    }

    /// Replaces every occurrence of the variable `name` by the atom `atom`, keeping each occurrence's span.
    pub fn substitute_var(&mut self, name: &str, atom: &str) {
        match &mut self.kind {
            TermKind::Var(var) if var == name => self.kind = TermKind::Atom(atom.to_string()),
            TermKind::Compound(_, args) | TermKind::Set(args) | TermKind::List(args, None) => args
                .iter_mut()
                .for_each(|arg| arg.substitute_var(name, atom)),
            TermKind::List(items, Some(tail)) => {
                items
                    .iter_mut()
                    .for_each(|item| item.substitute_var(name, atom));
                tail.substitute_var(name, atom);
            }
            TermKind::BinOp(_, lhs, rhs) => {
                lhs.substitute_var(name, atom);
                rhs.substitute_var(name, atom);
            }
            TermKind::Neg(inner) => inner.substitute_var(name, atom),
            _ => {}
        }
    }

    /// The arguments of a compound (empty for an atom or anything else).
    pub fn args(&self) -> &[Term] {
        match &self.kind {
            TermKind::Compound(_, args) => args,
            _ => &[],
        }
    }

    /// Calls `visit` on every variable occurrence, left to right.
    pub fn for_each_var<'a>(&'a self, visit: &mut impl FnMut(&'a str, Span)) {
        match &self.kind {
            TermKind::Var(name) => visit(name, self.span),
            TermKind::Atom(_) | TermKind::Int(_) | TermKind::Float(_) | TermKind::Str(_) => {}
            TermKind::Compound(_, args) | TermKind::Set(args) => {
                args.iter().for_each(|arg| arg.for_each_var(visit))
            }
            TermKind::List(items, tail) => {
                items.iter().for_each(|item| item.for_each_var(visit));
                if let Some(tail) = tail {
                    tail.for_each_var(visit);
                }
            }
            TermKind::BinOp(_, lhs, rhs) => {
                lhs.for_each_var(visit);
                rhs.for_each_var(visit);
            }
            TermKind::Neg(inner) => inner.for_each_var(visit),
        }
    }
}

/// `query(Atom).`, `query(\+ Atom).`, or a query given by a rule, `query(p(X)) :- item(X).`
#[derive(Clone, Debug, PartialEq)]
pub struct Query {
    /// The queried atom (without the `\+` of a negated query).
    pub atom: Term,
    /// `query(\+ Atom)`: the probability that the atom is false, printed as `\+atom`.
    pub negated: bool,
    /// A query given by a rule: its instances are the solutions of the clause with head
    /// `QUERY_RULE_HEAD(Atom)` the classifier put beside it (ProbLog grounds the body: every instance
    /// that can be derived is queried, whatever its probability).
    pub rule: bool,
    pub span: Span,
}

/// The predicate that holds the queries given by rules: `query(p(X)) :- item(X).` becomes the clause
/// `'$query'(p(X)) :- item(X).` and a [`Query`] with `rule` set. A name no program can write unquoted.
pub const QUERY_RULE_HEAD: &str = "$query";

impl Query {
    /// The term as written in the directive: `\+ atom` for a negated query.
    pub fn written(&self) -> Term {
        if !self.negated {
            return self.atom.clone();
        }
        Term {
            kind: TermKind::Compound("\\+".to_string(), vec![self.atom.clone()]),
            span: self.atom.span,
        }
    }
}

/// The term ProbLog's aggregate `sum<V>` parses to: `'$aggregate'(sum, V)`. Only the last argument of
/// a rule's head may be one; the classifier rewrites that rule into a call of ProbLog's `aggregate/5`.
pub const AGGREGATE_TERM: &str = "$aggregate";

/// `evidence(Atom, true|false).` or `evidence(Atom).` (meaning true), or given by a rule,
/// `evidence(p(X)) :- item(X).`
#[derive(Clone, Debug, PartialEq)]
pub struct Evidence {
    pub atom: Term,
    pub value: bool,
    /// Evidence given by a rule: every instance of `EVIDENCE_RULE_HEAD(Atom, Value)` the rule derives is
    /// evidence (ProbLog grounds the body, as for a query rule, whatever its probability).
    pub rule: bool,
    pub span: Span,
}

/// The predicate that holds the evidence given by rules: `evidence(p(X), false) :- item(X).` becomes
/// the clause `'$evidence'(p(X), false) :- item(X).` and an [`Evidence`] with `rule` set.
pub const EVIDENCE_RULE_HEAD: &str = "$evidence";

impl Evidence {
    /// `'$evidence'(Atom, Value)`, the head of the clause an evidence rule becomes. The value is part of
    /// it so that rules giving the same atom both values do not share their instances.
    pub fn rule_head(&self) -> Term {
        let value = Term::new(TermKind::Atom(self.value.to_string()), self.atom.span);
        Term::new(
            TermKind::Compound(
                EVIDENCE_RULE_HEAD.to_string(),
                vec![self.atom.clone(), value],
            ),
            self.span,
        )
    }
}

/// `doubt_feature(Name, {c1, c2}).` or `doubt_feature(Name, [Lo, Hi]).`
#[derive(Clone, Debug, PartialEq)]
pub struct DoubtFeature {
    pub name: String,
    pub name_span: Span,
    pub domain: DoubtDomain,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub enum DoubtDomain {
    /// `{c1, c2, ...}`: the values as written (the checker wants atoms, distinct, at least one).
    Categorical(Vec<Term>),
    /// `[Lo, Hi]`: the bounds as written (the checker wants numbers with Lo < Hi).
    Continuous(Term, Term),
}

/// `:- builtin(name(type1, ..., typeN), kind).` in a stdlib file, with its `%!` doc comment.
#[derive(Clone, Debug, PartialEq)]
pub struct BuiltinDecl {
    pub name: String,
    pub name_span: Span,
    /// Argument types as written: `location`, `tag`, `number`, `integer`, `atom`, `list`, `term`.
    pub params: Vec<(String, Span)>,
    /// `probability` (a probabilistic fact per argument tuple), `normal` (a normal random variable),
    /// `deterministic` (a logical builtin).
    pub kind: String,
    pub kind_span: Span,
    pub doc: Option<String>,
    pub span: Span,
}
