% Smokers and friends (after the ProbLog tutorial). A person smokes from stress,
% or because a friend who smokes influences them; smokers may get asthma.
% friend(X, Y) means X can be influenced by Y. The relation has cycles (joris <->
% jonas, and angelika -> jonas -> joris -> angelika), so smokes/1 is positively
% recursive through them.
%
% Expected (by enumerating the 2^4 stress and 2^5 relevant influence choices,
% the unused influences/2 pairs sum out; ProbLog 2 gives the same):
%   P(smokes(angelika)) = 0.3487032
%   P(smokes(joris))    = 0.42301296
%   P(smokes(jonas))    = 0.3534072
%   P(smokes(dimitar))  = 0.3         (dimitar has no friend to be influenced by)
%   P(asthma(joris))    = 0.4 * 0.42301296 = 0.169205184

person(angelika).
person(joris).
person(jonas).
person(dimitar).

friend(joris, jonas).
friend(jonas, joris).
friend(joris, angelika).
friend(joris, dimitar).
friend(angelika, jonas).

0.3::stress(X) :- person(X).
0.2::influences(X, Y) :- person(X), person(Y).

smokes(X) :- stress(X).
smokes(X) :- friend(X, Y), influences(Y, X), smokes(Y).

0.4::asthma(X) :- smokes(X).

query(smokes(angelika)).
query(smokes(joris)).
query(smokes(jonas)).
query(smokes(dimitar)).
query(asthma(joris)).
