% ProbLog 2.3 (`problog mpe`) prints \+a, \+choice(..., c(1)), b and "% Probability: 0.336": the head c(2)
% of the annotated disjunction is used by nothing, so it counts with "none".
0.3::a.
0.6::b.
0.2::c(1); 0.5::c(2).
q :- a, c(1).
q :- b.
evidence(q, true).
