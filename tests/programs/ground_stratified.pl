% Negation that is stratified only once grounded: even/1 negates itself at a smaller number, and win/1 of a
% game on an acyclic move graph negates win/1 of the next position.
even(0).
even(N) :- N > 0, M is N - 1, \+ even(M).
0.6::move(a, b).
move(b, c).
0.5::move(a, c).
move(c, d).
0.3::move(b, d).
win(X) :- move(X, Y), \+ win(Y).
query(even(3)).
query(even(4)).
query(win(a)).
query(win(b)).
query(win(c)).
query(win(d)).
