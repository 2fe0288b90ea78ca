% ProbLog's scopes (`Scope:Goal`, the `:` operator of library(scope)): refused by one diagnostic per
% clause, naming the construct.
0.5::s1:a. % error[E0103]
b :- s1:a. % error[E0103]
query(b).
