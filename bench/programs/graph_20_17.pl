% Benchmark program: 20 probabilistic facts (edges of a directed graph on 8 nodes, with cycles) and
% 17 rules (reachability, cycles through two nodes, negation), queried for 7 atoms. Used by
% runtime/benches/inference.rs and bench/run.sh; tests/programs/graph_cycles_negation.pl is a copy.
0.6::edge(n1, n2).
0.4::edge(n1, n3).
0.7::edge(n2, n4).
0.3::edge(n2, n5).
0.5::edge(n3, n4).
0.2::edge(n3, n6).
0.8::edge(n4, n5).
0.4::edge(n4, n7).
0.6::edge(n5, n8).
0.3::edge(n5, n2).
0.5::edge(n6, n7).
0.2::edge(n6, n1).
0.7::edge(n7, n8).
0.1::edge(n7, n3).
0.4::edge(n8, n6).
0.3::edge(n2, n1).
0.5::edge(n4, n3).
0.2::edge(n8, n5).
0.6::edge(n3, n5).
0.3::edge(n1, n6).
path(X, Y) :- edge(X, Y).
path(X, Y) :- edge(X, Z), path(Z, Y).
connected(X, Y) :- path(X, Y), path(Y, X).
reach_target :- path(n1, n8).
loop(X) :- path(X, X).
any_loop :- loop(n1) ; loop(n5).
blocked :- \+ path(n1, n8).
detour :- path(n1, n4), path(n4, n8).
direct :- edge(n1, n2), edge(n2, n5), edge(n5, n8).
alt_route :- path(n1, n8), \+ direct.
two_way(X, Y) :- edge(X, Y), edge(Y, X).
has_two_way :- two_way(_, _).
robust :- detour, alt_route.
safe :- reach_target, \+ any_loop.
fragile :- reach_target, \+ robust.
mission :- safe ; robust.
alarm :- blocked, any_loop.
query(reach_target).
query(connected(n1, n5)).
query(any_loop).
query(mission).
query(fragile).
query(alarm).
query(has_two_way).
