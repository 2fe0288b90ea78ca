% FIXME: an annotated disjunction whose body's arithmetic reads a head variable that every caller binds.
% ProbLog 2 answers weather(rain,2): 0.426000000000 and weather(sun,2): 0.574000000000 (as
% tests/programs/markov_chain.pl, which binds T with day(T) in the body). Today the safety check gives
% annotated disjunctions no input arguments and reports E0407 for T.
0.6::weather(sun, 0); 0.4::weather(rain, 0).
0.7::weather(sun, T); 0.3::weather(rain, T) :- T > 0, Prev is T - 1, weather(sun, Prev). % error[E0407]
0.4::weather(sun, T); 0.6::weather(rain, T) :- T > 0, Prev is T - 1, weather(rain, Prev). % error[E0407]
query(weather(W, 2)).
