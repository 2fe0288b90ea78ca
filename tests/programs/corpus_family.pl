% Uncertain family trees (ProbLog's ancestor examples): parent links with probabilities, ancestors
% by recursion, and the probability that two people share an ancestor.
0.9::parent(ann, bob). 0.8::parent(ann, cid). 0.7::parent(bob, dan).
0.6::parent(cid, eve). 0.5::parent(bob, eve). parent(dan, fay).
ancestor(X, Y) :- parent(X, Y).
ancestor(X, Y) :- parent(X, Z), ancestor(Z, Y).
related(X, Y) :- ancestor(A, X), ancestor(A, Y), X \== Y.
query(ancestor(ann, _)).
query(related(fay, eve)).
query(related(dan, cid)).
