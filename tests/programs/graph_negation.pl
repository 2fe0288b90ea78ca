% Negation over a recursive (cyclic) predicate: nodes the source cannot reach, and an all-pairs query.
node(a).
node(b).
node(c).
node(d).
0.5::edge(a, b).
0.4::edge(b, c).
0.3::edge(c, a).
0.6::edge(c, d).
0.2::edge(d, b).
path(X, Y) :- edge(X, Y).
path(X, Y) :- edge(X, Z), path(Z, Y).
cut_off(X) :- node(X), X \= a, \+ path(a, X).
strongly_connected :- \+ missing_pair.
missing_pair :- node(X), node(Y), \+ path(X, Y).
query(cut_off(X)).
query(path(X, a)).
query(strongly_connected).
