% Positive recursion through a cycle of two predicates, with probabilistic entry points.
0.2::a.
0.3::b.
0.5::link.
p :- q, link.
q :- p.
p :- a.
q :- b.
r :- p, q.
query(p).
query(q).
query(r).
