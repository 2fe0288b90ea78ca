% A non-ground annotated disjunction with a body: each ball independently gets a colour.
ball(b1).
ball(b2).
ball(b3).
heavy(b2).
0.3::colour(X, red); 0.5::colour(X, blue); 0.2::colour(X, green) :- ball(X).
0.6::weight(X, high); 0.4::weight(X, low) :- ball(X), \+ heavy(X).
weight(X, high) :- heavy(X).
all_red :- colour(b1, red), colour(b2, red), colour(b3, red).
some_green :- ball(X), colour(X, green).
red_and_high(X) :- colour(X, red), weight(X, high).
query(colour(b1, C)).
query(all_red).
query(some_green).
query(red_and_high(X)).
