% assert/1 changes the program while it runs: outside the supported fragment.
0.5::trigger.
learn :- trigger, assertz(learned). % error[E0103]
learned :- fail.
query(learn).
query(learned).
