% Two dice and their sum (the dice tutorial's questions): the sum's distribution, doubles, and the
% same under evidence that the first die is odd.
1/6::die(D, 1); 1/6::die(D, 2); 1/6::die(D, 3); 1/6::die(D, 4); 1/6::die(D, 5); 1/6::die(D, 6) :- dice(D).
dice(1). dice(2).
total(S) :- die(1, A), die(2, B), S is A + B.
double :- die(1, V), die(2, V).
odd(D) :- die(D, V), V mod 2 =:= 1.
at_least(N) :- total(S), S >= N.
evidence(odd(1)).
query(total(_)).
query(double).
query(at_least(10)).
