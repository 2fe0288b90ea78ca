% A random walk on a line with a step counter (bounded recursion with arithmetic, as in ProbLog's
% Markov-chain examples): where the walker is after some steps, and whether it ever reached 2.
0.5::step(T, left); 0.5::step(T, right) :- between(0, 3, T).
at(0, 0).
at(T1, X1) :- at(T, X), T < 4, T1 is T + 1, step(T, D), move(D, X, X1).
move(left, X, Y) :- Y is X - 1.
move(right, X, Y) :- Y is X + 1.
reached(X) :- between(0, 4, T), at(T, X).
query(at(4, _)).
query(reached(2)).
query(reached(-3)).
