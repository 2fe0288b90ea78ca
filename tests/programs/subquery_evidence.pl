% ProbLog's `subquery/3` and `subquery/5` (issue 12): the probability of a goal given that every goal of
% a list holds (a goal with variables: each of its instances), computed apart from the program's own
% evidence; `subquery/5` names the semiring and the knowledge compiler.
0.3::a(1).
0.6::a(2).
0.5::b.
0.3::x.
0.5::y.
z :- x.
z :- y.
0.4::w.
w :- x.
% Independent evidence changes nothing; evidence on the goal itself makes it certain.
d(P) :- subquery(b, P, [a(1)]).
g(X, P) :- subquery(a(X), P, [a(1)]).
% P(x | x or y) = 0.3 / 0.65 = 0.461538461538462 (15 decimals).
v(P) :- subquery(x, P, [z]).
% A negated goal as evidence: P(w | not x) = 0.4.
n(P) :- subquery(w, P, [\+ x]).
% Evidence with variables: every instance of a(X) holds.
all(P) :- subquery(b, P, [a(_)]).
none(P) :- subquery(x, P, []).
% The program's evidence is not the subquery's.
evidence(b, false).
own(P) :- subquery(b, P).
% ProbLog's names of its exact probability semirings and compilers.
h(P) :- subquery(x, P, [z], "prob", "sdd").
i(P) :- subquery(x, P, [z], "logprob", "ddnnf").
j(P) :- subquery(x, P, [], "prob", "nnf").
query(d(P)).
query(g(X, P)).
query(v(P)).
query(n(P)).
query(all(P)).
query(none(P)).
query(own(P)).
query(h(P)).
query(i(P)).
query(j(P)).
