% An annotated disjunction whose probabilities add up to 1 up to rounding (0.1 + 0.2 + 0.7 is
% 1.0000000000000002 in floats): accepted by ProbLog and CoCo.
0.1::a; 0.2::b; 0.7::c.
query(a).
query(b).
query(c).
