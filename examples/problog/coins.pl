% Two coins, each landing heads, tails or (rarely) on its edge: an annotated
% disjunction per coin. The three choices of one coin exclude each other; the
% two coins are independent.
%
% Expected (by hand; ProbLog 2 gives the same):
%   P(some_heads) = 1 - 0.51^2        = 0.7399
%   P(two_heads)  = 0.49^2            = 0.2401
%   P(no_edge)    = 0.98^2            = 0.9604
%   P(same_side)  = 0.49^2 + 0.49^2 + 0.02^2 = 0.4806

coin(c1).
coin(c2).

0.49::heads(C); 0.49::tails(C); 0.02::edge(C) :- coin(C).

some_heads :- coin(C), heads(C).
two_heads :- heads(c1), heads(c2).
no_edge :- \+ edge(c1), \+ edge(c2).

same_side :- heads(c1), heads(c2).
same_side :- tails(c1), tails(c2).
same_side :- edge(c1), edge(c2).

query(some_heads).
query(two_heads).
query(no_edge).
query(same_side).
