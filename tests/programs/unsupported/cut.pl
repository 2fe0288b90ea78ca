% The cut prunes alternatives, which has no declarative meaning in ProbLog's semantics.
0.5::a.
0.5::b.
first :- a, !. % error[E0103]
first :- b.
query(first).
