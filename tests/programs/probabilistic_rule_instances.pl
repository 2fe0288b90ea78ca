% A non-ground probabilistic rule: each ground instance is an independent choice.
person(ann).
person(bob).
person(cid).
0.4::likes(X, Y) :- person(X), person(Y), X \= Y.
mutual(X, Y) :- likes(X, Y), likes(Y, X).
liked(Y) :- likes(_, Y).
popular :- liked(ann), liked(bob), liked(cid).
query(mutual(ann, bob)).
query(liked(X)).
query(popular).
