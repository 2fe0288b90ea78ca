//! Lowering of the AST into the grounder's clauses: variables numbered per clause, lists as `'.'/2`,
//! arithmetic as compound terms, bodies as goal trees.

use super::term::{Interner, Sym, T};
use coco_grammar::ast::{self, BodyKind, CompareOp, TermKind};
use coco_grammar::Span;
use std::collections::BTreeMap;
use std::rc::Rc;

#[derive(Clone, Debug)]
pub enum Goal {
    Call(T, Span),
    Not(Box<Goal>, Span),
    And(Vec<Goal>),
    Or(Vec<Goal>),
    Compare(CompareOp, T, T, Span),
    Is(T, T, Span),
    Unify(T, T),
    NotUnify(T, T),
}

#[derive(Clone, Debug)]
pub enum ClauseHead {
    Atom { prob: Option<T>, atom: T },
    Disjunction(Vec<(T, T)>),
    Distribution { atom: T, dist: T },
}

#[derive(Clone, Debug)]
pub struct LoweredClause {
    pub head: ClauseHead,
    pub body: Option<Goal>,
    pub n_vars: u32,
    pub span: Span,
}

/// Numbers a clause's variables; `_` gets a fresh number at every occurrence.
#[derive(Default)]
pub(crate) struct VarScope {
    names: BTreeMap<String, u32>,
    next: u32,
}

impl VarScope {
    fn var(&mut self, name: &str) -> T {
        if name == "_" {
            self.next += 1;
            return T::Var(self.next - 1);
        }
        if let Some(&var) = self.names.get(name) {
            return T::Var(var);
        }
        self.names.insert(name.to_string(), self.next);
        self.next += 1;
        T::Var(self.next - 1)
    }

    pub fn n_vars(&self) -> u32 {
        self.next
    }
}

pub(crate) struct Lowerer<'a> {
    pub interner: &'a mut Interner,
}

impl Lowerer<'_> {
    pub fn sym(&mut self, name: &str) -> Sym {
        self.interner.intern(name)
    }

    pub fn term(&mut self, term: &ast::Term, scope: &mut VarScope) -> T {
        match &term.kind {
            TermKind::Var(name) => scope.var(name),
            TermKind::Atom(name) => T::Atom(self.sym(name)),
            TermKind::Int(value) => T::Int(*value),
            TermKind::Float(value) => T::float(*value),
            TermKind::Str(text) => T::Str(self.sym(text)),
            TermKind::Compound(name, args) => {
                let functor = self.sym(name);
                let args: Rc<[T]> = args.iter().map(|arg| self.term(arg, scope)).collect();
                T::Compound(functor, args)
            }
            TermKind::List(items, tail) => {
                let mut list = match tail {
                    Some(tail) => self.term(tail, scope),
                    None => T::Atom(self.sym("[]")),
                };
                let cons = self.sym(".");
                for item in items.iter().rev() {
                    let head = self.term(item, scope);
                    list = T::Compound(cons, Rc::from(vec![head, list]));
                }
                list
            }
            TermKind::Set(items) => {
                let functor = self.sym("{}");
                let args: Rc<[T]> = items.iter().map(|arg| self.term(arg, scope)).collect();
                T::Compound(functor, args)
            }
            TermKind::BinOp(op, lhs, rhs) => {
                let functor = self.sym(op.as_str());
                let args = vec![self.term(lhs, scope), self.term(rhs, scope)];
                T::Compound(functor, Rc::from(args))
            }
            TermKind::Neg(inner) => match &inner.kind {
                TermKind::Int(value) => T::Int(value.wrapping_neg()),
                TermKind::Float(value) => T::float(-value),
                _ => {
                    let functor = self.sym("-");
                    let arg = self.term(inner, scope);
                    T::Compound(functor, Rc::from(vec![arg]))
                }
            },
        }
    }

    pub fn goal(&mut self, body: &ast::Body, scope: &mut VarScope) -> Goal {
        match &body.kind {
            BodyKind::Goal(term) => Goal::Call(self.term(term, scope), term.span),
            BodyKind::Not(inner) => Goal::Not(Box::new(self.goal(inner, scope)), body.span),
            BodyKind::And(parts) => {
                Goal::And(parts.iter().map(|part| self.goal(part, scope)).collect())
            }
            BodyKind::Or(parts) => {
                Goal::Or(parts.iter().map(|part| self.goal(part, scope)).collect())
            }
            BodyKind::Compare(op, lhs, rhs) => {
                Goal::Compare(*op, self.term(lhs, scope), self.term(rhs, scope), body.span)
            }
            BodyKind::Is(lhs, rhs) => {
                Goal::Is(self.term(lhs, scope), self.term(rhs, scope), body.span)
            }
            BodyKind::Unify(lhs, rhs) => Goal::Unify(self.term(lhs, scope), self.term(rhs, scope)),
            BodyKind::NotUnify(lhs, rhs) => {
                Goal::NotUnify(self.term(lhs, scope), self.term(rhs, scope))
            }
        }
    }

    pub fn clause(&mut self, clause: &ast::Clause) -> LoweredClause {
        let mut scope = VarScope::default();
        let head = match &clause.head {
            ast::Head::Atom { prob, atom } => ClauseHead::Atom {
                prob: prob.as_ref().map(|prob| self.term(prob, &mut scope)),
                atom: self.term(atom, &mut scope),
            },
            ast::Head::Disjunction(choices) => ClauseHead::Disjunction(
                choices
                    .iter()
                    .map(|choice| {
                        (
                            self.term(&choice.prob, &mut scope),
                            self.term(&choice.atom, &mut scope),
                        )
                    })
                    .collect(),
            ),
            ast::Head::Distribution { atom, dist } => ClauseHead::Distribution {
                atom: self.term(atom, &mut scope),
                dist: self.term(dist, &mut scope),
            },
        };
        let body = clause.body.as_ref().map(|body| self.goal(body, &mut scope));
        LoweredClause {
            head,
            body,
            n_vars: scope.n_vars(),
            span: clause.span,
        }
    }

    /// A query or evidence atom: its own variable scope; returns the term and its number of variables.
    pub fn standalone(&mut self, term: &ast::Term) -> (T, u32) {
        let mut scope = VarScope::default();
        let lowered = self.term(term, &mut scope);
        (lowered, scope.n_vars())
    }
}
