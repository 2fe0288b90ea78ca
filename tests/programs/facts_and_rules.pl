% Probabilistic facts, deterministic rules with conjunction and disjunction, and a probabilistic rule.
0.3::a.
0.6::b.
0.8::c.
both :- a, b.
either :- a ; b.
chain :- both, c.
0.5::maybe :- a.
0.5::maybe :- b.
query(both).
query(either).
query(chain).
query(maybe).
