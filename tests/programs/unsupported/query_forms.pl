% ProbLog's query forms that CoCo refuses with one diagnostic each: a query given by a rule (one query per
% solution of its body) and a query of a negation.
0.3::a.
0.6::b.
p(1) :- a.
p(2) :- b.
c :- a, b.
item(1).
item(2).
query(p(X)) :- item(X). % error[E0103]
query(\+ c). % error[E0103]
uses :- p(1), c, item(1).
query(uses).
