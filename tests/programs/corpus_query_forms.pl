% Corpus: queries given by rules over a relation, negated queries, evidence on a negation.
0.4::sick(P) :- patient(P).
patient(p1). patient(p2). patient(p3).
0.9::positive(P) :- sick(P).
0.1::positive(P) :- patient(P), \+ sick(P).
ward(p1, w1). ward(p2, w1). ward(p3, w2).
outbreak(W) :- ward(A, W), ward(B, W), A @< B, sick(A), sick(B).
evidence(positive(p1)).
evidence(\+ positive(p3)).
query(sick(P)) :- patient(P).
query(\+ outbreak(W)) :- ward(_, W).
