% Two dice again, conditioned on the first showing an odd number and the sum not being 8.
1/6::die(D, 1); 1/6::die(D, 2); 1/6::die(D, 3); 1/6::die(D, 4); 1/6::die(D, 5); 1/6::die(D, 6) :- dice(D).
dice(1).
dice(2).
sum(S) :- die(1, A), die(2, B), S is A + B.
first_odd :- die(1, X), X mod 2 =:= 1.
evidence(first_odd, true).
evidence(sum(8), false).
query(sum(S)).
query(die(2, 6)).
