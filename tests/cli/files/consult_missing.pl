:- consult(no_such_file).
0.5::a.
query(a).
