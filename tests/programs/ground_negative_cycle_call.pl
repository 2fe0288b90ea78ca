% A cycle through negation reached only through call/2: the checker cannot see it, the ground program does.
0.5::s(1).
p(X) :- s(X), \+ call(q, X).
q(X) :- p(X).
query(p(1)).
