% ProbLog 2.3 (`problog mpe`) prints burglary and "% Probability: 0.062208".
0.3::burglary.
0.2::earthquake.
0.9::alarm :- burglary, earthquake.
0.8::alarm :- burglary, \+ earthquake.
0.1::alarm :- \+ burglary, earthquake.
0.4::calls :- alarm.
evidence(calls, true).
query(burglary).
