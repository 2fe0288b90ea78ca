% Corpus: coin tosses collected into lists and counted, with library predicates.
:- use_module(library(lists)).
:- use_module(library(apply)).
0.5::heads(C) :- coin(C).
coin(1). coin(2). coin(3).
outcome(C, h) :- heads(C).
outcome(C, t) :- coin(C), \+ heads(C).
is_h(h).
tosses(L) :- maplist(outcome, [1, 2, 3], L).
heads_count(N) :- tosses(L), include(is_h, L, H), length(H, N).
query(heads_count(_)).
query(tosses([h, h, h])).
