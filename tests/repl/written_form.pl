% Rules the front end rewrites: an aggregate head (a call of aggregate/5), an evidence rule and a query
% rule (clauses of '$evidence' and '$query'). `:list` and `coco explain` show them as written here.
:- use_module(library(aggregate)).
person(ann). person(bob).
0.5::dept(ann, x). dept(bob, x).
salary(ann, 10). salary(bob, 20).
dept_total(D, sum<S>) :- person(P), dept(P, D), salary(P, S), S > 5.
0.3::busy(ann). 0.6::busy(bob).
evidence(busy(X)) :- person(X), X \= bob.
query(busy(X)) :- person(X), \+ dept(X, y).
query(dept_total(x, _)).
