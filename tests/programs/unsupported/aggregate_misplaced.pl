% ProbLog's aggregates (`library(aggregate)`) stand only as the last argument of a rule's head, and
% the functions are `sum`, `avg`, `min` and `max`: anything else is refused, naming the aggregate.
:- use_module(library(aggregate)).
0.5::v(1). 0.5::v(2).
first(sum<X>, n) :- v(X). % error[E0103]
fact(sum<X>). % error[E0103]
count_of(count<X>) :- v(X). % error[E0103]
in_body(S) :- S = f(sum<X>), v(X). % error[E0103]
total(sum<X>) :- v(X).
query(total(_)).
