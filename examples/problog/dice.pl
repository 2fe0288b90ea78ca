% Two fair dice as annotated disjunctions, arithmetic with is/2 and mod, and
% evidence: we are told the first die shows an odd number.
%
% Expected (by hand, over the 18 remaining equally likely outcomes; ProbLog 2
% gives the same):
%   P(sum(7) | odd(d1))    = 3/18 = 0.16666667  (1+6, 3+4, 5+2)
%   P(doubles | odd(d1))   = 3/18 = 0.16666667
%   P(some_six | odd(d1))  = 3/18 = 0.16666667  (only d2 can show a six)
%   P(high | odd(d1))      = 4/18 = 0.22222222  (sum >= 9: 3+6, 5+4, 5+5, 5+6)

die(d1).
die(d2).

1/6::roll(D, 1); 1/6::roll(D, 2); 1/6::roll(D, 3);
1/6::roll(D, 4); 1/6::roll(D, 5); 1/6::roll(D, 6) :- die(D).

odd(D) :- roll(D, N), N mod 2 =:= 1.

sum(S) :- roll(d1, A), roll(d2, B), S is A + B.

doubles :- roll(d1, N), roll(d2, N).

some_six :- die(D), roll(D, 6).

high :- roll(d1, A), roll(d2, B), A + B >= 9.

evidence(odd(d1), true).

query(sum(7)).
query(doubles).
query(some_six).
query(high).
