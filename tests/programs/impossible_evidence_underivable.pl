% Evidence with probability 0: the observed atom is a deterministic consequence that fails.
0.5::coin.
odd(X) :- X mod 2 =:= 1.
heads :- coin, odd(2).
evidence(heads, true).
query(coin).
