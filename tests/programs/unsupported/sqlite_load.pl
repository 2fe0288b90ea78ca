% ProbLog's `sqlite_load/1` (library(db), which reads facts from a database through Python): refused
% by one diagnostic naming it. The library itself is accepted, for its `csv_load/2`.
:- use_module(library(db)).
:- sqlite_load('facts.db'). % error[E0103]
0.5::a.
query(a).
