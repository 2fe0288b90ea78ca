% Queries given by rules and negated queries under evidence (a negated piece of evidence too).
0.3::a.
0.6::b.
0.2::c.
p(1) :- a.
p(2) :- b.
p(2) :- c.
r :- a ; c.
known(1).
known(2).
evidence(\+ c).
evidence(r).
query(p(X)) :- known(X).
query(\+ b).
query(\+ p(X)) :- known(X), X > 1.
