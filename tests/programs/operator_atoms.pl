% An operator written as an atom: `(<)`, `(+)`, `(=)`, `(is)`, `(-)`, in a list, as an argument, and
% called through `call/N` or built into a goal or an expression with `=..`.
:- use_module(library(lists)).
0.3::p(1). 0.6::p(2). 0.8::p(5).
less(X, Y) :- O = (<), call(O, X, Y).
lt_pair(X, Y) :- p(X), p(Y), less(X, Y).
sum3(Z) :- Y =.. [(+), 1, 2], Z is Y.
neg(Z) :- F = (-), E =.. [F, 3], Z is E.
applied(R) :- member(Op, [(+), (*), (-)]), E =.. [Op, 6, 3], R is E.
same(X) :- p(X), call((=), X, 2).
via_is(Y) :- call((is), Y, 2 * 3).
ops(N) :- length([(+), (-), (<), (>=), (\+), (=..)], N).
ordered :- call((<), 1, 2), \+ call((>), 1, 2).
query(lt_pair(_, _)).
query(sum3(_)).
query(neg(_)).
query(applied(_)).
query(same(_)).
query(via_is(_)).
query(ops(_)).
query(ordered).
