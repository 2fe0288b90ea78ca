% Negation as failure: of an atom, with not/1, and of a conjunction.
0.3::a.
0.6::b.
0.9::c.
no_a :- \+ a.
no_b :- not(b).
not_both :- \+ (a, b).
not_either :- \+ (a ; b).
c_without_ab :- c, \+ (a, b).
query(no_a).
query(no_b).
query(not_both).
query(not_either).
query(c_without_ab).
