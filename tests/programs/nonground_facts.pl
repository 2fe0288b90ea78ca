% Facts and heads with variables, grounded per call as ProbLog does: `eq(X, X).`, `a(1, _).`, a
% probabilistic fact `0.5::b(X).` (one independent choice per ground instance) and a rule head variable
% that only the caller binds.
eq(X, X).
a(1, _).
0.5::b(X).
0.3::edge(X, Y) :- node(X), node(Y), X \= Y.
node(n1).
node(n2).
node(n3).
tag(X, Y) :- node(X), Y = X.
same(X, Y) :- node(X), node(Y), eq(X, Y).
both :- b(n1), b(n2).
again :- b(n1), b(n1).
one :- a(1, anything), a(1, 42).
label(X, L) :- node(X), lab(L).
lab(red).
lab(green).
coloured(X, C) :- b(X), label(X, C).
query(same(_, _)).
query(both).
query(again).
query(one).
query(edge(n1, _)).
query(coloured(n1, _)).
query(tag(n2, _)).
