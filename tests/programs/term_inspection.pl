% Term comparison and inspection builtins: `==`, `\==`, the standard order (`@<`, `compare/3`, `sort/2`),
% type tests, `functor/3`, `arg/3` and `=..`, mixed with probabilistic facts.
0.4::item(b).
0.7::item(a).
0.5::item(1).
0.2::item(f(x)).
same(X) :- item(X), X == a.
other(X) :- item(X), X \== a.
before(X, Y) :- item(X), item(Y), X @< Y.
order(O, X, Y) :- item(X), item(Y), compare(O, X, Y).
kind(X, atom) :- item(X), atom(X).
kind(X, number) :- item(X), number(X).
kind(X, compound) :- item(X), compound(X).
kind(X, atomic) :- item(X), atomic(X).
kind(X, callable) :- item(X), callable(X).
kind(X, integer) :- item(X), integer(X).
sorted(S) :- sort([c, 1, b, f(a), 2.0, a, 1, g(a, b), f(b)], S).
checks(ok) :- var(_), nonvar(a), ground(f(a)), \+ ground(f(_)), is_list([a]), is_list([a|_]), \+ is_list([a|b]),
    float(2.5), \+ float(2), integer(3), simple(a), \+ simple(f(a)), 1 @< 1.5, 1.0 @< 1, a @< f(a),
    f(b) @< g(a), f(z) @< f(a, a), X = Y, X == Y, \+ 1 == 1.0.
parts(F, N, A) :- item(T), compound(T), functor(T, F, N), arg(1, T, A).
univ(L) :- item(T), \+ atomic(T), T =.. L.
query(same(_)).
query(other(_)).
query(before(a, b)).
query(before(1, a)).
query(order(_, a, 1)).
query(kind(_, _)).
query(sorted(_)).
query(checks(_)).
query(parts(_, _, _)).
query(univ(_)).
