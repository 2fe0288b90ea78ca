% Probabilistic graph reachability (the ProbLog tutorial graph plus a back edge
% 5 -> 3 that closes the cycle 3 -> 4 -> 5 -> 3). Each edge is present
% independently with its probability; path/2 is the transitive closure, so the
% recursion runs through the cycle and grounding must not loop.
%
%   1 --0.6--> 2 --0.4--> 5 --0.2--> 6
%   |          `--0.3------------->  6
%   `--0.1--> 3 --0.3--> 4 --0.8--> 5
%             ^--------0.5----------'
%
% Expected (by enumerating the 2^8 edge worlds; ProbLog 2 gives the same):
%   P(path(1, 5)) = 0.25824
%   P(path(1, 6)) = 0.2167296
%   P(path(3, 3)) = 0.12        (0.3 * 0.8 * 0.5, the cycle itself)
%   P(path(2, 3)) = 0.2         (0.4 * 0.5)

0.6::edge(1, 2).
0.1::edge(1, 3).
0.4::edge(2, 5).
0.3::edge(2, 6).
0.3::edge(3, 4).
0.8::edge(4, 5).
0.2::edge(5, 6).
0.5::edge(5, 3).

path(X, Y) :- edge(X, Y).
path(X, Y) :- edge(X, Z), path(Z, Y).

query(path(1, 5)).
query(path(1, 6)).
query(path(3, 3)).
query(path(2, 3)).
