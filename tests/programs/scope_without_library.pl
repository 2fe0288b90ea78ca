% Without `:- use_module(library(scope)).`, a scope is only the program's own clauses of `':'/2`, as in
% ProbLog: no global predicates in a scope, no lists of scopes.
0.3::s1:a.
s1:b :- s1:a.
0.6::c.
s2:b :- c.
x:y:z.
deep :- x:(y:z).
query(s1:b).
query(s2:b).
query([s1, s2]:b).
query(s1:c).
query(deep).
query(x:_).
