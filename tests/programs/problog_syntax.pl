% ProbLog's syntax: `<-` for `:-`, prefix `not`, hexadecimal literals, `=..`, the operators
% `rem`, `div`, `xor`, `/\`, `\/`, `<<`, `>>`, `\`, and `**` with a parenthesised negative exponent.
0.3::rain.
0.6::sprinkler.
wet <- rain.
wet <- sprinkler.
dry :- not wet.
calm :- not (rain ; sprinkler).
hex(X) :- X is 0x10 + 0x1f.

half(X) :- X is 2 ** (-1).
bits(X) :- X is (12 /\ 10) + (12 \/ 10) * 100 + (12 xor 10) * 10000 + (1 << 4) + (-16 >> 2) + \ 5.
ops(X) :- X is (-7 rem 2) + (-7 div 2) * 10.
univ(L) :- f(a, b) =.. L.
build(T) :- T =.. [g, 1, 2].
query(wet).
query(dry).
query(calm).
query(hex(_)).

query(half(_)).
query(bits(_)).
query(ops(_)).
query(univ(_)).
query(build(_)).
