% Reachability in an undirected probabilistic graph (every edge a cycle), with a non-ground query.
0.8::e(a, b).
0.7::e(b, c).
0.6::e(c, a).
0.5::e(c, d).
0.4::e(d, e).
0.9::e(e, c).
conn(X, Y) :- e(X, Y).
conn(X, Y) :- e(Y, X).
reach(X, Y) :- conn(X, Y).
reach(X, Y) :- conn(X, Z), reach(Z, Y).
query(reach(a, X)).
