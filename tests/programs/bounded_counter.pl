% Recursion bounded by arithmetic: a random walk of at most 4 steps that may stop at each step.
0.5::step(N) :- between(0, 3, N).
reach(0).
reach(N) :- reach(M), M < 4, step(M), succ(M, N).
at_least(K) :- reach(N), N >= K.
query(reach(N)).
query(at_least(2)).
