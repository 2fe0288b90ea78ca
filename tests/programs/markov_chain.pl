% A weather Markov chain over three days with transition ADs whose bodies use arithmetic.
day(T) :- between(0, 2, T).
0.6::weather(sun, 0); 0.4::weather(rain, 0).
0.7::weather(sun, T); 0.3::weather(rain, T) :- day(T), T > 0, Prev is T - 1, weather(sun, Prev).
0.4::weather(sun, T); 0.6::weather(rain, T) :- day(T), T > 0, Prev is T - 1, weather(rain, Prev).
rainy_days(N) :- weather(W0, 0), weather(W1, 1), weather(W2, 2), count_rain([W0, W1, W2], N).
count_rain([], 0).
count_rain([rain | T], N) :- count_rain(T, M), N is M + 1.
count_rain([sun | T], N) :- count_rain(T, N).
query(weather(W, 2)).
query(rainy_days(N)).
