% `is` arithmetic and comparisons on ground numbers deciding which rules fire.
:- use_module(library(lists)).
0.5::level(X) :- member(X, [1, 2, 3, 4, 5]).
score(S) :- level(X), S is X * X - 2 * X + 1.
high :- score(S), S >= 9.
exact :- score(S), S =:= 4.
differs :- level(X), level(Y), X < Y, Y - X =\= 1.
mixed :- level(X), Y is X / 2, Y > 2.
power :- level(X), X ** 2 > 20.
modular :- level(X), X mod 3 =:= 0, X // 3 =:= 1.
query(score(S)).
query(high).
query(exact).
query(differs).
query(mixed).
query(power).
query(modular).
