% Viral marketing (ProbLog's social-network shape): a person buys when marketed to or when a friend
% who bought influences them; the trust between friends is uncertain.
person(a). person(b). person(c). person(d).
friend(a, b). friend(b, c). friend(c, d). friend(b, d).
0.2::marketed(b).
0.3::marketed(d).
0.4::trusts(X, Y) :- friend(X, Y).
0.1::buys_anyway(X) :- person(X).
buys(X) :- marketed(X).
buys(X) :- buys_anyway(X).
buys(X) :- trusts(X, Y), buys(Y).
buys(X) :- trusts(Y, X), buys(Y).
query(buys(_)).
