% The weather chain conditioned on rain on the last day (a backwards question).
day(T) :- between(0, 2, T).
0.6::weather(sun, 0); 0.4::weather(rain, 0).
0.7::weather(sun, T); 0.3::weather(rain, T) :- day(T), T > 0, Prev is T - 1, weather(sun, Prev).
0.4::weather(sun, T); 0.6::weather(rain, T) :- day(T), T > 0, Prev is T - 1, weather(rain, Prev).
evidence(weather(rain, 2), true).
query(weather(W, 0)).
