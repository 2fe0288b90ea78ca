% Compound terms, unification with = and \=, and numbers (integers and floats) inside query atoms.
0.5::shape(circle(1)).
0.4::shape(square(2)).
0.3::shape(rect(1, 3)).
area(A) :- shape(circle(R)), A is 3 * R * R.
area(A) :- shape(square(S)), A is S * S.
area(A) :- shape(rect(W, H)), A is W * H.
half(H) :- shape(square(S)), H is S / 4.
same :- shape(X), X = square(_).
other :- shape(X), X \= circle(_), X \= square(_).
query(area(A)).
query(half(H)).
query(same).
query(other).
