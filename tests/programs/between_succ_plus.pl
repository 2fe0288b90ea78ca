% between/3, succ/2 and plus/3 generating and relating numbers.
0.3::on(X) :- between(1, 6, X).
next_on(X) :- on(X), succ(X, Y), on(Y).
pair_sum(S) :- on(X), on(Y), X < Y, plus(X, Y, S).
prev(Y) :- between(2, 4, X), succ(Y, X), on(Y).
complement(Y) :- on(X), plus(X, Y, 7).
query(next_on(X)).
query(pair_sum(7)).
query(prev(Y)).
query(complement(3)).
