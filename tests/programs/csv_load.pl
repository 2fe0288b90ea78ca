% ProbLog's `csv_load/2` (library(db)): one fact per row of a CSV file beside the program, the header
% naming the columns, each column typed by its first data row (integer, float, else text, trimmed);
% empty rows are skipped. The facts are deterministic; probabilistic rules build on them.
:- use_module(library(db)).
:- csv_load('files/people.csv', person).

0.3::likes(X) :- person(X, _, _).
adult(X) :- person(X, Age, _), Age >= 18.
score_above(X, S) :- person(X, _, Score), Score > S.
0.5::knows(alice, bob).
0.4::knows(bob, carol).
friendly(X) :- likes(X), adult(X).
pair(X, Y) :- knows(X, Y), friendly(X), friendly(Y).

query(likes(_)).
query(adult(_)).
query(score_above(_, 2.0)).
query(pair(_, _)).
