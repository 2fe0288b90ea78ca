% ProbLog's `subquery/2` (a probability computed inside the program): refused, naming it.
0.5::a.
b :- subquery(a, P), P > 0.4. % error[E0103]
query(b).
query(a).
