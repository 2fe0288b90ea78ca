% Corpus: a social network with stress, influence, negation and a negative head.
person(ann). person(bob). person(cal). person(dee).
0.3::stress(X) :- person(X).
0.2::influences(ann, bob). 0.2::influences(bob, cal). 0.7::influences(cal, ann). 0.4::influences(dee, cal).
smokes(X) :- stress(X).
smokes(X) :- influences(Y, X), smokes(Y).
0.4::asthma(X) :- smokes(X).
0.5::\+ asthma(X) :- person(X), X == dee.
healthy(X) :- person(X), \+ asthma(X).
query(smokes(_)).
query(asthma(_)).
query(healthy(ann)).
