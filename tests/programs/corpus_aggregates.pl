% Corpus: all-solutions over probabilistic facts, with findall, all and library folds.
:- use_module(library(apply)).
0.7::works(m1). 0.4::works(m2). 0.9::works(m3).
machine(m1). machine(m2). machine(m3).
capacity(m1, 3). capacity(m2, 5). capacity(m3, 2).
working(L) :- findall(M, works(M), L).
add_capacity(M, Acc, Next) :- capacity(M, C), Next is Acc + C.
total(T) :- working(L), foldl(add_capacity, L, 0, T).
enough :- total(T), T >= 5.
none_down :- forall(machine(M), works(M)).
query(total(_)).
query(enough).
query(none_down).
