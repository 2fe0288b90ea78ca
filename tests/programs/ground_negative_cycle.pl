% A real cycle through negation once grounded: in the world where a moves to b, win(a) depends on the
% negation of win(b), which depends on the negation of win(a). ProbLog and CoCo refuse it (E0402).
0.5::move(a, b).
move(b, a).
win(X) :- move(X, Y), \+ win(Y).
query(win(a)).
