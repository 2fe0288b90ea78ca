% FIXME: a variable local to a negated conjunction (bound by a positive goal inside it) is rejected.
% ProbLog 2 answers strongly_connected: 0.200000000000 (tests/programs/graph_negation.pl shows the
% workaround: name the conjunction as a helper predicate). Today the safety check reports E0202 for X, Y.
node(a).
node(b).
0.5::edge(a, b).
0.4::edge(b, a).
path(X, Y) :- edge(X, Y).
path(X, Y) :- edge(X, Z), path(Z, Y).
strongly_connected :- \+ (node(X), node(Y), \+ path(X, Y)). % error[E0202] error[E0202]
query(strongly_connected).
