% An annotated disjunction whose body's arithmetic reads a head variable that every caller binds: the
% head it is called through binds it (a Markov chain over weather).
0.6::weather(sun, 0); 0.4::weather(rain, 0).
0.7::weather(sun, T); 0.3::weather(rain, T) :- T > 0, Prev is T - 1, weather(sun, Prev).
0.4::weather(sun, T); 0.6::weather(rain, T) :- T > 0, Prev is T - 1, weather(rain, Prev).
query(weather(W, 2)).
