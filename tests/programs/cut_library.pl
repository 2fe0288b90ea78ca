% ProbLog's `library(cut)`: the clauses of `r/3` are indexed by their first argument, and `cut(r(A, B))`
% tries them in index order (1, 2, 3; not program order), each only when no earlier one succeeds.
:- use_module(library(cut)).
0.5::r(2, a, c).
0.4::r(1, a, b).
0.7::r(3, b, c).
q(A, B) :- cut(r(A, B)).
p(X) :- cut(r(a, X)).
from(X) :- cut(r(X, c)).
which(I, X) :- cut(r(a, X), I).
% Rules are indexed clauses too; the index need not be a number.
0.6::t.
0.3::u.
s(second, low) :- t.
s(first, high) :- u.
0.9::s(third, any).
level(L) :- cut(s(L)).
query(q(_, _)).
query(p(_)).
query(from(_)).
query(which(_, _)).
query(level(_)).
