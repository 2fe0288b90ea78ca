% Consulted by consult_graph.pl by its bare name.
weight(b, 1). weight(c, 2). weight(d, 3).
reachable_weight(W) :- path(a, X), weight(X, W).
