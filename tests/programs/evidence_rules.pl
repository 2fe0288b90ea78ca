% ProbLog's evidence given by a rule: every instance of the atom the body derives is evidence, whatever
% the probability of the body (`evidence(c(X), false) :- item(X).` with an uncertain `item(2)` still
% makes `c(2)` false evidence), with `evidence(A)`, `evidence(A, false)` and `evidence(\+ A)` heads.
0.5::a(1). 0.5::a(2). 0.5::a(3). 0.3::b(1). 0.6::b(2). 0.6::b(3).
0.4::d.
item(1). 0.5::item(2).
c(X) :- a(X). c(X) :- b(X).
evidence(c(X)) :- item(X), X < 2.
evidence(c(X), false) :- item(X), X > 1.
evidence(\+ b(X)) :- X = 3.
evidence(d, true) :- c(3).
query(a(1)). query(a(2)). query(a(3)). query(b(1)). query(d).
