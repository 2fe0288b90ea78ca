% `evidence(\+ a)` is ProbLog's spelling of `evidence(a, false)`; `evidence(\+ b, false)` of
% `evidence(b, true)`.
0.3::a.
0.6::b.
0.5::c.
x :- a ; c.
y :- b, c.
evidence(\+ a).
evidence(\+ b, false).
query(x).
query(y).
query(c).
