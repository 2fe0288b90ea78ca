% The probabilities of an annotated disjunction add up to 1.001: ProbLog refuses it (its tolerance is
% about 1e-12), and so does CoCo (E0204; CoCo tolerates 1e-9 of rounding).
0.5::a; 0.501::b.
query(a).
query(b).
