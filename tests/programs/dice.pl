% ProbLog tutorial: two fair dice (probabilities written as 1/6), the distribution of their sum.
1/6::die(D, 1); 1/6::die(D, 2); 1/6::die(D, 3); 1/6::die(D, 4); 1/6::die(D, 5); 1/6::die(D, 6) :- dice(D).
dice(1).
dice(2).
sum(S) :- die(1, A), die(2, B), S is A + B.
double :- die(1, X), die(2, X).
odd(X) :- X mod 2 =:= 1.
odd_sum :- sum(S), odd(S).
query(sum(S)).
query(double).
query(odd_sum).
