% Evidence on instances of a non-ground annotated disjunction, and a non-ground query over the rest.
coin(c1).
coin(c2).
coin(c3).
0.5::toss(C, heads); 0.5::toss(C, tails) :- coin(C).
0.8::biased(c3).
toss(c3, heads) :- biased(c3).
heads_count(N) :- findheads([c1, c2, c3], N).
findheads([], 0).
findheads([C | Cs], N) :- toss(C, heads), findheads(Cs, M), N is M + 1.
findheads([C | Cs], N) :- \+ toss(C, heads), findheads(Cs, N).
evidence(toss(c1, heads), true).
evidence(toss(c3, tails), false).
query(heads_count(N)).
query(biased(c3)).
query(toss(c2, X)).
