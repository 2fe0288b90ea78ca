% ProbLog's query forms: a query given by a rule (one query per instance its body can derive, whatever
% its probability), a query of a negation, and both together; with evidence.
0.3::a.
0.6::b.
p(1) :- a.
p(2) :- b.
p(3) :- a, b.
q :- b.
0.5::item(1).
item(2).
query(p(X)) :- item(X).
query(q) :- a.
query(\+ a).
query(\+ q).
query(\+ p(X)) :- item(X).
