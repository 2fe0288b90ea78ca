% Burglary and earthquake: the classic ProbLog alarm network, with evidence.
%
% John and Mary each call (independently, with probability 0.8) when the alarm
% rings, and sometimes (0.1) when it does not. Both called: how likely was it a
% burglary, and how likely an earthquake?
%
% Expected (exact, by enumerating the 2^2 burglary/earthquake worlds; ProbLog 2
% gives the same):
%   P(alarm | b, e) = 0.9, P(alarm | b, -e) = 0.8, P(alarm | -b, e) = 0.1, else 0
%   P(both call | alarm) = 0.64, P(both call | -alarm) = 0.01
%   P(evidence) = P(calls(john), calls(mary)) = 0.3754
%   P(burglary | evidence)  = 0.98193926
%   P(earthquake | evidence) = 0.22685136

person(john).
person(mary).

0.7::burglary.
0.2::earthquake.

0.9::alarm :- burglary, earthquake.
0.8::alarm :- burglary, \+ earthquake.
0.1::alarm :- \+ burglary, earthquake.

0.8::calls(X) :- alarm, person(X).
0.1::calls(X) :- \+ alarm, person(X).

evidence(calls(john), true).
evidence(calls(mary), true).

query(burglary).
query(earthquake).
