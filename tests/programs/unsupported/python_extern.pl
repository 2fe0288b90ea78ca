% ProbLog's `extern` predicates are Python functions loaded by `use_module` of a `.py` file: refused at the
% directive, naming it; the calls of its predicates are then unknown (E0101).
:- use_module('my_functions.py'). % error[E0103]
0.5::a.
b :- a, concat_atoms(x, y, _). % error[E0101]
query(b).
