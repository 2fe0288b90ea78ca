:- use_module(library(db)).
:- csv_load('bad_people.csv', person).
0.5::likes(X) :- person(X, _).
query(likes(_)).
