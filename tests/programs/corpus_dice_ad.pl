% Corpus: two dice as annotated disjunctions, their sum, and a conditional.
1/6::die(D, 1); 1/6::die(D, 2); 1/6::die(D, 3); 1/6::die(D, 4); 1/6::die(D, 5); 1/6::die(D, 6) :- dice(D).
dice(a). dice(b).
sum(S) :- die(a, X), die(b, Y), S is X + Y.
double :- die(a, X), die(b, X).
high :- sum(S), S > 9.
evidence(double).
query(high).
query(sum(_)).
