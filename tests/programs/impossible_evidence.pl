% Evidence with probability 0: b needs a, and a is observed false.
0.3::a.
b :- a.
evidence(b, true).
evidence(a, false).
query(a).
