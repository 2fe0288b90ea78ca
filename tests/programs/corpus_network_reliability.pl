% Network reliability (a classic ProbLog example): each link works independently, a node can reach
% another through working links; a component that fails breaks every link through it.
0.9::link(s, a). 0.8::link(s, b). 0.7::link(a, c). 0.6::link(b, c). 0.5::link(a, b). 0.9::link(c, t).
0.95::up(a). 0.9::up(b). 0.99::up(c).
up(s). up(t).
works(X, Y) :- link(X, Y), up(X), up(Y).
connected(X, Y) :- works(X, Y).
connected(X, Y) :- works(X, Z), connected(Z, Y).
query(connected(s, t)).
query(connected(a, t)).
evidence(up(b), false).
