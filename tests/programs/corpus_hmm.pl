% A hidden Markov model in the shape of ProbLog's tutorial: the weather of each day depends on the day
% before, what is observed depends on the weather, and observations are given as evidence.
0.6::weather(sun, 0); 0.4::weather(rain, 0).
0.7::weather(sun, T); 0.3::weather(rain, T) :- T > 0, Tp is T - 1, weather(sun, Tp).
0.4::weather(sun, T); 0.6::weather(rain, T) :- T > 0, Tp is T - 1, weather(rain, Tp).
0.9::umbrella(T) :- weather(rain, T).
0.2::umbrella(T) :- weather(sun, T).

evidence(umbrella(0), false).
evidence(umbrella(1), true).
evidence(umbrella(2), true).
query(weather(_, 2)).
query(weather(rain, 3)).
