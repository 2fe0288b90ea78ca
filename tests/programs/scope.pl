% ProbLog's scopes (`library(scope)`): `s1:a` is the term `':'(s1, a)`, and clauses with such heads are
% clauses of `':'/2`. The library adds conjunctions `S:(A, B)`, lists of scopes `[s1, s2]:G` (any one
% of them, in any order) and the global predicates in every scope (`s1:c` is `c`).
:- use_module(library(scope)).
0.3::s1:a.
s1:b :- s1:a.
0.6::c.
s2:b :- c.
0.5::s2:d.
0.8::e(1). 0.4::e(2).
s1:f(X) :- e(X).
both :- s1:(a, b).
neither :- \+ s1:a, \+ s2:d.
mixed :- s2:(b, d).
listed(X) :- [s1, s2]:f(X).
query(s1:b).
query(s2:b).
query([s1, s2]:b).
query(s1:c).
query(s2:(c, d)).
query(both).
query(neither).
query(mixed).
query(s1:f(_)).
query(listed(_)).
query(s2:e(_)).
query([s2, s1]:d).
