% Corpus: probabilistic graph reachability with a path list (cycle-free by the visited list).
:- use_module(library(lists)).
0.6::edge(1, 2). 0.1::edge(1, 3). 0.4::edge(2, 5). 0.3::edge(2, 6).
0.3::edge(3, 4). 0.8::edge(4, 5). 0.2::edge(5, 6). 0.5::edge(6, 1).
path(X, Y, P) :- walk(X, Y, [X], Q), reverse(Q, P).
walk(X, X, V, V).
walk(X, Y, V, P) :- edge(X, Z), \+ member(Z, V), walk(Z, Y, [Z | V], P).
reach(X, Y) :- path(X, Y, _).
query(reach(1, 6)).
query(reach(1, 5)).
query(path(1, 6, [1, 2, 6])).
