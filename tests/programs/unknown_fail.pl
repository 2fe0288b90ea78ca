% ProbLog's `:- unknown(fail).`: calls of predicates nothing defines fail (warning W0414 here), so `p` is
% 0 and `q` is `a` alone. Without the directive ProbLog stops ("No clauses found"), CoCo says E0101.
:- unknown(fail).
0.5::a.
0.4::b.
p :- a, undefined_thing.
q :- a ; missing(1).
r :- b, \+ missing(2).
query(p).
query(q).
query(r).
