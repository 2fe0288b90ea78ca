% Several strata of negation over non-ground probabilistic facts.
node(1).
node(2).
node(3).
0.7::up(X) :- node(X).
down(X) :- node(X), \+ up(X).
all_up :- \+ some_down.
some_down :- down(_).
degraded :- some_down, \+ all_down.
all_down :- down(1), down(2), down(3).
alarm :- \+ degraded, \+ all_up.
query(down(2)).
query(all_up).
query(degraded).
query(all_down).
query(alarm).
