% The alarm network with negative evidence on several atoms.
person(john).
person(mary).
person(sue).
0.1::burglary.
0.2::earthquake.
0.9::alarm :- burglary, earthquake.
0.8::alarm :- burglary, \+ earthquake.
0.1::alarm :- \+ burglary, earthquake.
0.8::calls(X) :- alarm, person(X).
0.1::calls(X) :- \+ alarm, person(X).
evidence(calls(john), true).
evidence(calls(mary), false).
evidence(calls(sue), false).
query(burglary).
query(alarm).
query(calls(sue)).
