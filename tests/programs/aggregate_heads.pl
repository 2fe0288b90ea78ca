% ProbLog's aggregate heads (library(aggregate)): `p(Group, sum<V>) :- Body.` gives, in each possible
% world, for each group with an answer of the body that holds, the sum (avg, min, max) of V over the
% distinct answers that hold. Uncertain salaries and departments, a certain group, a group-less total,
% a group bound by the caller, and an aggregate over an aggregate.
:- use_module(library(aggregate)).
person(ann). person(bob). person(cid). person(dan).
0.5::salary(ann, 10). 0.6::salary(bob, 20). salary(cid, 30). 0.2::salary(dan, 2.5).
0.7::dept(ann, x). dept(bob, x). dept(cid, y). dept(dan, y).
dept_sum(D, sum<S>) :- person(P), dept(P, D), salary(P, S).
dept_avg(D, avg<S>) :- person(P), dept(P, D), salary(P, S).
dept_max(D, max<S>) :- person(P), dept(P, D), salary(P, S).
dept_min(D, min<S>) :- person(P), dept(P, D), salary(P, S).
total(sum<S>) :- salary(_, S).
% Two answers with the same value are two answers (distinct in P).
head_count(D, sum<One>) :- person(P), dept(P, D), salary(P, _), One = 1.
% The caller binds the group.
x_total(T) :- dept_sum(x, T).
% A sum of the department maxima.
max_total(sum<M>) :- dept_max(_, M).
big(D) :- dept_sum(D, T), T > 25.
query(dept_sum(_, _)).
query(dept_avg(_, _)).
query(dept_max(_, _)).
query(dept_min(_, _)).
query(total(_)).
query(head_count(_, _)).
query(x_total(_)).
query(max_total(_)).
query(big(_)).
