% problog-prelude: aggregate_all.pl
% aggregate_all/3 over a probabilistic goal: a distribution over the count, sum, max, min, bag and set of
% the proofs that hold (ProbLog computes it from SWI-Prolog's definition over findall/3, see the prelude).
0.5::p(1).
0.4::p(2).
0.3::p(4).
q(3).
q(1).
0.3::r.
0.6::s.
t(1) :- r.
t(1) :- s.
t(2).
count(N) :- aggregate_all(count, p(_), N).
proof_count(N) :- aggregate_all(count, t(_), N).
certain_count(N) :- aggregate_all(count, q(_), N).
sum(S) :- aggregate_all(sum(X), p(X), S).
max(M) :- aggregate_all(max(X), p(X), M).
min(M) :- aggregate_all(min(X), q(X), M).
bag(L) :- aggregate_all(bag(X), t(X), L).
set(L) :- aggregate_all(set(X), t(X), L).
at_least_two :- aggregate_all(count, p(_), N), N >= 2.
query(count(_)).
query(proof_count(_)).
query(certain_count(_)).
query(sum(_)).
query(max(_)).
query(min(_)).
query(bag(_)).
query(set(_)).
query(at_least_two).
