% library(apply) over probabilistic goals: maplist/2..5, include/3, exclude/3, partition/4, convlist/3,
% foldl/4..6; each list a meta-call builds is a distribution over the worlds.
:- use_module(library(apply)).
:- use_module(library(lists)).
0.6::ok(a).
0.3::ok(b).
0.8::ok(c).
0.5::heavy(1).
0.2::heavy(2).
double(X, Y) :- Y is 2 * X.
add(X, Acc, Next) :- Next is Acc + X.
weigh(X, W) :- heavy(X), W = X.
add_both(X, Y, Acc, Next) :- Next is Acc + X * Y.
add_three(X, Y, Z, Acc, Next) :- Next is Acc + X + Y + Z.
sum3(X, Y, Z) :- Z is X + Y.
sum4(A, B, C, D) :- D is A + B + C, ok(a).
all_ok :- maplist(ok, [a, c]).
doubled(L) :- maplist(double, [1, 2, 3], L), ok(b).
sums(L) :- maplist(sum3, [1, 2], [10, 20], L).
sums4(L) :- maplist(sum4, [1, 2], [10, 20], [100, 200], L).
good(L) :- include(ok, [a, b, c], L).
bad(L) :- exclude(ok, [a, b, c], L).
split(In, Out) :- partition(ok, [a, b], In, Out).
weights(W) :- convlist(weigh, [1, 2, 3], W).
total(T) :- foldl(add, [1, 2, 3], 0, T), ok(c).
dot(T) :- foldl(add_both, [1, 2], [3, 4], 0, T).
triple(T) :- foldl(add_three, [1, 2], [3, 4], [5, 6], 0, T), heavy(1).
count_good(N) :- include(ok, [a, b, c], L), length(L, N).
query(all_ok).
query(doubled(L)).
query(sums(L)).
query(sums4(L)).
query(good(L)).
query(bad(L)).
query(split(In, Out)).
query(weights(W)).
query(total(T)).
query(dot(T)).
query(triple(T)).
query(count_good(N)).
