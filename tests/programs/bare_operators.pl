% An operator standing alone as an operand, as ProbLog reads it: `X == +`, `X = -, Y = 1`, `O = <`, in
% a list, as an argument, on both sides of `=`. (ProbLog prints `+` and CoCo `'+'`, so the answers here
% hold no operator atom; `compare(O, 1, 2), O == <` is ProbLog's quirk, see docs/notes/problog.md.)
0.4::sign(+).
0.3::sign(-).
plus :- sign(X), X == +.
minus :- X = -, Y = 1, sign(X), Y == 1.
less :- compare(O, 1, 2), O = <, true.
greater :- compare(O, 2, 1), O = >, true.
ops(N) :- L = [+, -, *, /], length(L, N).
pair :- A = +, B = -, A \== B.
first :- [A | _] = [<, >, =], A == <, true.
wrapped(N) :- X = f(+, -, <), functor(X, _, N).
same :- - = -.
query(plus).
query(minus).
query(less).
query(greater).
query(ops(_)).
query(pair).
query(first).
query(wrapped(_)).
query(same).
