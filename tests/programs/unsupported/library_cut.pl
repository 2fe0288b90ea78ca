% ProbLog's `library(cut)` (`cut/1`, which needs `clause/2`): refused, naming the library.
:- use_module(library(cut)). % error[E0103]
r(1, x).
r(2, y).
query(r(_, _)).
