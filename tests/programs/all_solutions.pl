% all/3 (one element per distinct answer of template and goal variables; fails when nothing holds),
% all_or_none/3 (gives [] then) and forall/2 (ProbLog's `\+ (C, \+ A)`), over probabilistic goals.
:- use_module(library(lists)).
0.5::p(1).
0.4::p(2).
q(3).
q(1).
0.3::r.
0.6::s.
t(1) :- r.
t(1) :- s.
t(2).
w(a, 1).
0.5::w(b, 1).
w(c, 2).
answers(L) :- all(X, t(X), L).
distinct(L) :- all(X, w(_, X), L).
maybe(L) :- all(X, p(X), L).
or_none(L) :- all_or_none(X, p(X), L).
positive :- forall(q(X), X > 0).
above_one :- forall(p(X), X > 1).
both :- forall(member(X, [1, 2]), p(X)).
vacuous :- forall(fail, p(3)).
query(answers(_)).
query(distinct(_)).
query(maybe(_)).
query(or_none(_)).
query(positive).
query(above_one).
query(both).
query(vacuous).
