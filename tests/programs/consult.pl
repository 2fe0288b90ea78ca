% ProbLog's `consult/1`: another file's clauses join the program. A relative name is resolved against
% the directory of the file that names it (the consulted file consults its neighbour by its bare
% name, `.pl` appended), and a file consulted twice is read once.
:- consult('files/consult_graph.pl').
:- consult('files/consult_graph').

path(X, Y) :- edge(X, Y).
path(X, Y) :- edge(X, Z), path(Z, Y).

query(path(a, d)).
query(path(b, _)).
query(reachable_weight(W)).
