% Deterministic facts, probability-1 and probability-0 facts mixed with probabilistic ones.
fact.
1.0::sure.
0.0::never.
0.25::coin.
with_fact :- fact, coin.
with_sure :- sure, coin.
with_never :- never ; coin.
no_never :- \+ never.
query(fact).
query(sure).
query(never).
query(with_fact).
query(with_sure).
query(with_never).
query(no_never).
