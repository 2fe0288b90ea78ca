% A negative head under evidence: `p` is 0.6 * (1 - 0.3) * (1 - 0.4) = 0.252 given `s`.
0.6::q.
0.5::s.
p :- q.
0.3::\+ p :- s.
0.4::\+ p.
r :- \+ p.
evidence(s).
query(p).
query(r).
