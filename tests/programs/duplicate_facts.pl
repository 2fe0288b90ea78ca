% The same probabilistic fact written twice is two independent choices (noisy-or), as in ProbLog.
0.5::a.
0.5::a.
0.2::b.
b.
0.3::c(1).
0.4::c(1).
0.5::c(2).
any_c :- c(_).
query(a).
query(b).
query(c(X)).
query(any_c).
