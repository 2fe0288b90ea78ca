% A variable local to a negated conjunction, bound by a positive goal inside it: the conjunction is its own
% scope. Strongly connected: every pair of nodes has a path.
node(a).
node(b).
0.5::edge(a, b).
0.4::edge(b, a).
path(X, Y) :- edge(X, Y).
path(X, Y) :- edge(X, Z), path(Z, Y).
strongly_connected :- \+ (node(X), node(Y), \+ path(X, Y)).
query(strongly_connected).
