% ProbLog's negative heads: an atom holds when a positive clause derives it and no negative clause fires
% (`a` is 0.8 * (1 - 0.5 * 0.5) = 0.6 in ProbLog). With arguments, several negative clauses, a negative
% probabilistic fact, and a negative head without a probability.
0.5::c.
0.8::a.
0.5::\+ a :- c.
0.6::q(1).
0.3::q(2).
r(1).
r(2).
r(3).
p(X) :- r(X).
0.5::\+ p(X) :- q(X).
0.2::p(4).
0.4::d.
0.7::s.
t :- d.
t :- s.
0.3::\+ t :- c.
0.4::\+ t.
never :- s.
\+ never :- d.
uses_not_t :- \+ t.
query(a).
query(p(X)).
query(t).
query(never).
query(uses_not_t).
