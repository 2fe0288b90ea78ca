% ProbLog's `subquery/2` (issue 12): an exact inference of a goal while grounding, one solution per ground
% instance of the goal with its probability, a number; the clause that holds it is certain.
0.3::a(1).
0.6::a(2).
0.5::b.
1/3::third.
q(X) :- a(X), b.
zz(X) :- fail.
0.0::never(1).
0.2::never(2).
% One solution per instance, the probability as ProbLog stores a float (15 decimals: `1/3` prints as
% 0.333333333333333).
c(X, P) :- subquery(a(X), P).
k(X, P) :- subquery(q(X), P).
t(P) :- subquery(third, P).
% The result is a number: compared, and the clause probabilistic only through its other goals.
e :- subquery(a(1), P), P > 0.2, b.
big(X) :- subquery(a(X), P), P > 0.5.
% A ground goal without a proof has probability 0.0, and so does a goal with variables (left unbound);
% an instance of probability 0 is an instance.
f(P) :- subquery(a(3), P).
o(X, P) :- subquery(never(X), P).
none(P) :- subquery(zz(_), P).
% A negated goal, a probability taken from a subquery, and subqueries inside findall/3.
m(P) :- subquery(\+ a(1), P).
P::s :- subquery(a(2), P).
l(L) :- findall(X-P, subquery(a(X), P), L).
% A subquery inside the predicate it reads, of an instance that does not reach the clause it is in.
r(X) :- a(X).
r(2) :- subquery(r1, P), P > 0.
r1 :- r(1).
query(c(X, P)).
query(k(X, P)).
query(t(P)).
query(e).
query(big(X)).
query(f(P)).
query(o(X, P)).
query(none(P)).
query(m(P)).
query(s).
query(l(L)).
query(r(X)).
