% Meta-calls: `call/1..8` and `once/1` run a goal built at run time (a predicate name with extra arguments),
% also under `\+`. ProbLog 2.3 cannot call a conjunction (`call((a, b))`: "No clauses found for ,/2").
0.5::p(1).
0.5::p(2).
0.4::q(1, a).
0.7::r.
apply(G, X) :- call(G, X).
some :- apply(p, 1), p(2).
pair(X, Y) :- call(q, X, Y).
neg :- \+ call(p, 2).
built(X) :- G = q(X), call(G, a).
arith(Y) :- call(is, Y, 2 + 3).
checked :- once(r).
deep(X) :- call(call, p, X).
query(some).
query(pair(_, _)).
query(neg).
query(built(_)).
query(arith(_)).
query(checked).
query(deep(_)).
