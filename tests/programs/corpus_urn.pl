% Drawing from urns (ProbLog's tutorial shape): the number of balls is uncertain, each ball's colour an
% annotated disjunction; questions about what was drawn.
1/3::balls(1); 1/3::balls(2); 1/3::balls(3).
ball(N) :- balls(T), between(1, T, N).
0.6::colour(N, red); 0.3::colour(N, green); 0.1::colour(N, blue) :- ball(N).
some_red :- ball(N), colour(N, red).
all_red :- balls(T), forall(between(1, T, N), colour(N, red)).
two_colours :- colour(N, C1), colour(M, C2), N < M, C1 \= C2.
query(balls(_)).
query(some_red).
query(all_red).
query(two_colours).
