% findall/3 as ProbLog computes it: over a probabilistic goal, one list per possible world, with an element
% per proof that holds (t(1) has two proofs), in the order the proofs are found; deterministic answers are
% in every list; a pair template; no solution gives [].
:- use_module(library(lists)).
0.5::p(1).
0.4::p(2).
q(3).
q(1).
0.3::r.
0.6::s.
t(1) :- r.
t(1) :- s.
t(2).
u(1).
0.5::u(2).
u(3).
facts(L) :- findall(X, p(X), L).
certain(L) :- findall(X, q(X), L).
proofs(L) :- findall(X, t(X), L).
mixed(L) :- findall(X, u(X), L).
pairs(L) :- findall(X-Y, (p(X), q(Y)), L).
none(L) :- findall(X, (q(X), X > 5), L).
filtered(L) :- findall(X, (member(X, [1, 2, 3]), \+ p(X)), L).
length_of(N) :- findall(X, p(X), L), length(L, N).
query(facts(_)).
query(certain(_)).
query(proofs(_)).
query(mixed(_)).
query(pairs(_)).
query(none(_)).
query(filtered(_)).
query(length_of(_)).
