% Corpus: a win/move game, stratified only on the ground program, with probabilistic moves.
0.8::move(a, b). 0.6::move(b, c). 0.5::move(a, c). 0.7::move(c, d). 0.3::move(b, d).
win(X) :- move(X, Y), \+ win(Y).
query(win(a)).
query(win(b)).
query(win(c)).
