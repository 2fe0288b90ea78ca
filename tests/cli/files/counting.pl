count(0).
count(N) :- count(M), N is M + 1.
query(count(X)).
