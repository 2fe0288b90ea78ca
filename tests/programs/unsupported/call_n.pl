% call/N applies a goal built at run time: outside the supported fragment.
0.5::p(1).
0.5::p(2).
apply(G, X) :- call(G, X). % error[E0103]
some :- apply(p, 1), p(2).
query(some).
