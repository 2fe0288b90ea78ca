% ProbLog's learning from interpretations marks the parameters to learn with `t(_)::`: refused with one
% diagnostic that says so.
t(_)::a. % error[E0103]
t(0.5)::b. % error[E0103]
c :- a, b.
query(c).
